//! The C types of the FMI 2.0 API (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`; FMI 2.0
//! standard §2.1.2–§2.1.5, §4.2), written once so that every export uses the same ABI.
//!
//! Enumerations that *arrive* from the master (`fmi2Type`, `fmi2StatusKind`) are taken as
//! `c_int` and converted with a check: a C enum holding an unexpected value must never become
//! an invalid Rust enum. [`Status`] only ever leaves the FMU, so it is a `#[repr(C)]` enum.

use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`: the opaque instance pointer handed to the master.
pub type Component = *mut c_void;
/// `fmi2ComponentEnvironment`: the master's pointer, passed back to its logger unchanged.
pub type ComponentEnvironment = *mut c_void;
/// `fmi2FMUstate`: an opaque snapshot pointer (§2.1.8).
pub type FmuStatePointer = *mut c_void;
/// `fmi2ValueReference`.
pub type ValueReference = c_uint;
/// `fmi2Real`.
pub type Real = f64;
/// `fmi2Integer`.
pub type Integer = c_int;
/// `fmi2Boolean` (an `int`: 0 false, anything else true).
pub type Boolean = c_int;
/// `fmi2String`.
pub type FmiString = *const c_char;
/// `fmi2Byte`.
pub type Byte = c_char;

/// `fmi2True`.
pub const FMI2_TRUE: Boolean = 1;
/// `fmi2False`.
pub const FMI2_FALSE: Boolean = 0;

/// `fmi2Status` (§2.1.3).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
    Pending = 5,
}

impl Status {
    /// The status as the C `int` written through `fmi2Status*` out-arguments.
    pub fn code(self) -> c_int {
        self as c_int
    }
    /// The name used in log messages and tests (`fmi2OK`, `fmi2Error`, …).
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        }
    }
}

/// `fmi2Type` values (§2.1.5): `fmi2ModelExchange` = 0, `fmi2CoSimulation` = 1.
pub const FMI2_MODEL_EXCHANGE: c_int = 0;
/// See [`FMI2_MODEL_EXCHANGE`].
pub const FMI2_CO_SIMULATION: c_int = 1;

/// `fmi2StatusKind` (§4.2.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    /// `fmi2DoStepStatus` = 0.
    DoStepStatus,
    /// `fmi2PendingStatus` = 1.
    PendingStatus,
    /// `fmi2LastSuccessfulTime` = 2.
    LastSuccessfulTime,
    /// `fmi2Terminated` = 3.
    Terminated,
}

impl StatusKind {
    /// Checked conversion from the C enum value.
    pub fn from_code(code: c_int) -> Option<Self> {
        match code {
            0 => Some(StatusKind::DoStepStatus),
            1 => Some(StatusKind::PendingStatus),
            2 => Some(StatusKind::LastSuccessfulTime),
            3 => Some(StatusKind::Terminated),
            _ => None,
        }
    }
}

/// `fmi2CallbackLogger`: `void logger(env, instanceName, status, category, message, ...)`.
///
/// C-variadic: the message is a printf format. This FMU always passes the format `"%s"` and its
/// text as the single variadic argument, so that a `%` in a message is never interpreted.
/// Declaring and *calling* a C-variadic function pointer is stable Rust.
pub type LoggerFunction = unsafe extern "C" fn(
    environment: ComponentEnvironment,
    instance_name: FmiString,
    status: c_int,
    category: FmiString,
    message: FmiString,
    ...
);
/// `fmi2CallbackAllocateMemory` (unused: `canNotUseMemoryManagementFunctions="true"`).
pub type AllocateMemoryFunction =
    unsafe extern "C" fn(n_objects: usize, size: usize) -> *mut c_void;
/// `fmi2CallbackFreeMemory` (unused).
pub type FreeMemoryFunction = unsafe extern "C" fn(object: *mut c_void);
/// `fmi2StepFinished` (unused: `fmi2DoStep` is synchronous).
pub type StepFinishedFunction =
    unsafe extern "C" fn(environment: ComponentEnvironment, status: c_int);

/// `fmi2CallbackFunctions` (§2.1.5). Every pointer may be NULL (fmpy passes no `stepFinished`;
/// some masters pass no logger), hence `Option` (a NULL function pointer is `None`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFunction>,
    pub allocate_memory: Option<AllocateMemoryFunction>,
    pub free_memory: Option<FreeMemoryFunction>,
    pub step_finished: Option<StepFinishedFunction>,
    pub component_environment: ComponentEnvironment,
}
