//! The 34 functions of the FMI 2.0 C API (25 common + 9 co-simulation; standard §2.1 and
//! §4.2), exported under their plain `fmi2*` names.
//!
//! Each export is a thin shim: raw pointers are checked and turned into slices or strings in
//! one place (`slice_arg`, `slice_arg_mut`, `string_arg`), then the safe
//! [`Instance`] method runs inside the guard ([`with_instance`]: state-machine check and
//! `catch_unwind`). Functions behind capabilities this FMU does not declare
//! (`providesDirectionalDerivative`, `maxOutputDerivativeOrder` > 0, asynchronous steps) are
//! exported all the same, since importers bind every symbol at load, and log and return
//! fmi2Error.
#![allow(non_snake_case)]

use super::guard::{instance_box, with_instance, InstanceBox, INSTANCE_TAG};
use super::instance::Instance;
use super::logger::Logger;
use super::snapshot::{self, FmuStateBox, STATE_BOX_TAG};
use super::state_machine::FmiFunction;
use super::types::*;
use super::variables::{Value, VariableType};
use super::GUID;
use std::ffi::{c_char, c_int, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// A C array argument as a slice: empty for a zero count (the pointer may then be NULL);
/// `None` for NULL or misaligned pointers with a nonzero count, or an impossible count.
///
/// # Safety
/// A non-null `ptr` must point to `len` initialized `T`s that stay valid for `'a`.
unsafe fn slice_arg<'a, T>(ptr: *const T, len: usize) -> Option<&'a [T]> {
    if len == 0 {
        return Some(&[]);
    }
    if ptr.is_null()
        || !ptr.is_aligned()
        || len > isize::MAX as usize / std::mem::size_of::<T>().max(1)
    {
        return None;
    }
    // SAFETY: checked above; the rest is the caller's (the FMI master's) contract.
    Some(unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// The mutable counterpart of [`slice_arg`] (output arrays).
///
/// # Safety
/// A non-null `ptr` must point to `len` writable `T`s, not aliased, valid for `'a`.
unsafe fn slice_arg_mut<'a, T>(ptr: *mut T, len: usize) -> Option<&'a mut [T]> {
    if len == 0 {
        return Some(&mut []);
    }
    if ptr.is_null()
        || !ptr.is_aligned()
        || len > isize::MAX as usize / std::mem::size_of::<T>().max(1)
    {
        return None;
    }
    // SAFETY: checked above; the rest is the caller's contract.
    Some(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
}

/// A C string argument copied into a Rust string (invalid UTF-8 replaced); `None` for NULL.
///
/// # Safety
/// A non-null `ptr` must point to a NUL-terminated string.
unsafe fn string_arg(ptr: *const c_char) -> Option<String> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-null and NUL-terminated by contract.
    Some(unsafe { CStr::from_ptr(ptr) }.to_string_lossy().into_owned())
}

/// A single out-argument as a reference; `None` for NULL or misaligned.
///
/// # Safety
/// A non-null `ptr` must be writable for one `T`.
unsafe fn out_arg<'a, T>(ptr: *mut T) -> Option<&'a mut T> {
    if ptr.is_null() || !ptr.is_aligned() {
        return None;
    }
    // SAFETY: checked above; writable by contract.
    Some(unsafe { &mut *ptr })
}

/// The snapshot box behind an `fmi2FMUstate`, if non-null, aligned and tagged.
///
/// # Safety
/// `state` must be NULL or a pointer returned by fmi2GetFMUstate/fmi2DeSerializeFMUstate of
/// this library and not yet freed (the tag check catches some violations).
unsafe fn state_box<'a>(state: FmuStatePointer) -> Option<&'a mut FmuStateBox> {
    let ptr = state.cast::<FmuStateBox>();
    if ptr.is_null() || !ptr.is_aligned() {
        return None;
    }
    // SAFETY: by contract a live FmuStateBox.
    let boxed = unsafe { &mut *ptr };
    (boxed.tag == STATE_BOX_TAG).then_some(boxed)
}

/// Runs a body that needs no instance, turning a panic into `fallback`.
fn guarded<T>(fallback: T, body: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(fallback)
}

fn is_true(b: Boolean) -> bool {
    b != FMI2_FALSE
}

// ---------------------------------------------------------------------------------------------
// Inquire platform and version (§2.1.4)
// ---------------------------------------------------------------------------------------------

/// `fmi2GetTypesPlatform`: "default".
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: "2.0".
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging` (§2.1.5).
///
/// # Safety
/// FMI 2.0 calling contract (valid component, `categories` holds `n_categories` strings).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Component,
    logging_on: Boolean,
    n_categories: usize,
    categories: *const FmiString,
) -> Status {
    let f = FmiFunction::SetDebugLogging;
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, f, |instance| {
            let Some(pointers) = slice_arg(categories, n_categories) else {
                return instance.null_argument(f, "categories");
            };
            let mut names = Vec::with_capacity(pointers.len());
            for &p in pointers {
                match string_arg(p) {
                    Some(name) => names.push(name),
                    None => return instance.null_argument(f, "a category name"),
                }
            }
            instance.set_debug_logging(is_true(logging_on), &names)
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Creation and destruction (§2.1.5)
// ---------------------------------------------------------------------------------------------

/// `fmi2Instantiate` (§2.1.5): NULL (after logging, if a logger is given) for a NULL or empty
/// instance name, a wrong GUID, or a type other than fmi2CoSimulation. Every string and the
/// callback struct's contents are copied.
///
/// # Safety
/// FMI 2.0 calling contract (strings NUL-terminated or NULL; `functions` NULL or valid).
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: FmiString,
    fmu_type: c_int,
    fmu_guid: FmiString,
    _fmu_resource_location: FmiString,
    functions: *const CallbackFunctions,
    _visible: Boolean,
    logging_on: Boolean,
) -> Component {
    guarded(std::ptr::null_mut(), || {
        // SAFETY: FMI contract; copies of everything kept.
        let callbacks = if functions.is_null() || !functions.is_aligned() {
            None
        } else {
            Some(unsafe { *functions })
        };
        let name = unsafe { string_arg(instance_name) };
        let guid = unsafe { string_arg(fmu_guid) };
        let logger = Logger::new(
            callbacks.and_then(|cb| cb.logger),
            callbacks.map_or(std::ptr::null_mut(), |cb| cb.component_environment),
            name.as_deref().unwrap_or(""),
            is_true(logging_on),
        );
        let refuse = |why: String| {
            logger.log(Status::Error, &format!("fmi2Instantiate: {why}"));
            std::ptr::null_mut()
        };
        let name = match name {
            Some(n) if !n.is_empty() => n,
            Some(_) => return refuse("the instance name is empty".to_string()),
            None => return refuse("the instance name is NULL".to_string()),
        };
        if fmu_type != FMI2_CO_SIMULATION {
            return refuse(format!(
                "instance {name}: fmuType = {fmu_type} is not fmi2CoSimulation ({FMI2_CO_SIMULATION}); TankSlosh is a co-simulation FMU only"
            ));
        }
        match guid {
            Some(g) if g == GUID => {}
            Some(g) => {
                return refuse(format!(
                    "instance {name}: GUID {g} does not match this binary's {GUID} (modelDescription.xml and binary from different builds?)"
                ))
            }
            None => return refuse(format!("instance {name}: the GUID is NULL")),
        }
        logger.debug("logEvents", &format!("fmi2Instantiate: instance {name} created"));
        let boxed = Box::new(InstanceBox { tag: INSTANCE_TAG, instance: Instance::new(logger) });
        Box::into_raw(boxed).cast()
    })
}

/// `fmi2FreeInstance` (§2.1.5): NULL is ignored; accepted in every state, fatal included.
///
/// # Safety
/// `c` is NULL or a live component, not used again afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    guarded((), || {
        // SAFETY: FMI contract.
        if let Some(boxed) = unsafe { instance_box(c) } {
            boxed.tag = 0;
            // SAFETY: the pointer came from Box::into_raw in fmi2Instantiate.
            drop(unsafe { Box::from_raw(c.cast::<InstanceBox>()) });
        }
    })
}

// ---------------------------------------------------------------------------------------------
// Initialization, termination, reset (§2.1.6)
// ---------------------------------------------------------------------------------------------

/// `fmi2SetupExperiment`.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Component,
    tolerance_defined: Boolean,
    tolerance: Real,
    start_time: Real,
    stop_time_defined: Boolean,
    stop_time: Real,
) -> Status {
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, FmiFunction::SetupExperiment, |instance| {
            instance.setup_experiment(
                is_true(tolerance_defined).then_some(tolerance),
                start_time,
                is_true(stop_time_defined).then_some(stop_time),
            )
        })
    }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, FmiFunction::EnterInitializationMode, Instance::enter_initialization_mode)
    }
}

/// `fmi2ExitInitializationMode`: builds the simulation; outputs are valid afterwards.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, FmiFunction::ExitInitializationMode, Instance::exit_initialization_mode)
    }
}

/// `fmi2Terminate`.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Component) -> Status {
    // SAFETY: FMI contract.
    unsafe { with_instance(c, FmiFunction::Terminate, Instance::terminate) }
}

/// `fmi2Reset`: back to the freshly instantiated state.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Component) -> Status {
    // SAFETY: FMI contract.
    unsafe { with_instance(c, FmiFunction::Reset, Instance::reset) }
}

// ---------------------------------------------------------------------------------------------
// Getting and setting values (§2.1.7)
// ---------------------------------------------------------------------------------------------

/// Gets `vrs.len()` values of one type, converting each with `store`; all elements are
/// processed, the worst status returned.
fn get_values<T>(
    instance: &mut Instance,
    function: FmiFunction,
    variable_type: VariableType,
    vrs: &[ValueReference],
    out: &mut [T],
    store: impl Fn(Value) -> Option<T>,
) -> Status {
    let mut status = Status::Ok;
    for (vr, slot) in vrs.iter().zip(out.iter_mut()) {
        match instance.get_value(function, variable_type, *vr) {
            Ok(value) => match store(value) {
                Some(v) => *slot = v,
                None => status = status.max(Status::Error),
            },
            Err(s) => status = status.max(s),
        }
    }
    status
}

/// Sets `vrs.len()` values of one type; all elements are processed, the worst status returned.
fn set_values<T: Copy>(
    instance: &mut Instance,
    function: FmiFunction,
    variable_type: VariableType,
    vrs: &[ValueReference],
    values: &[T],
    wrap: impl Fn(T) -> Value,
) -> Status {
    let mut status = Status::Ok;
    for (vr, v) in vrs.iter().zip(values) {
        if let Err(s) = instance.set_value(function, variable_type, *vr, wrap(*v)) {
            status = status.max(s);
        }
    }
    status
}

macro_rules! getter {
    ($(#[$doc:meta])* $name:ident, $c_type:ty, $function:expr, $variable_type:expr, $store:expr) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// FMI 2.0 calling contract (`vr` and `value` hold `nvr` elements).
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Component, vr: *const ValueReference, nvr: usize, value: *mut $c_type) -> Status {
            let f = $function;
            // SAFETY: FMI contract; raw pointers become slices here only.
            unsafe {
                with_instance(c, f, |instance| {
                    let Some(vrs) = slice_arg(vr, nvr) else { return instance.null_argument(f, "vr") };
                    let Some(out) = slice_arg_mut(value, nvr) else { return instance.null_argument(f, "value") };
                    get_values(instance, f, $variable_type, vrs, out, $store)
                })
            }
        }
    };
}

macro_rules! setter {
    ($(#[$doc:meta])* $name:ident, $c_type:ty, $function:expr, $variable_type:expr, $wrap:expr) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// FMI 2.0 calling contract (`vr` and `value` hold `nvr` elements).
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Component, vr: *const ValueReference, nvr: usize, value: *const $c_type) -> Status {
            let f = $function;
            // SAFETY: FMI contract; raw pointers become slices here only.
            unsafe {
                with_instance(c, f, |instance| {
                    let Some(vrs) = slice_arg(vr, nvr) else { return instance.null_argument(f, "vr") };
                    let Some(values) = slice_arg(value, nvr) else { return instance.null_argument(f, "value") };
                    set_values(instance, f, $variable_type, vrs, values, $wrap)
                })
            }
        }
    };
}

getter!(
    /// `fmi2GetReal`: inputs and parameters as stored, outputs from the simulation (never
    /// non-finite).
    fmi2GetReal, Real, FmiFunction::GetReal, VariableType::Real,
    |v| match v { Value::Real(x) => Some(x), _ => None }
);
getter!(
    /// `fmi2GetInteger`.
    fmi2GetInteger, Integer, FmiFunction::GetInteger, VariableType::Integer,
    |v| match v { Value::Integer(i) => Some(i), _ => None }
);
getter!(
    /// `fmi2GetBoolean`.
    fmi2GetBoolean, Boolean, FmiFunction::GetBoolean, VariableType::Boolean,
    |v| match v { Value::Boolean(b) => Some(if b { FMI2_TRUE } else { FMI2_FALSE }), _ => None }
);
/// `fmi2GetString`: the String parameters (`output.directory`). The returned pointers stay
/// valid until the next fmi2GetString call on the instance (FMI 2.0 §2.1.7 requires them
/// until the next call of any function).
///
/// # Safety
/// FMI 2.0 calling contract (`vr` and `value` hold `nvr` elements).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut FmiString,
) -> Status {
    let f = FmiFunction::GetString;
    // SAFETY: FMI contract; raw pointers become slices here only.
    unsafe {
        with_instance(c, f, |instance| {
            let Some(vrs) = slice_arg(vr, nvr) else { return instance.null_argument(f, "vr") };
            let Some(out) = slice_arg_mut(value, nvr) else {
                return instance.null_argument(f, "value");
            };
            let mut status = Status::Ok;
            let mut texts = Vec::with_capacity(vrs.len());
            for &r in vrs {
                match instance.get_value(f, VariableType::String, r) {
                    Ok(Value::String(text)) => texts.push(Some(text)),
                    Ok(_) => {
                        status = status.max(Status::Error);
                        texts.push(None);
                    }
                    Err(s) => {
                        status = status.max(s);
                        texts.push(None);
                    }
                }
            }
            let found: Vec<String> = texts.iter().flatten().cloned().collect();
            let mut pointers = instance.hold_strings(found).into_iter();
            for (slot, text) in out.iter_mut().zip(&texts) {
                if text.is_some() {
                    if let Some(p) = pointers.next() {
                        *slot = p;
                    }
                }
            }
            status
        })
    }
}
setter!(
    /// `fmi2SetReal`: inputs in every settable state, fixed parameters before
    /// fmi2ExitInitializationMode; non-finite values refused (and remembered).
    fmi2SetReal, Real, FmiFunction::SetReal, VariableType::Real, Value::Real
);
setter!(
    /// `fmi2SetInteger`: the Integer parameters, before fmi2ExitInitializationMode.
    fmi2SetInteger, Integer, FmiFunction::SetInteger, VariableType::Integer, Value::Integer
);
setter!(
    /// `fmi2SetBoolean`: `motion.velocityInputs`, before fmi2ExitInitializationMode.
    fmi2SetBoolean, Boolean, FmiFunction::SetBoolean, VariableType::Boolean,
    |b: Boolean| Value::Boolean(is_true(b))
);

/// `fmi2SetString`: the String parameters (`output.directory`), before
/// fmi2ExitInitializationMode. Each string is copied; a NULL string is refused (fmi2Error,
/// the previous value is kept).
///
/// # Safety
/// FMI 2.0 calling contract (`vr` and `value` hold `nvr` elements; each non-NULL string is
/// NUL-terminated).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const FmiString,
) -> Status {
    let f = FmiFunction::SetString;
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, f, |instance| {
            let Some(vrs) = slice_arg(vr, nvr) else { return instance.null_argument(f, "vr") };
            let Some(values) = slice_arg(value, nvr) else {
                return instance.null_argument(f, "value");
            };
            let mut status = Status::Ok;
            for (i, (&r, &p)) in vrs.iter().zip(values).enumerate() {
                let Some(text) = string_arg(p) else {
                    status = status.max(instance.null_argument(
                        f,
                        &format!("value[{i}] (the string for value reference {r})"),
                    ));
                    continue;
                };
                if let Err(s) = instance.set_value(f, VariableType::String, r, Value::String(text))
                {
                    status = status.max(s);
                }
            }
            status
        })
    }
}

// ---------------------------------------------------------------------------------------------
// FMU state (§2.1.8)
// ---------------------------------------------------------------------------------------------

/// `fmi2GetFMUstate`: a new snapshot, or the snapshot `*state` overwritten if non-NULL.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut FmuStatePointer) -> Status {
    let f = FmiFunction::GetFmuState;
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, f, |instance| {
            let Some(slot) = out_arg(state) else { return instance.null_argument(f, "FMUstate") };
            let snapshot = instance.snapshot();
            if slot.is_null() {
                *slot = Box::into_raw(FmuStateBox::new(snapshot)).cast();
                return Status::Ok;
            }
            match state_box(*slot) {
                Some(existing) => {
                    existing.snapshot = snapshot;
                    Status::Ok
                }
                None => {
                    instance.error(f, "*FMUstate is neither NULL nor a live FMU state of this FMU")
                }
            }
        })
    }
}

/// `fmi2SetFMUstate`: also on a fresh, merely instantiated instance.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: FmuStatePointer) -> Status {
    let f = FmiFunction::SetFmuState;
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, f, |instance| match state_box(state) {
            Some(boxed) => instance.restore(&boxed.snapshot),
            None => {
                instance.null_argument(f, "FMUstate (or it is not a live FMU state of this FMU)")
            }
        })
    }
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it to NULL; a NULL `*state` is ignored.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut FmuStatePointer) -> Status {
    let f = FmiFunction::FreeFmuState;
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, f, |instance| {
            let Some(slot) = out_arg(state) else { return instance.null_argument(f, "FMUstate") };
            if slot.is_null() {
                return Status::Ok;
            }
            match state_box(*slot) {
                Some(boxed) => {
                    boxed.tag = 0;
                    drop(Box::from_raw(slot.cast::<FmuStateBox>()));
                    *slot = std::ptr::null_mut();
                    Status::Ok
                }
                None => instance.error(f, "*FMUstate is not a live FMU state of this FMU"),
            }
        })
    }
}

/// Serializes a live snapshot, logging failures.
fn serialized_bytes(
    instance: &Instance,
    function: FmiFunction,
    state: FmuStatePointer,
) -> Result<Vec<u8>, Status> {
    // SAFETY: FMI contract (a pointer from fmi2GetFMUstate/fmi2DeSerializeFMUstate).
    let Some(boxed) = (unsafe { state_box(state) }) else {
        return Err(instance
            .null_argument(function, "FMUstate (or it is not a live FMU state of this FMU)"));
    };
    snapshot::serialize(&boxed.snapshot).map_err(|e| instance.error(function, &e.to_string()))
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Component,
    state: FmuStatePointer,
    size: *mut usize,
) -> Status {
    let f = FmiFunction::SerializedFmuStateSize;
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, f, |instance| {
            let Some(size) = out_arg(size) else { return instance.null_argument(f, "size") };
            match serialized_bytes(instance, f, state) {
                Ok(bytes) => {
                    *size = bytes.len();
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi2SerializeFMUstate`: `size` must be the value of fmi2SerializedFMUstateSize.
///
/// # Safety
/// FMI 2.0 calling contract (`serialized` writable for `size` bytes).
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Component,
    state: FmuStatePointer,
    serialized: *mut Byte,
    size: usize,
) -> Status {
    let f = FmiFunction::SerializeFmuState;
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, f, |instance| {
            let bytes = match serialized_bytes(instance, f, state) {
                Ok(b) => b,
                Err(s) => return s,
            };
            let Some(out) = slice_arg_mut(serialized.cast::<u8>(), size) else {
                return instance.null_argument(f, "serializedState");
            };
            if out.len() != bytes.len() {
                return instance.error(
                    f,
                    &format!(
                        "size = {} must be the value of fmi2SerializedFMUstateSize ({})",
                        out.len(),
                        bytes.len()
                    ),
                );
            }
            out.copy_from_slice(&bytes);
            Status::Ok
        })
    }
}

/// `fmi2DeSerializeFMUstate`: truncated, corrupted or foreign bytes give fmi2Error.
///
/// # Safety
/// FMI 2.0 calling contract (`serialized` readable for `size` bytes).
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Component,
    serialized: *const Byte,
    size: usize,
    state: *mut FmuStatePointer,
) -> Status {
    let f = FmiFunction::DeSerializeFmuState;
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, f, |instance| {
            let Some(bytes) = slice_arg(serialized.cast::<u8>(), size) else {
                return instance.null_argument(f, "serializedState");
            };
            let Some(slot) = out_arg(state) else { return instance.null_argument(f, "FMUstate") };
            let snapshot = match snapshot::deserialize(bytes) {
                Ok(s) => s,
                Err(e) => return instance.error(f, &e.to_string()),
            };
            if slot.is_null() {
                *slot = Box::into_raw(FmuStateBox::new(snapshot)).cast();
                return Status::Ok;
            }
            match state_box(*slot) {
                Some(existing) => {
                    existing.snapshot = snapshot;
                    Status::Ok
                }
                None => {
                    instance.error(f, "*FMUstate is neither NULL nor a live FMU state of this FMU")
                }
            }
        })
    }
}

/// `fmi2GetDirectionalDerivative`: not provided (`providesDirectionalDerivative` is false).
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Component,
    _v_unknown_ref: *const ValueReference,
    _n_unknown: usize,
    _v_known_ref: *const ValueReference,
    _n_known: usize,
    _dv_known: *const Real,
    _dv_unknown: *mut Real,
) -> Status {
    let f = FmiFunction::GetDirectionalDerivative;
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, f, |instance| {
            instance.unsupported(f, "providesDirectionalDerivative is false")
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Co-simulation (§4.2)
// ---------------------------------------------------------------------------------------------

/// `fmi2SetRealInputDerivatives` (§4.2.1): derivatives of order 1–2 of the pose inputs for
/// the next fmi2DoStep (`canInterpolateInputs` is true).
///
/// # Safety
/// FMI 2.0 calling contract (`vr`, `order`, `value` hold `nvr` elements).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    order: *const Integer,
    value: *const Real,
) -> Status {
    let f = FmiFunction::SetRealInputDerivatives;
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, f, |instance| {
            let Some(vrs) = slice_arg(vr, nvr) else { return instance.null_argument(f, "vr") };
            let Some(orders) = slice_arg(order, nvr) else {
                return instance.null_argument(f, "order");
            };
            let Some(values) = slice_arg(value, nvr) else {
                return instance.null_argument(f, "value");
            };
            let mut status = Status::Ok;
            for ((&r, &o), &v) in vrs.iter().zip(orders).zip(values) {
                if let Err(s) = instance.set_input_derivative(r, o, v) {
                    status = status.max(s);
                }
            }
            status
        })
    }
}

/// `fmi2GetRealOutputDerivatives`: not provided (`maxOutputDerivativeOrder` = 0).
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const Integer,
    _value: *mut Real,
) -> Status {
    let f = FmiFunction::GetRealOutputDerivatives;
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, f, |instance| instance.unsupported(f, "maxOutputDerivativeOrder is 0"))
    }
}

/// `fmi2DoStep` (§4.2.2): synchronous; fmi2OK, fmi2Discard (the step failed, the state of
/// `currentCommunicationPoint` is kept) or fmi2Error.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Component,
    current_communication_point: Real,
    communication_step_size: Real,
    _no_set_fmu_state_prior_to_current_point: Boolean,
) -> Status {
    // SAFETY: FMI contract.
    unsafe {
        with_instance(c, FmiFunction::DoStep, |instance| {
            instance.do_step(current_communication_point, communication_step_size)
        })
    }
}

/// `fmi2CancelStep`: there is never a step in progress (synchronous); refused.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> Status {
    let f = FmiFunction::CancelStep;
    // SAFETY: FMI contract.
    unsafe { with_instance(c, f, |instance| instance.unsupported(f, "fmi2DoStep is synchronous")) }
}

/// Converts a status kind from C, logging unknown values.
fn status_kind(
    instance: &Instance,
    function: FmiFunction,
    kind: c_int,
) -> Result<StatusKind, Status> {
    StatusKind::from_code(kind)
        .ok_or_else(|| instance.error(function, &format!("unknown fmi2StatusKind {kind}")))
}

/// The shared body of the fmi2Get*Status functions: checks the output pointer and the kind,
/// then writes what `get` answers (an unavailable status writes nothing).
///
/// # Safety
/// FMI 2.0 calling contract (forwarded).
unsafe fn status_query<T>(
    c: Component,
    f: FmiFunction,
    kind: c_int,
    value: *mut T,
    get: impl FnOnce(&Instance, StatusKind) -> Result<T, Status>,
) -> Status {
    // SAFETY: forwarded FMI contract.
    unsafe {
        with_instance(c, f, |instance| {
            let Some(out) = out_arg(value) else { return instance.null_argument(f, "value") };
            match status_kind(instance, f, kind).and_then(|k| get(instance, k)) {
                Ok(v) => {
                    *out = v;
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi2GetStatus` (§4.2.3): fmi2DoStepStatus → fmi2OK.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: Component, kind: c_int, value: *mut c_int) -> Status {
    // SAFETY: FMI contract.
    unsafe {
        status_query(c, FmiFunction::GetStatus, kind, value, |i, k| {
            i.get_status(k).map(|s| s.code())
        })
    }
}

/// `fmi2GetRealStatus`: fmi2LastSuccessfulTime.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut Real) -> Status {
    // SAFETY: FMI contract.
    unsafe { status_query(c, FmiFunction::GetRealStatus, kind, value, |i, k| i.get_real_status(k)) }
}

/// `fmi2GetIntegerStatus`: no Integer status is defined by FMI 2.0; fmi2Discard.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Component,
    kind: c_int,
    value: *mut Integer,
) -> Status {
    let f = FmiFunction::GetIntegerStatus;
    // SAFETY: FMI contract.
    unsafe { status_query(c, f, kind, value, |i, k| Err(i.status_unavailable(f, k))) }
}

/// `fmi2GetBooleanStatus`: fmi2Terminated → false.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Component,
    kind: c_int,
    value: *mut Boolean,
) -> Status {
    // SAFETY: FMI contract.
    unsafe {
        status_query(c, FmiFunction::GetBooleanStatus, kind, value, |i, k| {
            i.get_boolean_status(k).map(|b| if b { FMI2_TRUE } else { FMI2_FALSE })
        })
    }
}

/// `fmi2GetStringStatus`: fmi2PendingStatus has no meaning for a synchronous FMU; fmi2Discard.
///
/// # Safety
/// FMI 2.0 calling contract.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Component,
    kind: c_int,
    value: *mut FmiString,
) -> Status {
    let f = FmiFunction::GetStringStatus;
    // SAFETY: FMI contract.
    unsafe { status_query(c, f, kind, value, |i, k| Err(i.status_unavailable(f, k))) }
}
