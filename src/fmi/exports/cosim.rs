//! Co-simulation stepping and status (FMI 2.0 standard §4.2.2, §4.2.3).
#![allow(non_snake_case)]

use super::args::out_arg;
use crate::fmi::guard::with_instance;
use crate::fmi::instance::Instance;
use crate::fmi::state_machine::FmiFunction;
use crate::fmi::types::*;
use std::ffi::c_int;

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
