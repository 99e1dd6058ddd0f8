//! One row of the variable table: a `ScalarVariable` (FMI 2.0 standard §2.2.7) and its
//! binding to the FMU's parameters, inputs or outputs. Reading and writing a variable goes
//! through its binding only, so the table row is the one place that connects a name and a
//! value reference to the simulation.

use super::kinds::{Causality, Initial, Value, Variability, VariableType};
use super::units::Enumeration;
use crate::config::{ParameterError, SimulationConfig};
use crate::fmi::parameters::Parameters;
use crate::simulation::Outputs;

/// A field of [`Parameters`], reached for both reading and writing.
pub type Field<T> = fn(&mut Parameters) -> &mut T;

/// What a variable is connected to.
#[derive(Clone, Copy)]
pub enum Binding {
    /// Input: pose channel 0…5 (x, y, z \[m\], roll, pitch, yaw \[rad\]) of the tank.
    Pose(usize),
    /// Input: velocity channel 0…5 (vx, vy, vz [m/s], wx, wy, wz [rad/s]) of the tank.
    Velocity(usize),
    /// Real parameter.
    Real(Field<f64>),
    /// Integer parameter holding a count (negative values are refused when written).
    Count(Field<usize>),
    /// Enumeration parameter: its type, the code of the current value, and the setter of a
    /// code (false for a code that names no item).
    Choice(&'static Enumeration, fn(&Parameters) -> i32, fn(&mut Parameters, i32) -> bool),
    /// Boolean parameter.
    Flag(Field<bool>),
    /// String parameter.
    Text(Field<String>),
    /// Calculated parameter: a value of the checked configuration.
    Calculated(fn(&SimulationConfig) -> f64),
    /// Real output.
    Output(fn(&Outputs) -> f64),
    /// Integer output counting events; saturates at 2³¹ − 1 (`fmi2Integer` is a C `int`).
    Counter(fn(&Outputs) -> u64),
}

/// One `ScalarVariable`.
#[derive(Clone, Copy)]
pub struct Variable {
    /// Structured name (`variableNamingConvention="structured"`, §2.2.9).
    pub name: &'static str,
    pub value_reference: u32,
    /// The type the C API reads and writes it as.
    pub variable_type: VariableType,
    pub causality: Causality,
    pub variability: Variability,
    /// `initial`; `None` where the standard allows no `initial` attribute (inputs).
    pub initial: Option<Initial>,
    /// Unit (declared in `UnitDefinitions`); FMI 2.0 gives only `Real` a unit.
    pub unit: Option<&'static str>,
    /// `min` and `max` (§2.2.7) where the bound is static (a bound that depends on another
    /// parameter, like `fill.height` < 2 `tank.radius`, is checked at initialization only).
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Meaning, frame and sign convention.
    pub description: &'static str,
    pub binding: Binding,
}

impl Variable {
    /// The enumeration type of an `Enumeration` variable.
    pub fn enumeration(&self) -> Option<&'static Enumeration> {
        match self.binding {
            Binding::Choice(e, _, _) => Some(e),
            _ => None,
        }
    }

    /// The XML element of the type (`Real`, `Integer`, `Enumeration`, …).
    pub fn xml_type(&self) -> &'static str {
        match self.enumeration() {
            Some(_) => "Enumeration",
            None => self.variable_type.xml_name(),
        }
    }

    /// The value of a parameter in a parameter set; `None` for inputs and computed variables.
    pub fn read(&self, parameters: &mut Parameters) -> Option<Value> {
        Some(match self.binding {
            Binding::Real(field) => Value::Real(*field(parameters)),
            Binding::Count(field) => Value::Integer(saturate(*field(parameters) as u64)),
            Binding::Choice(_, code, _) => Value::Integer(code(parameters)),
            Binding::Flag(field) => Value::Boolean(*field(parameters)),
            Binding::Text(field) => Value::String(field(parameters).clone()),
            Binding::Pose(_)
            | Binding::Velocity(_)
            | Binding::Calculated(_)
            | Binding::Output(_)
            | Binding::Counter(_) => return None,
        })
    }

    /// The start value (§2.2.7): inputs 0, parameters their default; computed variables have
    /// none.
    pub fn start(&self) -> Option<Value> {
        match self.binding {
            Binding::Pose(_) | Binding::Velocity(_) => Some(Value::Real(0.0)),
            _ => self.read(&mut Parameters::default()),
        }
    }

    /// Writes a parameter's value into a parameter set. Ranges are checked later, all at once
    /// ([`Parameters::simulation_config`]); here only values that the field cannot hold (an
    /// unknown enumeration code, a negative count, a value of the wrong type) are refused.
    pub fn write(&self, parameters: &mut Parameters, value: Value) -> Result<(), ParameterError> {
        let refuse =
            |value: f64, allowed: String| ParameterError { name: self.name, value, allowed };
        match (self.binding, value) {
            (Binding::Real(field), Value::Real(x)) => *field(parameters) = x,
            (Binding::Count(field), Value::Integer(n)) => {
                *field(parameters) =
                    usize::try_from(n).map_err(|_| refuse(f64::from(n), self.range_text()))?
            }
            (Binding::Choice(e, _, set), Value::Integer(n)) => {
                if !set(parameters, n) {
                    return Err(refuse(f64::from(n), e.choices_text(self.name)));
                }
            }
            (Binding::Flag(field), Value::Boolean(b)) => *field(parameters) = b,
            (Binding::Text(field), Value::String(s)) => *field(parameters) = s,
            (Binding::Pose(_) | Binding::Velocity(_), Value::Real(_)) => {}
            (_, other) => {
                let number = match other {
                    Value::Real(x) => x,
                    Value::Integer(i) => f64::from(i),
                    Value::Boolean(b) => f64::from(u8::from(b)),
                    Value::String(_) => f64::NAN,
                };
                return Err(refuse(
                    number,
                    format!("a value of type {}", self.variable_type.xml_name()),
                ));
            }
        }
        Ok(())
    }

    /// The static range in words, e.g. `an integer 1 ≤ mesh.nx ≤ 32`.
    pub fn range_text(&self) -> String {
        let integer = if self.variable_type == VariableType::Integer { "an integer " } else { "" };
        match (self.min, self.max) {
            (Some(lo), Some(hi)) => format!("{integer}{lo} ≤ {} ≤ {hi}", self.name),
            (Some(lo), None) => format!("{integer}{} ≥ {lo}", self.name),
            (None, Some(hi)) => format!("{integer}{} ≤ {hi}", self.name),
            (None, None) => format!("any {}", self.variable_type.xml_name()),
        }
    }

    /// The value of a computed variable: outputs from the simulation's outputs, calculated
    /// parameters from its configuration; `None` for stored variables.
    pub fn computed(&self, outputs: &Outputs, config: &SimulationConfig) -> Option<Value> {
        Some(match self.binding {
            Binding::Output(get) => Value::Real(get(outputs)),
            Binding::Counter(get) => Value::Integer(saturate(get(outputs))),
            Binding::Calculated(get) => Value::Real(get(config)),
            _ => return None,
        })
    }
}

fn saturate(n: u64) -> i32 {
    i32::try_from(n).unwrap_or(i32::MAX)
}
