//! # aibo-nav
//!
//! A deterministic, simulation-first testbed for vision-based navigation and reinforcement-learning
//! path finding on a Sony Aibo ERS-7, after Pérez, Angulo & Escalera (2010), *Vision-based
//! Navigation and Reinforcement Learning Path Finding for Social Robots*.
//!
//! One stack drives every backend:
//!
//! ```text
//!  camera frame ─▶ vision (SURF → KD-tree matching → motion vectors → vanishing point | steering)
//!               ─▶ control (forward by the vanishing point, turn by steering, collision veto)
//!               ─▶ Robot (SimRobot: rapier + wgpu | AiboRobot: Tekkotsu over TCP)
//! ```
//!
//! Layering (see `ARCHITECTURE.md`): [`robot`] at the bottom; [`world`] → [`sim`] and [`render`]
//! beside each other; [`sim_robot`] joins them behind the [`robot::Robot`] interface; [`vision`]
//! and [`control`] depend only on [`robot`] types; the state ([`bovw`]) on [`vision`] and
//! [`robot`]; the zenith [`tracking`] and the [`reward`] on [`world`] and images only; [`cli`] and
//! [`experiments`] sit on top.
#![warn(missing_docs)]

pub mod aibo_robot;
pub mod bovw;
pub mod cli;
pub mod control;
pub mod experiments;
pub mod fake_aibo;
pub mod image_file;
pub mod plot;
pub mod recording;
pub mod render;
pub mod reward;
pub mod rl;
pub mod robot;
pub mod sim;
pub mod sim_robot;
pub mod tracking;
pub mod vision;
pub mod world;
pub mod zenith;
