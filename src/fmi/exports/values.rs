//! Getting and setting values (FMI 2.0 standard §2.1.7), input and output derivatives
//! (§4.2.1) and directional derivatives (§2.1.9, not provided).
#![allow(non_snake_case)]

use super::args::{is_true, slice_arg, slice_arg_mut, string_arg};
use crate::fmi::guard::with_instance;
use crate::fmi::state_machine::FmiFunction;
use crate::fmi::types::*;
use crate::fmi::variables::{Value, VariableType};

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
                    instance.get_many(f, $variable_type, vrs, out, $store)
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
                    instance.set_many(f, $variable_type, vrs, values.iter().map(|&v| Some($wrap(v))))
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
/// `fmi2GetString`: the String parameters (`vtk.directory`). The returned pointers stay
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
            instance.get_strings(vrs, out)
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

/// `fmi2SetString`: the String parameters (`vtk.directory`), before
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
            let texts = values.iter().map(|&p| string_arg(p).map(Value::String));
            instance.set_many(f, VariableType::String, vrs, texts)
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
            instance.set_input_derivatives(vrs, orders, values)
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
