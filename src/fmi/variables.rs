//! The one table of FMI variables (FMI 2.0 standard §2.2.7 `ScalarVariable`) and the mapping
//! between variable values and the simulation: parameters into [`SimulationConfig`] fields,
//! inputs into [`TankInput`], outputs out of [`Outputs`].
//!
//! `modelDescription/modelDescription.xml` is generated from this table
//! ([`crate::fmi::description`]) and `tests/model_description.rs` checks the committed file
//! against it, so the XML, the C API and the documentation cannot drift apart.
//!
//! # Value reference layout
//!
//! Value references are unique across all types (FMI would allow a Real and an Integer to share
//! one) and grouped by role, so a number in a log says what it is:
//!
//! | range     | type    | causality | variables                                   |
//! |-----------|---------|-----------|---------------------------------------------|
//! | 1–12      | Real    | input     | `tank.x` … `tank.wz`                        |
//! | 101–121   | Real    | parameter | `tank.radius` … `solver.viscousThreshold`   |
//! | 201–208   | Integer | parameter | `contact.pointsPerEdge` … `output.pointsPerEdge` |
//! | 301–302   | Boolean | parameter | `motion.velocityInputs`, `solver.jacobianReuse` |
//! | 401       | String  | parameter | `output.directory`                          |
//! | 1001–1026 | Real    | output    | `force.x` … `liquid.maxRelativeSpeed`       |
//! | 2001–2002 | Integer | output    | `solver.steps`, `solver.newtonIterations`   |
//!
//! New variables take the next free number of their group; numbers are never reused.
//!
//! # Output parameters
//!
//! `output.directory` (String), `output.interval` (Real) and `output.pointsPerEdge` (Integer)
//! are FMI-layer parameters, not [`SimulationConfig`] fields: they switch on the VTK snapshots
//! of [`crate::output`] and are read by [`output_settings`]. The empty directory (the default)
//! means no output at all.
//!
//! # Counters as Integer outputs
//!
//! `solver.steps` and `solver.newtonIterations` are `Integer` outputs with variability
//! `discrete` (they change only at internal steps). They saturate at 2³¹ − 1 (`fmi2Integer` is
//! a C `int`), far beyond a practical run.

use crate::config::{IntegratorKind, ParameterError, SimulationConfig, VolumetricRule};
use crate::output::sample::POINTS_PER_EDGE_RANGE;
use crate::output::OutputSettings;
use crate::simulation::Outputs;
use crate::tank::motion::{TankInput, POSE_CHANNELS};
use serde::{Deserialize, Serialize};

/// FMI base type of a variable (§2.2.7: `Real`, `Integer`, `Boolean`, `String`).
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
    Input,
    Output,
    Local,
}

impl Causality {
    /// The XML attribute value.
    pub fn xml_name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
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
    /// The value as it appears in a `start` attribute (Real: shortest round-trip form; String:
    /// XML-escaped).
    pub fn xml_text(&self) -> String {
        match self {
            Value::Real(x) => format_real(*x),
            Value::Integer(i) => i.to_string(),
            Value::Boolean(b) => b.to_string(),
            Value::String(text) => super::description::escape_attribute(text),
        }
    }
}

/// Formats a Real so that parsing it gives back the same f64 (Rust's `{:?}` is the shortest
/// round-trip representation), in a form XML schema `xs:double` accepts (`1e-8`, `1000.0`).
pub fn format_real(x: f64) -> String {
    format!("{x:?}")
}

/// The six pose channels and the six velocity inputs of the tank (all world frame).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputChannel {
    /// `tank.x|y|z`: origin of the tank frame \[m\]; axis 0, 1, 2.
    Position(usize),
    /// `tank.roll|pitch|yaw` \[rad\]; 0 roll, 1 pitch, 2 yaw.
    Angle(usize),
    /// `tank.vx|vy|vz` [m/s].
    Velocity(usize),
    /// `tank.wx|wy|wz` [rad/s].
    AngularVelocity(usize),
}

impl InputChannel {
    /// The pose channel (0…5 = x, y, z, roll, pitch, yaw) of this input, the index into
    /// `TankInput::pose_derivatives[order − 1]`; velocities have none.
    pub fn pose_channel(self) -> Option<usize> {
        match self {
            InputChannel::Position(i) => Some(i),
            InputChannel::Angle(i) => Some(3 + i),
            InputChannel::Velocity(_) | InputChannel::AngularVelocity(_) => None,
        }
    }
}

/// A parameter and the [`SimulationConfig`] field it sets (or, for `motion.velocityInputs`,
/// the FMI-layer switch).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParameterField {
    TankRadius,
    TankCylinderLength,
    TankHeadDepth,
    FillHeight,
    LiquidDensity,
    LiquidViscosity,
    LiquidBulkModulus,
    LiquidBulkViscosity,
    LiquidShearStabilization,
    ContactStiffness,
    ContactDamping,
    ContactHuntCrossley,
    ContactFriction,
    ContactFrictionSlipSpeed,
    ContactPointsPerEdge,
    MeshNx,
    MeshNy,
    MeshNz,
    SolverMethod,
    SolverMaxStep,
    SolverQuadrature,
    SolverVolumetricRule,
    SolverRhoInfinity,
    SolverNewtonTolerance,
    SolverExplicitSafety,
    SolverViscousThreshold,
    SolverJacobianReuse,
    Gravity,
    /// Not a [`SimulationConfig`] field: whether `tank.v*`/`tank.w*` are passed to the
    /// simulation at every communication point (they always are at initialization).
    VelocityInputs,
    /// Not a [`SimulationConfig`] field: the VTK output directory ("" = no output).
    OutputDirectory,
    /// Not a [`SimulationConfig`] field: time between VTK snapshots \[s\].
    OutputInterval,
    /// Not a [`SimulationConfig`] field: VTK samples per element edge.
    OutputPointsPerEdge,
}

/// Start value of `output.interval` \[s\].
pub const OUTPUT_INTERVAL_START: f64 = 0.1;
/// Start value of `output.pointsPerEdge`: 6 keeps the sampled volume within about 0.3 % of
/// the liquid's on the default mesh (5 straight segments per curved element edge).
pub const OUTPUT_POINTS_PER_EDGE_START: i32 = 6;

fn usize_to_i32(n: usize) -> i32 {
    i32::try_from(n).unwrap_or(i32::MAX)
}

/// A count parameter: negative values are refused here (with the same allowed range as the
/// message of `validate`, which checks the upper range), the upper range by `validate`.
fn count_from(name: &'static str, value: i32) -> Result<usize, ParameterError> {
    usize::try_from(value).map_err(|_| ParameterError {
        name,
        value: f64::from(value),
        allowed: count_range(name),
    })
}

/// The allowed range of a count parameter, in the words of `SimulationConfig::validate`.
fn count_range(name: &'static str) -> String {
    use crate::config::MAX_ELEMENTS_PER_DIRECTION;
    match name {
        "contact.pointsPerEdge" => "an integer 1 ≤ contact.pointsPerEdge ≤ 8".to_string(),
        "solver.quadrature" => {
            "an integer 2 ≤ solver.quadrature ≤ 4 (Gauss points per direction)".to_string()
        }
        _ => format!("an integer 1 ≤ {name} ≤ {MAX_ELEMENTS_PER_DIRECTION}"),
    }
}

impl ParameterField {
    /// The parameter's value in a configuration (the start value is its value in
    /// `SimulationConfig::default()`).
    pub fn read(self, config: &SimulationConfig) -> Value {
        use ParameterField::*;
        match self {
            TankRadius => Value::Real(config.tank.radius),
            TankCylinderLength => Value::Real(config.tank.cylinder_length),
            TankHeadDepth => Value::Real(config.tank.head_depth),
            FillHeight => Value::Real(config.fill_height),
            LiquidDensity => Value::Real(config.liquid.density),
            LiquidViscosity => Value::Real(config.liquid.viscosity),
            LiquidBulkModulus => Value::Real(config.liquid.bulk_modulus),
            LiquidBulkViscosity => Value::Real(config.liquid.bulk_viscosity),
            LiquidShearStabilization => Value::Real(config.liquid.shear_stabilization),
            ContactStiffness => Value::Real(config.contact.stiffness),
            ContactDamping => Value::Real(config.contact.damping),
            ContactHuntCrossley => Value::Real(config.contact.hunt_crossley),
            ContactFriction => Value::Real(config.contact.friction),
            ContactFrictionSlipSpeed => Value::Real(config.contact.friction_slip_speed),
            ContactPointsPerEdge => Value::Integer(usize_to_i32(config.contact.points_per_edge)),
            MeshNx => Value::Integer(usize_to_i32(config.mesh.nx)),
            MeshNy => Value::Integer(usize_to_i32(config.mesh.ny)),
            MeshNz => Value::Integer(usize_to_i32(config.mesh.nz)),
            SolverMethod => Value::Integer(config.solver.method.code()),
            SolverMaxStep => Value::Real(config.solver.max_step),
            SolverQuadrature => Value::Integer(usize_to_i32(config.solver.quadrature)),
            SolverVolumetricRule => Value::Integer(config.solver.volumetric_rule.code()),
            SolverRhoInfinity => Value::Real(config.solver.rho_infinity),
            SolverNewtonTolerance => Value::Real(config.solver.newton_tolerance),
            SolverExplicitSafety => Value::Real(config.solver.explicit_safety),
            SolverViscousThreshold => Value::Real(config.solver.viscous_threshold),
            SolverJacobianReuse => Value::Boolean(config.solver.jacobian_reuse),
            Gravity => Value::Real(config.gravity),
            VelocityInputs => Value::Boolean(false),
            OutputDirectory => Value::String(String::new()),
            OutputInterval => Value::Real(OUTPUT_INTERVAL_START),
            OutputPointsPerEdge => Value::Integer(OUTPUT_POINTS_PER_EDGE_START),
        }
    }

    /// Whether the parameter is a [`SimulationConfig`] field (false for the FMI-layer
    /// parameters `motion.velocityInputs` and `output.*`).
    pub fn is_config_field(self) -> bool {
        !matches!(
            self,
            ParameterField::VelocityInputs
                | ParameterField::OutputDirectory
                | ParameterField::OutputInterval
                | ParameterField::OutputPointsPerEdge
        )
    }

    /// The start value: the default of [`SimulationConfig::default()`] (and `false` for
    /// `motion.velocityInputs`, the `OUTPUT_*_START` values for `output.*`).
    pub fn start(self) -> Value {
        self.read(&SimulationConfig::default())
    }

    /// Writes `value` into its configuration field. Ranges are checked later, all at once, by
    /// [`SimulationConfig::validate`]; here only values that the field cannot hold (an
    /// unknown integer code, a negative count, a value of the wrong type) are refused.
    pub fn write(
        self,
        config: &mut SimulationConfig,
        name: &'static str,
        value: Value,
    ) -> Result<(), ParameterError> {
        use ParameterField::*;
        let wrong_type = |v: Value| ParameterError {
            name,
            value: match v {
                Value::Real(x) => x,
                Value::Integer(i) => f64::from(i),
                Value::Boolean(b) => f64::from(u8::from(b)),
                Value::String(_) => f64::NAN,
            },
            allowed: format!("a value of the type of {name}"),
        };
        match (self, value) {
            (TankRadius, Value::Real(x)) => config.tank.radius = x,
            (TankCylinderLength, Value::Real(x)) => config.tank.cylinder_length = x,
            (TankHeadDepth, Value::Real(x)) => config.tank.head_depth = x,
            (FillHeight, Value::Real(x)) => config.fill_height = x,
            (LiquidDensity, Value::Real(x)) => config.liquid.density = x,
            (LiquidViscosity, Value::Real(x)) => config.liquid.viscosity = x,
            (LiquidBulkModulus, Value::Real(x)) => config.liquid.bulk_modulus = x,
            (LiquidBulkViscosity, Value::Real(x)) => config.liquid.bulk_viscosity = x,
            (LiquidShearStabilization, Value::Real(x)) => config.liquid.shear_stabilization = x,
            (ContactStiffness, Value::Real(x)) => config.contact.stiffness = x,
            (ContactDamping, Value::Real(x)) => config.contact.damping = x,
            (ContactHuntCrossley, Value::Real(x)) => config.contact.hunt_crossley = x,
            (ContactFriction, Value::Real(x)) => config.contact.friction = x,
            (ContactFrictionSlipSpeed, Value::Real(x)) => config.contact.friction_slip_speed = x,
            (ContactPointsPerEdge, Value::Integer(i)) => {
                config.contact.points_per_edge = count_from(name, i)?
            }
            (MeshNx, Value::Integer(i)) => config.mesh.nx = count_from(name, i)?,
            (MeshNy, Value::Integer(i)) => config.mesh.ny = count_from(name, i)?,
            (MeshNz, Value::Integer(i)) => config.mesh.nz = count_from(name, i)?,
            (SolverMethod, Value::Integer(i)) => {
                config.solver.method =
                    IntegratorKind::from_code(i).ok_or_else(|| ParameterError {
                        name,
                        value: f64::from(i),
                        allowed: "solver.method = 1 (explicit) or 2 (implicit)".to_string(),
                    })?
            }
            (SolverMaxStep, Value::Real(x)) => config.solver.max_step = x,
            (SolverQuadrature, Value::Integer(i)) => {
                config.solver.quadrature = count_from(name, i)?
            }
            (SolverVolumetricRule, Value::Integer(i)) => {
                config.solver.volumetric_rule =
                    VolumetricRule::from_code(i).ok_or_else(|| ParameterError {
                        name,
                        value: f64::from(i),
                        allowed:
                            "solver.volumetricRule = 1 (full), 2 (reduced) or 3 (mean dilatation)"
                                .to_string(),
                    })?
            }
            (SolverRhoInfinity, Value::Real(x)) => config.solver.rho_infinity = x,
            (SolverNewtonTolerance, Value::Real(x)) => config.solver.newton_tolerance = x,
            (SolverExplicitSafety, Value::Real(x)) => config.solver.explicit_safety = x,
            (SolverViscousThreshold, Value::Real(x)) => config.solver.viscous_threshold = x,
            (SolverJacobianReuse, Value::Boolean(b)) => config.solver.jacobian_reuse = b,
            (Gravity, Value::Real(x)) => config.gravity = x,
            (VelocityInputs, Value::Boolean(_)) => {}
            (OutputDirectory, Value::String(_))
            | (OutputInterval, Value::Real(_))
            | (OutputPointsPerEdge, Value::Integer(_)) => {}
            (_, other) => return Err(wrong_type(other)),
        }
        Ok(())
    }
}

/// An output and where it comes from in [`Outputs`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputQuantity {
    ForceWorld(usize),
    ForceMeanWorld(usize),
    MomentWorld(usize),
    CentroidWorld(usize),
    ForceTank(usize),
    MomentTank(usize),
    CentroidTank(usize),
    Mass,
    Volume,
    VolumeError,
    KineticEnergy,
    PotentialEnergy,
    MinJacobian,
    MaxPenetration,
    MaxRelativeSpeed,
    Steps,
    NewtonIterations,
}

impl OutputQuantity {
    /// The output's value.
    pub fn read(self, outputs: &Outputs) -> Value {
        use OutputQuantity::*;
        let count = |n: u64| Value::Integer(i32::try_from(n).unwrap_or(i32::MAX));
        match self {
            ForceWorld(i) => Value::Real(outputs.force_world[i]),
            ForceMeanWorld(i) => Value::Real(outputs.force_mean_world[i]),
            MomentWorld(i) => Value::Real(outputs.moment_world[i]),
            CentroidWorld(i) => Value::Real(outputs.centroid_world[i]),
            ForceTank(i) => Value::Real(outputs.force_tank[i]),
            MomentTank(i) => Value::Real(outputs.moment_tank[i]),
            CentroidTank(i) => Value::Real(outputs.centroid_tank[i]),
            Mass => Value::Real(outputs.mass),
            Volume => Value::Real(outputs.volume),
            VolumeError => Value::Real(outputs.volume_error),
            KineticEnergy => Value::Real(outputs.kinetic_energy),
            PotentialEnergy => Value::Real(outputs.potential_energy),
            MinJacobian => Value::Real(outputs.min_jacobian),
            MaxPenetration => Value::Real(outputs.max_penetration),
            MaxRelativeSpeed => Value::Real(outputs.max_relative_speed),
            Steps => count(outputs.steps),
            NewtonIterations => count(outputs.newton_iterations),
        }
    }
}

/// What a variable is connected to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Input(InputChannel),
    Parameter(ParameterField),
    Output(OutputQuantity),
}

/// One `ScalarVariable`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    /// Structured name (`variableNamingConvention="structured"`, §2.2.9).
    pub name: &'static str,
    pub value_reference: u32,
    pub variable_type: VariableType,
    pub causality: Causality,
    pub variability: Variability,
    /// `initial`; `None` where the standard allows no `initial` attribute (inputs).
    pub initial: Option<Initial>,
    /// Unit (declared in `UnitDefinitions`); FMI 2.0 gives only `Real` a unit.
    pub unit: Option<&'static str>,
    /// Meaning, frame and sign convention.
    pub description: &'static str,
    pub role: Role,
}

impl Variable {
    /// The start value (§2.2.7): inputs 0, parameters their `SimulationConfig::default()`
    /// value; calculated outputs have none.
    pub fn start(&self) -> Option<Value> {
        match self.role {
            Role::Input(_) => Some(Value::Real(0.0)),
            Role::Parameter(field) => Some(field.start()),
            Role::Output(_) => None,
        }
    }
}

const fn input(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    description: &'static str,
    channel: InputChannel,
) -> Variable {
    Variable {
        name,
        value_reference: vr,
        variable_type: VariableType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        initial: None,
        unit: Some(unit),
        description,
        role: Role::Input(channel),
    }
}

const fn parameter(
    name: &'static str,
    vr: u32,
    variable_type: VariableType,
    unit: Option<&'static str>,
    description: &'static str,
    field: ParameterField,
) -> Variable {
    Variable {
        name,
        value_reference: vr,
        variable_type,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Some(Initial::Exact),
        unit,
        description,
        role: Role::Parameter(field),
    }
}

const fn real_parameter(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    description: &'static str,
    field: ParameterField,
) -> Variable {
    parameter(name, vr, VariableType::Real, Some(unit), description, field)
}

const fn integer_parameter(
    name: &'static str,
    vr: u32,
    description: &'static str,
    field: ParameterField,
) -> Variable {
    parameter(name, vr, VariableType::Integer, None, description, field)
}

const fn output(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    description: &'static str,
    quantity: OutputQuantity,
) -> Variable {
    Variable {
        name,
        value_reference: vr,
        variable_type: VariableType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        unit: Some(unit),
        description,
        role: Role::Output(quantity),
    }
}

const fn counter_output(
    name: &'static str,
    vr: u32,
    description: &'static str,
    quantity: OutputQuantity,
) -> Variable {
    Variable {
        name,
        value_reference: vr,
        variable_type: VariableType::Integer,
        causality: Causality::Output,
        variability: Variability::Discrete,
        initial: Some(Initial::Calculated),
        unit: None,
        description,
        role: Role::Output(quantity),
    }
}

use InputChannel as In;
use OutputQuantity as Out;
use ParameterField as P;

/// Number of variables.
pub const VARIABLE_COUNT: usize = 75;

/// Every variable, in `ModelVariables` order (a variable's 1-based position here is its
/// `index` in `ModelStructure`).
pub static VARIABLES: [Variable; VARIABLE_COUNT] = [
    // ---- inputs: the tank's motion, world frame ----
    input("tank.x", 1, "m", "Tank origin (centre of the tank on its axis), world x", In::Position(0)),
    input("tank.y", 2, "m", "Tank origin, world y (lateral)", In::Position(1)),
    input("tank.z", 3, "m", "Tank origin, world z (up; gravity acts along -z)", In::Position(2)),
    input("tank.roll", 4, "rad", "Roll angle about the tank x axis (intrinsic z-y-x: applied last)", In::Angle(0)),
    input("tank.pitch", 5, "rad", "Pitch angle about the once-rotated y axis (intrinsic z-y-x)", In::Angle(1)),
    input("tank.yaw", 6, "rad", "Yaw angle about the world z axis (intrinsic z-y-x: applied first)", In::Angle(2)),
    input("tank.vx", 7, "m/s", "Velocity of the tank origin, world x; used when motion.velocityInputs, and always as the initial velocity", In::Velocity(0)),
    input("tank.vy", 8, "m/s", "Velocity of the tank origin, world y; used when motion.velocityInputs, and always as the initial velocity", In::Velocity(1)),
    input("tank.vz", 9, "m/s", "Velocity of the tank origin, world z; used when motion.velocityInputs, and always as the initial velocity", In::Velocity(2)),
    input("tank.wx", 10, "rad/s", "Angular velocity of the tank, world x; used when motion.velocityInputs, and always as the initial angular velocity", In::AngularVelocity(0)),
    input("tank.wy", 11, "rad/s", "Angular velocity of the tank, world y; used when motion.velocityInputs, and always as the initial angular velocity", In::AngularVelocity(1)),
    input("tank.wz", 12, "rad/s", "Angular velocity of the tank, world z; used when motion.velocityInputs, and always as the initial angular velocity", In::AngularVelocity(2)),
    // ---- Real parameters ----
    real_parameter("tank.radius", 101, "m", "Radius R of the cylindrical shell (> 0)", P::TankRadius),
    real_parameter("tank.length", 102, "m", "Length L of the cylindrical part, along the tank x axis (>= 0; > 0 with flat ends)", P::TankCylinderLength),
    real_parameter("tank.headDepth", 103, "m", "Semi-axis a of the semi-ellipsoidal heads along the axis (>= 0; 0 = flat ends)", P::TankHeadDepth),
    real_parameter("fill.height", 104, "m", "Liquid height at rest above the bottom of the tank (0 < h < 2 tank.radius)", P::FillHeight),
    real_parameter("liquid.density", 105, "kg/m3", "Liquid density (> 0)", P::LiquidDensity),
    real_parameter("liquid.viscosity", 106, "Pa.s", "Dynamic (shear) viscosity of the liquid (>= 0)", P::LiquidViscosity),
    real_parameter("liquid.bulkModulus", 107, "Pa", "Penalty bulk modulus k of the incompressibility energy k/2 (J-1)^2 per reference volume (> 0)", P::LiquidBulkModulus),
    real_parameter("liquid.bulkViscosity", 108, "Pa.s", "Penalty bulk viscosity c of the energy c/2 (dJ/dt)^2 per reference volume (>= 0)", P::LiquidBulkViscosity),
    real_parameter("liquid.shearStabilization", 119, "Pa", "Shear stabilization modulus G of a weak deviatoric elastic energy G |dev E|^2 per reference volume; holds the zero-stiffness vortical modes (>= 0; stiffens sloshing by about G/(rho g h))", P::LiquidShearStabilization),
    real_parameter("contact.stiffness", 109, "Pa/m1.5", "Contact pressure coefficient K in p = K d^1.5 (1 + chi dd/dt) + C dd/dt |dd/dt| (> 0)", P::ContactStiffness),
    real_parameter("contact.damping", 110, "Pa.s2/m2", "Contact damping C of the term C dd/dt |dd/dt| (>= 0)", P::ContactDamping),
    real_parameter("contact.huntCrossley", 111, "s/m", "Hunt-Crossley damping factor chi (>= 0)", P::ContactHuntCrossley),
    real_parameter("contact.friction", 112, "1", "Coulomb friction coefficient between liquid and wall (>= 0)", P::ContactFriction),
    real_parameter("contact.frictionSlipSpeed", 113, "m/s", "Slip speed below which friction is regularized linearly (> 0)", P::ContactFrictionSlipSpeed),
    real_parameter("solver.maxStep", 114, "s", "Largest internal integration step (0 < maxStep <= 1)", P::SolverMaxStep),
    real_parameter("solver.rhoInfinity", 115, "1", "Spectral radius at infinite frequency of the generalized-alpha integrator (0..1)", P::SolverRhoInfinity),
    real_parameter("solver.newtonTolerance", 116, "1", "Relative tolerance of the Newton iterations (0 < tol < 1)", P::SolverNewtonTolerance),
    real_parameter("solver.explicitSafety", 117, "1", "Safety factor on the estimated explicit stability limit (0 < s <= 1)", P::SolverExplicitSafety),
    real_parameter("gravity", 118, "m/s2", "Magnitude of gravity, acting along world -z (>= 0)", P::Gravity),
    real_parameter("solver.viscousThreshold", 121, "1", "The viscous stress is computed only when the estimated viscous damping ratio 2 nu k^2/omega of the first sloshing mode reaches this value (>= 0; 0 = always; water in the default tank: 7e-7)", P::SolverViscousThreshold),
    real_parameter("output.interval", 120, "s", "Time between VTK snapshots when output.directory is set: written at the start time and at the first communication point at or after each further multiple (> 0)", P::OutputInterval),
    // ---- Integer parameters ----
    integer_parameter("contact.pointsPerEdge", 201, "Contact sample points per element edge on boundary faces (1..8; n x n per face)", P::ContactPointsPerEdge),
    integer_parameter("mesh.nx", 202, "Liquid elements along the tank axis (1..32)", P::MeshNx),
    integer_parameter("mesh.ny", 203, "Liquid elements across the tank (1..32)", P::MeshNy),
    integer_parameter("mesh.nz", 204, "Liquid elements vertically (1..32; nx ny nz <= 4096)", P::MeshNz),
    integer_parameter("solver.method", 205, "Time integrator: 1 explicit central difference, 2 implicit generalized-alpha", P::SolverMethod),
    integer_parameter("solver.quadrature", 206, "Gauss points per direction of the element quadrature (2..4)", P::SolverQuadrature),
    integer_parameter("solver.volumetricRule", 207, "Where J-1 is evaluated: 1 full quadrature, 2 reduced 2x2x2, 3 mean dilatation", P::SolverVolumetricRule),
    integer_parameter("output.pointsPerEdge", 208, "VTK samples per element edge (3..16): (n-1)^3 hexahedra per element show the curved element shape", P::OutputPointsPerEdge),
    // ---- Boolean parameters ----
    parameter(
        "motion.velocityInputs",
        301,
        VariableType::Boolean,
        None,
        "true: tank.v* and tank.w* are read at every communication point; false: velocities are reconstructed from the poses",
        P::VelocityInputs,
    ),
    parameter(
        "solver.jacobianReuse",
        302,
        VariableType::Boolean,
        None,
        "true: the implicit integrator keeps its factorized iteration matrix across steps and refreshes it when Newton contracts slowly; false: forms and factorizes it at the start of every step",
        P::SolverJacobianReuse,
    ),
    // ---- String parameter ----
    parameter(
        "output.directory",
        401,
        VariableType::String,
        None,
        "VTK output directory (created if needed; relative to the working directory of the process): tank.vtu, liquid_NNNNNN.vtu and the series liquid.pvd, all in the tank frame; empty = no output (the default)",
        P::OutputDirectory,
    ),
    // ---- outputs, world frame ----
    output("force.x", 1001, "N", "Force of the liquid on the tank, world x", Out::ForceWorld(0)),
    output("force.y", 1002, "N", "Force of the liquid on the tank, world y", Out::ForceWorld(1)),
    output("force.z", 1003, "N", "Force of the liquid on the tank, world z (about -weight at rest)", Out::ForceWorld(2)),
    output("moment.x", 1004, "N.m", "Moment of the liquid force about the tank origin, world x", Out::MomentWorld(0)),
    output("moment.y", 1005, "N.m", "Moment of the liquid force about the tank origin, world y", Out::MomentWorld(1)),
    output("moment.z", 1006, "N.m", "Moment of the liquid force about the tank origin, world z", Out::MomentWorld(2)),
    output("centroid.x", 1007, "m", "Liquid centroid, world x", Out::CentroidWorld(0)),
    output("centroid.y", 1008, "m", "Liquid centroid, world y", Out::CentroidWorld(1)),
    output("centroid.z", 1009, "m", "Liquid centroid, world z", Out::CentroidWorld(2)),
    // ---- outputs, tank frame ----
    output("forceTank.x", 1010, "N", "Force of the liquid on the tank, tank x (along the axis)", Out::ForceTank(0)),
    output("forceTank.y", 1011, "N", "Force of the liquid on the tank, tank y", Out::ForceTank(1)),
    output("forceTank.z", 1012, "N", "Force of the liquid on the tank, tank z", Out::ForceTank(2)),
    output("momentTank.x", 1013, "N.m", "Moment of the liquid force about the tank origin, tank x", Out::MomentTank(0)),
    output("momentTank.y", 1014, "N.m", "Moment of the liquid force about the tank origin, tank y", Out::MomentTank(1)),
    output("momentTank.z", 1015, "N.m", "Moment of the liquid force about the tank origin, tank z", Out::MomentTank(2)),
    output("centroidTank.x", 1016, "m", "Liquid centroid, tank x", Out::CentroidTank(0)),
    output("centroidTank.y", 1017, "m", "Liquid centroid, tank y", Out::CentroidTank(1)),
    output("centroidTank.z", 1018, "m", "Liquid centroid, tank z", Out::CentroidTank(2)),
    // ---- outputs, liquid and solver diagnostics ----
    output("liquid.mass", 1019, "kg", "Liquid mass (integral of density over the reference volume; constant)", Out::Mass),
    output("liquid.volume", 1020, "m3", "Current liquid volume (integral of J over the reference volume)", Out::Volume),
    output("liquid.volumeError", 1021, "1", "Relative volume error V/V0 - 1 (incompressibility penalty quality)", Out::VolumeError),
    output("liquid.kineticEnergy", 1022, "J", "Kinetic energy of the liquid, world frame", Out::KineticEnergy),
    output("liquid.potentialEnergy", 1023, "J", "Gravity (relative to z = 0), penalty and contact energies", Out::PotentialEnergy),
    output("liquid.minJacobian", 1024, "1", "Smallest J = det F over the quadrature points (mesh quality; must stay > 0)", Out::MinJacobian),
    output("contact.maxPenetration", 1025, "m", "Largest penetration of the liquid boundary into the wall", Out::MaxPenetration),
    output("liquid.maxRelativeSpeed", 1026, "m/s", "Largest node speed relative to the tank's rigid motion", Out::MaxRelativeSpeed),
    output(
        "forceMean.x",
        1027,
        "N",
        "Force of the liquid on the tank averaged over the last communication step (impulse / step, from the liquid's momentum balance), world x: feed this back to conserve momentum exactly",
        Out::ForceMeanWorld(0),
    ),
    output("forceMean.y", 1028, "N", "The same, world y", Out::ForceMeanWorld(1)),
    output("forceMean.z", 1029, "N", "The same, world z", Out::ForceMeanWorld(2)),
    counter_output("solver.steps", 2001, "Internal integration steps since the start (saturates at 2^31-1)", Out::Steps),
    counter_output("solver.newtonIterations", 2002, "Newton iterations since the start, implicit integrator (saturates at 2^31-1)", Out::NewtonIterations),
];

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

/// Start values of every variable that stores one (inputs and parameters), in table order;
/// `None` for outputs.
pub fn start_values() -> Vec<Option<Value>> {
    VARIABLES.iter().map(Variable::start).collect()
}

/// Builds the configuration from stored parameter values (in table order, as [`start_values`]),
/// then validates it: the first problem is returned, naming the variable and the allowed range.
pub fn config_from_values(values: &[Option<Value>]) -> Result<SimulationConfig, ParameterError> {
    let mut config = SimulationConfig::default();
    for (variable, value) in VARIABLES.iter().zip(values) {
        if let (Role::Parameter(field), Some(value)) = (variable.role, value) {
            field.write(&mut config, variable.name, value.clone())?;
        }
    }
    config.validate()?;
    Ok(config)
}

/// Reads the Real input channels from stored values (table order).
fn input_arrays(values: &[Option<Value>]) -> ([f64; 3], [f64; 3], [f64; 3], [f64; 3]) {
    let (mut position, mut angles, mut velocity, mut angular_velocity) =
        ([0.0; 3], [0.0; 3], [0.0; 3], [0.0; 3]);
    for (variable, value) in VARIABLES.iter().zip(values) {
        if let (Role::Input(channel), Some(Value::Real(x))) = (variable.role, value) {
            match channel {
                InputChannel::Position(i) => position[i] = *x,
                InputChannel::Angle(i) => angles[i] = *x,
                InputChannel::Velocity(i) => velocity[i] = *x,
                InputChannel::AngularVelocity(i) => angular_velocity[i] = *x,
            }
        }
    }
    (position, angles, velocity, angular_velocity)
}

/// The tank input of the stored values. `with_velocities`: pass `tank.v*`/`tank.w*` (always
/// at initialization; afterwards when `motion.velocityInputs` is true).
pub fn tank_input(
    values: &[Option<Value>],
    with_velocities: bool,
    pose_derivatives: [[Option<f64>; POSE_CHANNELS]; 2],
) -> TankInput {
    let (position, angles, velocity, angular_velocity) = input_arrays(values);
    TankInput {
        position,
        angles,
        velocity: with_velocities.then_some(velocity),
        angular_velocity: with_velocities.then_some(angular_velocity),
        pose_derivatives,
    }
}

/// The stored value of `motion.velocityInputs`.
pub fn velocity_inputs_enabled(values: &[Option<Value>]) -> bool {
    VARIABLES.iter().zip(values).any(|(variable, value)| {
        variable.role == Role::Parameter(ParameterField::VelocityInputs)
            && *value == Some(Value::Boolean(true))
    })
}

/// The VTK output settings of the stored values: `None` when `output.directory` is empty (no
/// output). `output.interval` and `output.pointsPerEdge` are checked whether or not the output
/// is on, like every parameter.
pub fn output_settings(values: &[Option<Value>]) -> Result<Option<OutputSettings>, ParameterError> {
    let (mut directory, mut interval, mut points) =
        (String::new(), OUTPUT_INTERVAL_START, OUTPUT_POINTS_PER_EDGE_START);
    for (variable, value) in VARIABLES.iter().zip(values) {
        match (variable.role, value) {
            (Role::Parameter(ParameterField::OutputDirectory), Some(Value::String(d))) => {
                directory = d.clone()
            }
            (Role::Parameter(ParameterField::OutputInterval), Some(Value::Real(x))) => {
                interval = *x
            }
            (Role::Parameter(ParameterField::OutputPointsPerEdge), Some(Value::Integer(n))) => {
                points = *n
            }
            _ => {}
        }
    }
    if !(interval > 0.0 && interval.is_finite()) {
        return Err(ParameterError {
            name: "output.interval",
            value: interval,
            allowed: "output.interval > 0 s".to_string(),
        });
    }
    let range = POINTS_PER_EDGE_RANGE;
    let points_per_edge =
        usize::try_from(points).ok().filter(|n| range.contains(n)).ok_or_else(|| {
            ParameterError {
                name: "output.pointsPerEdge",
                value: f64::from(points),
                allowed: format!("output.pointsPerEdge in {}..{}", range.start(), range.end()),
            }
        })?;
    Ok((!directory.is_empty()).then(|| OutputSettings {
        directory: directory.into(),
        interval,
        points_per_edge,
    }))
}

/// A unit of `UnitDefinitions` (§2.2.2) with its SI base-unit exponents.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UnitDefinition {
    pub name: &'static str,
    /// Exponents of kg, m, s, rad; `None` when they are not integers (FMI 2.0 base-unit
    /// exponents are integers), e.g. `Pa/m1.5`: the unit is declared without `BaseUnit`.
    pub base_exponents: Option<[i32; 4]>,
    pub meaning: &'static str,
}

const fn unit(
    name: &'static str,
    kg: i32,
    m: i32,
    s: i32,
    rad: i32,
    meaning: &'static str,
) -> UnitDefinition {
    UnitDefinition { name, base_exponents: Some([kg, m, s, rad]), meaning }
}

/// Every unit used by a variable.
pub static UNITS: [UnitDefinition; 18] = [
    unit("1", 0, 0, 0, 0, "dimensionless"),
    unit("m", 0, 1, 0, 0, "metre"),
    unit("m/s", 0, 1, -1, 0, "metre per second"),
    unit("m/s2", 0, 1, -2, 0, "metre per second squared"),
    unit("m3", 0, 3, 0, 0, "cubic metre"),
    unit("rad", 0, 0, 0, 1, "radian"),
    unit("rad/s", 0, 0, -1, 1, "radian per second"),
    unit("s", 0, 0, 1, 0, "second"),
    unit("s/m", 0, -1, 1, 0, "second per metre (Hunt-Crossley factor)"),
    unit("kg", 1, 0, 0, 0, "kilogram"),
    unit("kg/m3", 1, -3, 0, 0, "kilogram per cubic metre"),
    unit("N", 1, 1, -2, 0, "newton = kg.m/s2"),
    unit("N.m", 1, 2, -2, 0, "newton metre = kg.m2/s2"),
    unit("J", 1, 2, -2, 0, "joule = kg.m2/s2"),
    unit("Pa", 1, -1, -2, 0, "pascal = kg/(m.s2)"),
    unit("Pa.s", 1, -1, -1, 0, "pascal second = kg/(m.s)"),
    unit("Pa.s2/m2", 1, -3, 0, 0, "pascal second squared per square metre = kg/m3"),
    UnitDefinition {
        name: "Pa/m1.5",
        base_exponents: None,
        meaning: "pascal per metre^1.5 = kg.m^-2.5.s^-2 (contact pressure per penetration^1.5; non-integer exponent)",
    },
];
