//! Platform and version, creation and destruction, initialization, termination and reset
//! (FMI 2.0 standard §2.1.4–§2.1.6).
#![allow(non_snake_case)]

use super::args::{guarded, is_true, slice_arg, string_arg};
use crate::fmi::guard::{instance_box, with_instance, InstanceBox, INSTANCE_TAG};
use crate::fmi::instance::Instance;
use crate::fmi::logger::Logger;
use crate::fmi::state_machine::FmiFunction;
use crate::fmi::types::*;
use std::ffi::{c_char, c_int};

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
        // SAFETY: FMI contract; copies of everything are kept.
        let callbacks =
            (!functions.is_null() && functions.is_aligned()).then(|| unsafe { *functions });
        let name = unsafe { string_arg(instance_name) };
        let guid = unsafe { string_arg(fmu_guid) };
        let logger = Logger::new(
            callbacks.and_then(|cb| cb.logger),
            callbacks.map_or(std::ptr::null_mut(), |cb| cb.component_environment),
            name.as_deref().unwrap_or(""),
            is_true(logging_on),
        );
        match Instance::instantiate(logger, name.as_deref(), fmu_type, guid.as_deref()) {
            Some(instance) => {
                Box::into_raw(Box::new(InstanceBox { tag: INSTANCE_TAG, instance })).cast()
            }
            None => std::ptr::null_mut(),
        }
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
