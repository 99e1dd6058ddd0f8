//! Getting and setting variables (FMI 2.0 standard §2.1.7, §4.2.1), with the per-variable
//! rules of the module doc of [`super`].

use super::{Instance, Outcome};
use crate::fmi::state_machine::{FmiFunction, FmiState};
use crate::fmi::types::Status;
use crate::fmi::variables::{
    find, find_any_type, Binding, Causality, Value, Variable, VariableType,
};
use std::ffi::{c_char, CString};

impl Instance {
    /// Looks a value reference up for a type, with a message naming the problem.
    pub(super) fn variable(
        &self,
        function: FmiFunction,
        variable_type: VariableType,
        vr: u32,
    ) -> Outcome<(usize, &'static Variable)> {
        find(variable_type, vr).ok_or_else(|| {
            let why = match find_any_type(vr) {
                Some(v) => format!(
                    "value reference {vr} is {} of type {}, not {}",
                    v.name,
                    v.variable_type.xml_name(),
                    variable_type.xml_name()
                ),
                None => format!(
                    "unknown value reference {vr} (no {} variable has it)",
                    variable_type.xml_name()
                ),
            };
            self.refuse(function, Status::Error, why)
        })
    }

    /// The value of one variable (fmi2GetReal/Integer/Boolean, §2.1.7). Outputs come from the
    /// simulation; in initialization mode it is built on demand (calculated initial values).
    /// A non-finite output is refused, never returned.
    pub(super) fn get_value(
        &mut self,
        function: FmiFunction,
        variable_type: VariableType,
        vr: u32,
    ) -> Outcome<Value> {
        let (index, variable) = self.variable(function, variable_type, vr)?;
        if !variable.causality.is_computed() {
            return self.values[index].clone().ok_or_else(|| {
                self.refuse(
                    function,
                    Status::Error,
                    format!("{} has no stored value", variable.name),
                )
            });
        }
        if self.state == FmiState::InitializationMode {
            self.ensure_simulation(function)?;
        }
        let Some(simulation) = &self.simulation else {
            return Err(self.refuse(
                function,
                Status::Error,
                format!("{} is not available: the simulation was never initialized", variable.name),
            ));
        };
        match variable.computed(simulation.outputs(), simulation.config()) {
            Some(Value::Real(x)) if !x.is_finite() => Err(self.refuse(
                function,
                Status::Error,
                format!("output {} = {x} is not finite; refusing to return it", variable.name),
            )),
            Some(v) => Ok(v),
            None => {
                Err(self.refuse(function, Status::Error, format!("{} has no value", variable.name)))
            }
        }
    }

    /// Sets one variable (fmi2SetReal/Integer/Boolean, §2.1.7, with the rules of the module
    /// doc).
    pub(super) fn set_value(
        &mut self,
        function: FmiFunction,
        variable_type: VariableType,
        vr: u32,
        value: Value,
    ) -> Outcome<()> {
        let (index, variable) = self.variable(function, variable_type, vr)?;
        match variable.causality {
            Causality::Output | Causality::CalculatedParameter | Causality::Local => {
                let what = match variable.causality {
                    Causality::Output => "an output",
                    Causality::CalculatedParameter => "a calculated parameter",
                    _ => "a local variable",
                };
                return Err(self.refuse(function, Status::Error, format!("{} is {what} and cannot be set", variable.name)));
            }
            Causality::Parameter if !matches!(self.state, FmiState::Instantiated | FmiState::InitializationMode) => {
                return Err(self.refuse(
                    function,
                    Status::Error,
                    format!(
                        "{} is a fixed parameter: it can only be set before fmi2ExitInitializationMode (state {})",
                        variable.name, self.state
                    ),
                ))
            }
            _ => {}
        }
        if let Value::Real(x) = value {
            if !x.is_finite() {
                self.refused_values.retain(|(i, _)| *i != index);
                self.refused_values.push((index, x));
                return Err(self.refuse(
                    function,
                    Status::Error,
                    format!(
                        "{} = {x} is not finite: refused, the previous value is kept",
                        variable.name
                    ),
                ));
            }
        }
        self.refused_values.retain(|(i, _)| *i != index);
        self.values[index] = Some(value);
        if matches!(self.state, FmiState::Instantiated | FmiState::InitializationMode) {
            self.simulation_is_current = false;
        }
        Ok(())
    }

    /// fmi2SetRealInputDerivatives (§4.2.1): derivatives of order 1 or 2 of the six pose inputs,
    /// used at the next communication point only.
    fn set_input_derivative(&mut self, vr: u32, order: i32, value: f64) -> Outcome<()> {
        let f = FmiFunction::SetRealInputDerivatives;
        let (_, variable) = self.variable(f, VariableType::Real, vr)?;
        let channel = match variable.binding {
            Binding::Pose(channel) => Some(channel),
            _ => None,
        };
        let Some(channel) = channel else {
            return Err(self.refuse(
                f,
                Status::Error,
                format!(
                    "{}: derivatives are accepted for the pose inputs tank.x ... tank.yaw only",
                    variable.name
                ),
            ));
        };
        if !(1..=2).contains(&order) {
            return Err(self.refuse(
                f,
                Status::Error,
                format!("{}: derivative order {order} is not 1 or 2", variable.name),
            ));
        }
        if !value.is_finite() {
            return Err(self.refuse(
                f,
                Status::Error,
                format!("derivative of order {order} of {} = {value} is not finite", variable.name),
            ));
        }
        self.input_derivatives[(order - 1) as usize][channel] = Some(value);
        if matches!(self.state, FmiState::Instantiated | FmiState::InitializationMode) {
            self.simulation_is_current = false;
        }
        Ok(())
    }

    /// fmi2GetReal/Integer/Boolean: every element is processed, the worst status returned;
    /// `store` converts a value into its C slot (`None`: not of the slot's type).
    pub fn get_many<T>(
        &mut self,
        function: FmiFunction,
        variable_type: VariableType,
        vrs: &[u32],
        out: &mut [T],
        store: impl Fn(Value) -> Option<T>,
    ) -> Status {
        let mut status = Status::Ok;
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            match self.get_value(function, variable_type, vr).map(&store) {
                Ok(Some(v)) => *slot = v,
                Ok(None) => status = status.max(Status::Error),
                Err(s) => status = status.max(s),
            }
        }
        status
    }

    /// fmi2SetReal/Integer/Boolean/String: every element is processed, the worst status
    /// returned; `None` is a NULL string (refused, the previous value kept).
    pub fn set_many(
        &mut self,
        function: FmiFunction,
        variable_type: VariableType,
        vrs: &[u32],
        values: impl IntoIterator<Item = Option<Value>>,
    ) -> Status {
        let mut status = Status::Ok;
        for (i, (&vr, value)) in vrs.iter().zip(values).enumerate() {
            let outcome = match value {
                Some(value) => self.set_value(function, variable_type, vr, value),
                None => Err(self.null_argument(
                    function,
                    &format!("value[{i}] (the string for value reference {vr})"),
                )),
            };
            if let Err(s) = outcome {
                status = status.max(s);
            }
        }
        status
    }

    /// fmi2GetString (§2.1.7): the pointers written into `out` point to C copies kept by the
    /// instance until its next fmi2GetString call (the standard's lifetime for returned
    /// strings); elements that fail are left as they were. A NUL inside a string (possible only
    /// from a deserialized state) ends it there.
    pub fn get_strings(&mut self, vrs: &[u32], out: &mut [*const c_char]) -> Status {
        let f = FmiFunction::GetString;
        let mut status = Status::Ok;
        let mut kept = Vec::with_capacity(vrs.len());
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            match self.get_value(f, VariableType::String, vr) {
                Ok(Value::String(text)) => {
                    let cut = text.split('\0').next().unwrap_or("");
                    let c_text = CString::new(cut).unwrap_or_default();
                    *slot = c_text.as_ptr();
                    kept.push(c_text);
                }
                Ok(_) => status = status.max(Status::Error),
                Err(s) => status = status.max(s),
            }
        }
        self.returned_strings = kept;
        status
    }

    /// fmi2SetRealInputDerivatives: every element is processed, the worst status returned.
    pub fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Status {
        let mut status = Status::Ok;
        for ((&vr, &order), &value) in vrs.iter().zip(orders).zip(values) {
            if let Err(s) = self.set_input_derivative(vr, order, value) {
                status = status.max(s);
            }
        }
        status
    }
}
