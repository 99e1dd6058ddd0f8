//! tank (in progress)
pub mod motion;
