//! # hw-bridge
//!
//! The PC side of Tekkotsu's stock TekkotsuMon servers for the Sony Aibo ERS-7: walk (10050),
//! head (10052), e-stop (10053), world state (10031), raw camera (10011) and the controller
//! (10020). See `PROTOCOL.md`. This crate knows nothing of `aibo-nav`.
