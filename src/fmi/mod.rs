//! FMI 2.0 co-simulation API (in progress)
