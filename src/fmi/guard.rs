//! The boundary between C and Rust for calls on an instance: pointer check, state-machine
//! check, and `catch_unwind`.
//!
//! A panic that reaches an `extern "C"` function aborts the host process (Rust ≥ 1.81), i.e.
//! the user's whole co-simulation. Every export therefore runs its body inside
//! [`std::panic::catch_unwind`]; a caught panic is logged, the instance enters the fatal state
//! (FMI 2.0 standard §2.1.3, fmi2Fatal) and refuses every further call except
//! fmi2FreeInstance. Other instances are not affected (there is no global state).

use super::instance::Instance;
use super::state_machine::FmiFunction;
use super::types::{Component, Status};
use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Tag at the start of every live instance: a cheap check that a component handed back by the
/// master is one of ours and not yet freed.
pub const INSTANCE_TAG: u64 = 0x544b_534c_4f53_4831; // "TKSLOSH1"

/// What an `fmi2Component` points to.
#[repr(C)]
pub struct InstanceBox {
    /// [`INSTANCE_TAG`] while alive; 0 once freed.
    pub tag: u64,
    pub instance: Instance,
}

/// The text of a panic payload.
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// The instance behind a component pointer, if the pointer is non-null, aligned and tagged.
///
/// # Safety
/// `component` must be NULL or a pointer returned by fmi2Instantiate (the FMI contract); the
/// tag check catches some, not all, violations of that contract.
pub unsafe fn instance_box<'a>(component: Component) -> Option<&'a mut InstanceBox> {
    let ptr = component.cast::<InstanceBox>();
    if ptr.is_null() || !ptr.is_aligned() {
        return None;
    }
    // SAFETY: non-null, aligned, and by the FMI contract a live InstanceBox from fmi2Instantiate;
    // only one call per instance runs at a time (FMI 2.0 §2.1: an instance is not called
    // concurrently).
    let instance = unsafe { &mut *ptr };
    (instance.tag == INSTANCE_TAG).then_some(instance)
}

/// Runs `body` on the instance behind `component` for `function`: NULL or unknown components
/// give fmi2Error (nothing to log to); a call not allowed in the instance's state is logged
/// and refused with fmi2Error; a panic in `body` gives fmi2Fatal.
///
/// # Safety
/// As [`instance_box`].
pub unsafe fn with_instance(
    component: Component,
    function: FmiFunction,
    body: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    // SAFETY: forwarded contract.
    let Some(boxed) = (unsafe { instance_box(component) }) else {
        return Status::Error;
    };
    let instance = &mut boxed.instance;
    let state = instance.state();
    if !function.is_allowed_in(state) {
        let message = function.illegal_call_message(state);
        let _ = catch_unwind(AssertUnwindSafe(|| instance.logger().log(Status::Error, &message)));
        return Status::Error;
    }
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        instance.logger().debug("logCalls", function.name());
        body(&mut *instance)
    }));
    match outcome {
        Ok(status) => status,
        Err(payload) => {
            let message = panic_message(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| instance.enter_fatal(function, &message)));
            Status::Fatal
        }
    }
}
