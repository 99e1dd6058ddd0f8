//! element (in progress)
