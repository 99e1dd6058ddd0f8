//! Which FMI function may be called in which state: FMI 2.0 standard §4.2.4 (state machine of
//! co-simulation, and its table of allowed calls), as a table.
//!
//! This FMU steps synchronously: `fmi2DoStep` never returns `fmi2Pending`, so the states
//! *stepInProgress* and *stepCanceled* are never entered and are not represented. The state
//! *startAndEnd* is "no instance" (only fmi2GetTypesPlatform, fmi2GetVersion and
//! fmi2Instantiate, which need none).
//!
//! Deviations from the table, both permissive and documented:
//! - `fmi2FreeInstance` is accepted in the fatal state too (the memory must be released).
//! - Inputs may be set in the instantiated state already (the table allows it for variables
//!   with `initial` exact/approx; inputs have no `initial`, and some masters set them before
//!   fmi2SetupExperiment). Which *variables* may be set in which state is decided in
//!   `instance.rs` (fixed parameters only before fmi2ExitInitializationMode).

use std::fmt;

/// State of an instance (§4.2.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FmiState {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// After a successful fmi2ExitInitializationMode or fmi2DoStep.
    StepComplete,
    /// After fmi2DoStep returned fmi2Discard.
    StepFailed,
    /// After fmi2Terminate.
    Terminated,
    /// After a call returned fmi2Error that leaves the instance unusable.
    Error,
    /// After a call returned fmi2Fatal (a panic was caught): only fmi2FreeInstance.
    Fatal,
}

impl FmiState {
    /// The state's name in messages (the standard's spelling).
    pub fn name(self) -> &'static str {
        match self {
            FmiState::Instantiated => "instantiated",
            FmiState::InitializationMode => "initializationMode",
            FmiState::StepComplete => "stepComplete",
            FmiState::StepFailed => "stepFailed",
            FmiState::Terminated => "terminated",
            FmiState::Error => "error",
            FmiState::Fatal => "fatal",
        }
    }

    const fn bit(self) -> u8 {
        1 << (self as u8)
    }

    /// Every state, for tests and documentation.
    pub const ALL: [FmiState; 7] = [
        FmiState::Instantiated,
        FmiState::InitializationMode,
        FmiState::StepComplete,
        FmiState::StepFailed,
        FmiState::Terminated,
        FmiState::Error,
        FmiState::Fatal,
    ];
}

impl fmt::Display for FmiState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Declares [`FmiFunction`], its list [`FmiFunction::ALL`] and [`FmiFunction::name`] from one
/// table, so the three cannot drift apart.
macro_rules! fmi_functions {
    ($($variant:ident => $c_name:literal,)*) => {
        /// The FMI 2.0 functions that take an instance (all but fmi2GetTypesPlatform,
        /// fmi2GetVersion and fmi2Instantiate).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum FmiFunction {
            $($variant,)*
        }

        impl FmiFunction {
            /// Every function, for tests.
            pub const ALL: &'static [FmiFunction] = &[$(FmiFunction::$variant,)*];

            /// The C name (`fmi2DoStep`, …).
            pub fn name(self) -> &'static str {
                match self {
                    $(FmiFunction::$variant => $c_name,)*
                }
            }
        }
    };
}

fmi_functions! {
    SetDebugLogging => "fmi2SetDebugLogging",
    FreeInstance => "fmi2FreeInstance",
    SetupExperiment => "fmi2SetupExperiment",
    EnterInitializationMode => "fmi2EnterInitializationMode",
    ExitInitializationMode => "fmi2ExitInitializationMode",
    Terminate => "fmi2Terminate",
    Reset => "fmi2Reset",
    GetReal => "fmi2GetReal",
    GetInteger => "fmi2GetInteger",
    GetBoolean => "fmi2GetBoolean",
    GetString => "fmi2GetString",
    SetReal => "fmi2SetReal",
    SetInteger => "fmi2SetInteger",
    SetBoolean => "fmi2SetBoolean",
    SetString => "fmi2SetString",
    GetFmuState => "fmi2GetFMUstate",
    SetFmuState => "fmi2SetFMUstate",
    FreeFmuState => "fmi2FreeFMUstate",
    SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
    SerializeFmuState => "fmi2SerializeFMUstate",
    DeSerializeFmuState => "fmi2DeSerializeFMUstate",
    GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
    SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
    GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
    DoStep => "fmi2DoStep",
    CancelStep => "fmi2CancelStep",
    GetStatus => "fmi2GetStatus",
    GetRealStatus => "fmi2GetRealStatus",
    GetIntegerStatus => "fmi2GetIntegerStatus",
    GetBooleanStatus => "fmi2GetBooleanStatus",
    GetStringStatus => "fmi2GetStringStatus",
}

// Sets of states as bit masks.
const INSTANTIATED: u8 = FmiState::Instantiated.bit();
const INIT: u8 = FmiState::InitializationMode.bit();
const STEP_COMPLETE: u8 = FmiState::StepComplete.bit();
const STEP_FAILED: u8 = FmiState::StepFailed.bit();
const TERMINATED: u8 = FmiState::Terminated.bit();
const ERROR: u8 = FmiState::Error.bit();
const FATAL: u8 = FmiState::Fatal.bit();
/// Every state that has a usable instance.
const ALIVE: u8 = INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
/// States in which values can be read (initialization mode and after).
const READABLE: u8 = INIT | STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR;
/// States in which values can be set (what may be set is decided per variable).
const SETTABLE: u8 = INSTANTIATED | INIT | STEP_COMPLETE;

impl FmiFunction {
    /// The states in which the function may be called (the §4.2.4 table).
    const fn allowed_states(self) -> u8 {
        use FmiFunction::*;
        match self {
            SetDebugLogging => ALIVE,
            FreeInstance => ALIVE | FATAL,
            SetupExperiment | EnterInitializationMode => INSTANTIATED,
            ExitInitializationMode => INIT,
            Terminate => STEP_COMPLETE | STEP_FAILED,
            Reset => ALIVE,
            GetReal | GetInteger | GetBoolean | GetString => READABLE,
            SetReal | SetInteger | SetBoolean | SetString => SETTABLE,
            GetFmuState
            | SetFmuState
            | FreeFmuState
            | SerializedFmuStateSize
            | SerializeFmuState
            | DeSerializeFmuState => ALIVE,
            GetDirectionalDerivative => READABLE,
            SetRealInputDerivatives => SETTABLE,
            GetRealOutputDerivatives => STEP_COMPLETE | STEP_FAILED | TERMINATED | ERROR,
            DoStep => STEP_COMPLETE,
            // Only in stepInProgress, which this synchronous FMU never enters.
            CancelStep => 0,
            GetStatus | GetRealStatus | GetIntegerStatus | GetBooleanStatus | GetStringStatus => {
                STEP_COMPLETE | STEP_FAILED | TERMINATED
            }
        }
    }

    /// Whether the function may be called in a state.
    pub fn is_allowed_in(self, state: FmiState) -> bool {
        self.allowed_states() & state.bit() != 0
    }

    /// The message logged when the call is refused.
    pub fn illegal_call_message(self, state: FmiState) -> String {
        let hint = match (self, state) {
            (FmiFunction::CancelStep, _) => {
                " (this FMU steps synchronously: fmi2DoStep never returns fmi2Pending, so there is no step to cancel)"
            }
            (FmiFunction::DoStep, FmiState::StepFailed) => {
                " (the last step was discarded: restore a state with fmi2SetFMUstate, or call fmi2Terminate or fmi2Reset)"
            }
            (FmiFunction::DoStep, FmiState::Instantiated | FmiState::InitializationMode) => {
                " (call fmi2EnterInitializationMode and fmi2ExitInitializationMode first)"
            }
            (_, FmiState::Fatal) => " (a fatal error occurred; only fmi2FreeInstance is possible)",
            _ => "",
        };
        format!("{}: Illegal call sequence in state {}{}", self.name(), state.name(), hint)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_free_instance_after_fatal() {
        for &f in FmiFunction::ALL {
            assert_eq!(
                f.is_allowed_in(FmiState::Fatal),
                f == FmiFunction::FreeInstance,
                "{}",
                f.name()
            );
        }
    }

    #[test]
    fn do_step_only_after_a_completed_step() {
        for s in FmiState::ALL {
            assert_eq!(FmiFunction::DoStep.is_allowed_in(s), s == FmiState::StepComplete);
        }
    }

    #[test]
    fn message_names_function_and_state() {
        let m = FmiFunction::DoStep.illegal_call_message(FmiState::Instantiated);
        assert!(m.starts_with("fmi2DoStep: Illegal call sequence in state instantiated"), "{m}");
    }
}
