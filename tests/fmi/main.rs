//! The FMI 2.0 co-simulation interface, in process: the exported `fmi2*` functions are called
//! directly through the rlib, as a master calls them through the shared library. One module
//! per call group of the standard, plus the model description, robustness against a careless
//! master, state fuzzing and resident memory.
//!
//! Tests marked "(needs the core)" build a real `Simulation` (most on the 1×1×1 mesh); the
//! others exercise the FMI layer alone (arguments, state machine, logger, serialization).

mod description;
mod lifecycle;
mod logging;
mod memory;
mod robustness;
mod state;
mod state_fuzz;
mod stepping;
mod support;
mod variables;
mod vtk;
