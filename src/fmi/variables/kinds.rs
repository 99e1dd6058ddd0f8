//! The attribute vocabulary of a `ScalarVariable` (FMI 2.0 standard §2.2.7) and the value
//! the FMI layer stores for one.

use serde::{Deserialize, Serialize};

/// FMI base type of a variable as the C API reads and writes it (§2.2.7). An `Enumeration`
/// variable is read and written with fmi2GetInteger/fmi2SetInteger (§2.1.7), so it is an
/// `Integer` here; its XML element comes from its binding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VariableType {
    Real,
    Integer,
    Boolean,
    String,
}

impl VariableType {
    /// The XML element name (`Real`, `Integer`, …).
    pub fn xml_name(self) -> &'static str {
        match self {
            VariableType::Real => "Real",
            VariableType::Integer => "Integer",
            VariableType::Boolean => "Boolean",
            VariableType::String => "String",
        }
    }
}

/// `causality` (§2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    /// Computed by the FMU from the parameters during initialization (§2.2.7).
    CalculatedParameter,
    Input,
    Output,
    Local,
}

impl Causality {
    /// The XML attribute value.
    pub fn xml_name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }

    /// Whether the FMU computes the value (nothing is stored for it and it cannot be set).
    pub fn is_computed(self) -> bool {
        matches!(self, Causality::CalculatedParameter | Causality::Output | Causality::Local)
    }
}

/// `variability` (§2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    /// The XML attribute value.
    pub fn xml_name(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// `initial` (§2.2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Initial {
    /// The XML attribute value.
    pub fn xml_name(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// A variable's value as the FMI layer stores it (what `fmi2Set*` wrote, or a start value).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    /// A copy of the C string given to fmi2SetString (invalid UTF-8 replaced).
    String(String),
}

impl Value {
    /// The FMI type of this value.
    pub fn variable_type(&self) -> VariableType {
        match self {
            Value::Real(_) => VariableType::Real,
            Value::Integer(_) => VariableType::Integer,
            Value::Boolean(_) => VariableType::Boolean,
            Value::String(_) => VariableType::String,
        }
    }
}
