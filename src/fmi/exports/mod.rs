//! The 34 functions of the FMI 2.0 C API (25 common + 9 co-simulation; standard §2.1 and
//! §4.2), exported under their plain `fmi2*` names, grouped as the standard groups them.
//!
//! Each export is a few lines: raw pointers become slices or strings ([`args`]), then one
//! [`Instance`](super::instance::Instance) method runs inside the guard
//! ([`with_instance`](super::guard::with_instance): state-machine check and `catch_unwind`).
//! Functions behind capabilities this FMU does not declare (`providesDirectionalDerivative`,
//! `maxOutputDerivativeOrder` > 0, asynchronous steps) are exported all the same, since
//! importers bind every symbol at load, and log and return fmi2Error.

pub mod args;
mod cosim;
mod lifecycle;
mod state;
mod values;

pub use cosim::*;
pub use lifecycle::*;
pub use state::*;
pub use values::*;
