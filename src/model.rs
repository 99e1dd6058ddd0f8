//! Assembled model (in progress)
