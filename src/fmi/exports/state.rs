//! FMU states: get, set, free, serialize and deserialize (FMI 2.0 standard §2.1.8).
#![allow(non_snake_case)]

use super::args::{out_arg, put_snapshot, slice_arg, slice_arg_mut, state_box};
use crate::fmi::guard::with_instance;
use crate::fmi::instance::Instance;
use crate::fmi::snapshot::{self, FmuStateBox};
use crate::fmi::state_machine::FmiFunction;
use crate::fmi::types::*;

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
            put_snapshot(instance, f, slot, instance.snapshot())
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
            match snapshot::deserialize(bytes) {
                Ok(snapshot) => put_snapshot(instance, f, slot, snapshot),
                Err(e) => instance.error(f, &e.to_string()),
            }
        })
    }
}
