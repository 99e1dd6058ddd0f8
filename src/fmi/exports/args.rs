//! Raw C arguments turned into Rust values, in one place: slices, strings, out-pointers and
//! FMU-state boxes. Every function here checks what can be checked (NULL, alignment, tags) and
//! relies on the FMI 2.0 calling contract for the rest.

use crate::fmi::instance::Instance;
use crate::fmi::snapshot::{FmuSnapshot, FmuStateBox, STATE_BOX_TAG};
use crate::fmi::state_machine::FmiFunction;
use crate::fmi::types::{Boolean, FmuStatePointer, Status, FMI2_FALSE};
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// A C array argument as a slice: empty for a zero count (the pointer may then be NULL);
/// `None` for NULL or misaligned pointers with a nonzero count, or an impossible count.
///
/// # Safety
/// A non-null `ptr` must point to `len` initialized `T`s that stay valid for `'a`.
pub unsafe fn slice_arg<'a, T>(ptr: *const T, len: usize) -> Option<&'a [T]> {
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
pub unsafe fn slice_arg_mut<'a, T>(ptr: *mut T, len: usize) -> Option<&'a mut [T]> {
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
pub unsafe fn string_arg(ptr: *const c_char) -> Option<String> {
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
pub unsafe fn out_arg<'a, T>(ptr: *mut T) -> Option<&'a mut T> {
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
pub unsafe fn state_box<'a>(state: FmuStatePointer) -> Option<&'a mut FmuStateBox> {
    let ptr = state.cast::<FmuStateBox>();
    if ptr.is_null() || !ptr.is_aligned() {
        return None;
    }
    // SAFETY: by contract a live FmuStateBox.
    let boxed = unsafe { &mut *ptr };
    (boxed.tag == STATE_BOX_TAG).then_some(boxed)
}

/// Runs a body that needs no instance, turning a panic into `fallback`.
pub fn guarded<T>(fallback: T, body: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(fallback)
}

pub fn is_true(b: Boolean) -> bool {
    b != FMI2_FALSE
}

/// Stores a snapshot into an `fmi2FMUstate*` slot (fmi2GetFMUstate, fmi2DeSerializeFMUstate,
/// §2.1.8): a new state when `*slot` is NULL, else the live state `*slot` overwritten.
///
/// # Safety
/// A non-NULL `*slot` must be NULL or a state of this library not yet freed (as [`state_box`]).
pub unsafe fn put_snapshot(
    instance: &Instance,
    function: FmiFunction,
    slot: &mut FmuStatePointer,
    snapshot: FmuSnapshot,
) -> Status {
    if slot.is_null() {
        *slot = Box::into_raw(FmuStateBox::new(snapshot)).cast();
        return Status::Ok;
    }
    // SAFETY: forwarded contract.
    match unsafe { state_box(*slot) } {
        Some(existing) => {
            existing.snapshot = snapshot;
            Status::Ok
        }
        None => {
            instance.error(function, "*FMUstate is neither NULL nor a live FMU state of this FMU")
        }
    }
}
