//! Robot side.
