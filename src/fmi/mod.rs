//! FMI 2.0 co-simulation API (FMI 2.0.4 standard, chapters 2 and 4): the only module with
//! `unsafe` code.
//!
//! The numerical core ([`crate::simulation`]) knows nothing of FMI. This module wraps it:
//!
//! - [`variables`]: the one table of FMI variables and their bindings to the core;
//! - [`parameters`]: the parameter set the table's parameter rows bind to;
//! - [`description`]: `modelDescription.xml` generated from that table;
//! - [`documentation`]: the FMU's `documentation/index.html`, generated from the table too;
//! - [`types`]: the C types of the API;
//! - [`logger`]: messages to the master's (C-variadic) logger;
//! - [`state_machine`]: which call is allowed in which state (§4.2.4);
//! - [`instance`]: the semantics of the calls, as safe Rust on one instance;
//! - [`snapshot`]: FMU states and their versioned serialized form;
//! - [`guard`]: null/tag check, state check and `catch_unwind` around every call;
//! - [`exports`]: the 34 `extern "C"` functions, a few lines each around an instance method.
//!
//! There is no global mutable state: several instances can live in one process and be stepped
//! from different threads (one thread per instance at a time, as FMI requires).

pub mod description;
pub mod documentation;
pub mod exports;
pub mod guard;
pub mod instance;
pub mod logger;
pub mod parameters;
pub mod snapshot;
pub mod state_machine;
pub mod types;
pub mod variables;

/// Frees the rest states the library keeps for later instances ([`crate::rest_state`]) when
/// it is unloaded (dlclose) or the process exits: glibc runs the functions of `.fini_array`
/// then, so that a master that loads and unloads the FMU does not lose their memory.
#[cfg(target_os = "linux")]
#[used]
#[link_section = ".fini_array"]
static FORGET_REST_STATES_AT_UNLOAD: extern "C" fn() = forget_rest_states;

#[cfg(target_os = "linux")]
extern "C" fn forget_rest_states() {
    crate::rest_state::forget();
}

/// `modelIdentifier` of the co-simulation interface: the binary is
/// `binaries/linux64/TankSlosh.so` and the FMU `TankSlosh.fmu`.
pub const MODEL_IDENTIFIER: &str = "TankSlosh";
/// `modelName`.
pub const MODEL_NAME: &str = "TankSlosh";
/// The FMU's GUID (`guid` in modelDescription.xml), checked by fmi2Instantiate and stored in
/// every serialized FMU state. Change it when the variable table changes incompatibly.
pub const GUID: &str = "{fcb95ed5-9524-4862-82fd-5f68d9a7ffc0}";
