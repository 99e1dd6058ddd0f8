//! The FMI variables (FMI 2.0 standard §2.2.7 `ScalarVariable`): the one table
//! ([`table::VARIABLES`]) and what is derived from it, the stored values of an instance and
//! their conversion into the simulation's configuration and inputs.
//!
//! - [`kinds`]: types, causality, variability, `initial`, stored values;
//! - [`variable`]: a row and its binding (read, write, start value);
//! - [`units`]: unit and enumeration-type definitions;
//! - [`table`]: the rows;
//! - [`store`]: an instance's stored values → parameters and tank input.
//!
//! `modelDescription/modelDescription.xml` is generated from the table
//! ([`crate::fmi::description`]); the tests compare the committed file with it.
//!
//! # Value reference layout
//!
//! Value references are unique across all types (FMI would allow a Real and an Integer to share
//! one) and grouped by role, so a number in a log says what it is:
//!
//! | range     | type    | causality | variables                                   |
//! |-----------|---------|-----------|---------------------------------------------|
//! | 1–12      | Real    | input     | `tank.x` … `tank.wz`                        |
//! | 101–122   | Real    | parameter | `tank.radius` … `fill.volumeFraction`       |
//! | 201–208   | Integer | parameter | `contact.pointsPerEdge` … `vtk.pointsPerEdge` |
//! | 301–305   | Boolean | parameter | `motion.velocityInputs` … `solver.predictedConvergence` |
//! | 401       | String  | parameter | `vtk.directory`                             |
//! | 501       | Real    | calculated parameter | `fill.heightUsed`                |
//! | 1001–1029 | Real    | output    | `force.x` … `forceMean.z`                   |
//! | 2001–2002 | Integer | output    | `solver.steps`, `solver.newtonIterations`   |
//!
//! New variables take the next free number of their group; numbers are never reused.
//!
//! # Counters as Integer outputs
//!
//! `solver.steps` and `solver.newtonIterations` are `Integer` outputs with variability
//! `discrete` (they change only at internal steps). They saturate at 2³¹ − 1 (`fmi2Integer` is
//! a C `int`), far beyond a practical run.

pub mod kinds;
pub mod store;
pub mod table;
pub mod units;
pub mod variable;

pub use kinds::{Causality, Initial, Value, Variability, VariableType};
pub use table::VARIABLES;
pub use units::{Enumeration, UnitDefinition, ENUMERATIONS, UNITS};
pub use variable::{Binding, Variable};

/// The table index and the variable of a value reference of a given type.
pub fn find(
    variable_type: VariableType,
    value_reference: u32,
) -> Option<(usize, &'static Variable)> {
    VARIABLES
        .iter()
        .enumerate()
        .find(|(_, v)| v.value_reference == value_reference && v.variable_type == variable_type)
}

/// The variable with a value reference, whatever its type (for messages about wrong types).
pub fn find_any_type(value_reference: u32) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.value_reference == value_reference)
}

/// The variable of a name.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.name == name)
}
