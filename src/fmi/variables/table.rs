//! The variable table: one row per FMI variable, in `ModelVariables` order.
//!
//! A row gives the name, the value reference, the unit and static range where there is one,
//! the description, and the binding: the [`Parameters`] field, tank-motion channel or output
//! it reads and writes. The type, causality, variability and `initial` follow from the row's
//! constructor (`real`, `count`, `choice`, `flag`, `text`: fixed parameters; `input`:
//! continuous Real inputs; `output`, `counter`: calculated outputs; `calculated`: a calculated
//! parameter). Everything else (modelDescription.xml, the documentation page, every get and
//! set, the configuration) is derived from this table.

use super::kinds::{Causality, Initial, Variability, VariableType};
use super::units::{Enumeration, SOLVER_METHOD, VOLUMETRIC_RULE};
use super::variable::{Binding, Field, Variable};
use crate::config::{IntegratorKind, SimulationConfig, VolumetricRule};
use crate::fmi::parameters::Parameters;
use crate::simulation::Outputs;

/// A static range: `(min, max)`.
type Range = (Option<f64>, Option<f64>);

const fn at_least(min: f64) -> Range {
    (Some(min), None)
}

const fn between(min: f64, max: f64) -> Range {
    (Some(min), Some(max))
}

#[allow(clippy::too_many_arguments)] // the attributes of a ScalarVariable, each named at its use
const fn row(
    name: &'static str,
    value_reference: u32,
    variable_type: VariableType,
    causality: Causality,
    unit: Option<&'static str>,
    range: Range,
    description: &'static str,
    binding: Binding,
) -> Variable {
    let (variability, initial) = match causality {
        Causality::Input => (Variability::Continuous, None),
        Causality::Output => match variable_type {
            VariableType::Real => (Variability::Continuous, Some(Initial::Calculated)),
            _ => (Variability::Discrete, Some(Initial::Calculated)),
        },
        Causality::CalculatedParameter => (Variability::Fixed, Some(Initial::Calculated)),
        _ => (Variability::Fixed, Some(Initial::Exact)),
    };
    Variable {
        name,
        value_reference,
        variable_type,
        causality,
        variability,
        initial,
        unit,
        min: range.0,
        max: range.1,
        description,
        binding,
    }
}

const NONE: Range = (None, None);

/// A continuous Real input bound to a pose or velocity channel ([`Binding::Pose`],
/// [`Binding::Velocity`]).
const fn input(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    binding: Binding,
    description: &'static str,
) -> Variable {
    row(name, vr, VariableType::Real, Causality::Input, Some(unit), NONE, description, binding)
}

const fn real(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    range: Range,
    description: &'static str,
    field: Field<f64>,
) -> Variable {
    row(
        name,
        vr,
        VariableType::Real,
        Causality::Parameter,
        Some(unit),
        range,
        description,
        Binding::Real(field),
    )
}

const fn count(
    name: &'static str,
    vr: u32,
    range: Range,
    description: &'static str,
    field: Field<usize>,
) -> Variable {
    row(
        name,
        vr,
        VariableType::Integer,
        Causality::Parameter,
        None,
        range,
        description,
        Binding::Count(field),
    )
}

const fn choice(
    name: &'static str,
    vr: u32,
    enumeration: &'static Enumeration,
    description: &'static str,
    get: fn(&Parameters) -> i32,
    set: fn(&mut Parameters, i32) -> bool,
) -> Variable {
    row(
        name,
        vr,
        VariableType::Integer,
        Causality::Parameter,
        None,
        NONE,
        description,
        Binding::Choice(enumeration, get, set),
    )
}

const fn flag(
    name: &'static str,
    vr: u32,
    description: &'static str,
    field: Field<bool>,
) -> Variable {
    row(
        name,
        vr,
        VariableType::Boolean,
        Causality::Parameter,
        None,
        NONE,
        description,
        Binding::Flag(field),
    )
}

const fn text(
    name: &'static str,
    vr: u32,
    description: &'static str,
    field: Field<String>,
) -> Variable {
    row(
        name,
        vr,
        VariableType::String,
        Causality::Parameter,
        None,
        NONE,
        description,
        Binding::Text(field),
    )
}

const fn calculated(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    description: &'static str,
    get: fn(&SimulationConfig) -> f64,
) -> Variable {
    row(
        name,
        vr,
        VariableType::Real,
        Causality::CalculatedParameter,
        Some(unit),
        NONE,
        description,
        Binding::Calculated(get),
    )
}

const fn output(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    description: &'static str,
    get: fn(&Outputs) -> f64,
) -> Variable {
    row(
        name,
        vr,
        VariableType::Real,
        Causality::Output,
        Some(unit),
        NONE,
        description,
        Binding::Output(get),
    )
}

const fn counter(
    name: &'static str,
    vr: u32,
    description: &'static str,
    get: fn(&Outputs) -> u64,
) -> Variable {
    row(
        name,
        vr,
        VariableType::Integer,
        Causality::Output,
        None,
        NONE,
        description,
        Binding::Counter(get),
    )
}

/// Sets an enumeration field from a code; false for a code that names no value.
fn set_code<T>(field: &mut T, value: Option<T>) -> bool {
    value.map(|v| *field = v).is_some()
}

/// Every variable, in `ModelVariables` order (a variable's 1-based position here is its
/// `index` in `ModelStructure`). One line per row, unformatted, so that a row reads as one
/// declaration.
#[rustfmt::skip]
pub static VARIABLES: &[Variable] = &[
    // ---- inputs: the tank's motion, world frame ----
    input("tank.x", 1, "m", Binding::Pose(0), "Tank origin (centre of the tank on its axis), world x"),
    input("tank.y", 2, "m", Binding::Pose(1), "Tank origin, world y (lateral)"),
    input("tank.z", 3, "m", Binding::Pose(2), "Tank origin, world z (up; gravity acts along -z)"),
    input("tank.roll", 4, "rad", Binding::Pose(3), "Roll angle about the tank x axis (intrinsic z-y-x: applied last)"),
    input("tank.pitch", 5, "rad", Binding::Pose(4), "Pitch angle about the once-rotated y axis (intrinsic z-y-x)"),
    input("tank.yaw", 6, "rad", Binding::Pose(5), "Yaw angle about the world z axis (intrinsic z-y-x: applied first)"),
    input("tank.vx", 7, "m/s", Binding::Velocity(0), "Velocity of the tank origin, world x; used when motion.velocityInputs, and always as the initial velocity"),
    input("tank.vy", 8, "m/s", Binding::Velocity(1), "Velocity of the tank origin, world y; used when motion.velocityInputs, and always as the initial velocity"),
    input("tank.vz", 9, "m/s", Binding::Velocity(2), "Velocity of the tank origin, world z; used when motion.velocityInputs, and always as the initial velocity"),
    input("tank.wx", 10, "rad/s", Binding::Velocity(3), "Angular velocity of the tank, world x; used when motion.velocityInputs, and always as the initial angular velocity"),
    input("tank.wy", 11, "rad/s", Binding::Velocity(4), "Angular velocity of the tank, world y; used when motion.velocityInputs, and always as the initial angular velocity"),
    input("tank.wz", 12, "rad/s", Binding::Velocity(5), "Angular velocity of the tank, world z; used when motion.velocityInputs, and always as the initial angular velocity"),
    // ---- Real parameters ----
    real("tank.radius", 101, "m", at_least(0.0), "Radius R of the cylindrical shell (> 0)", |p| &mut p.simulation.tank.radius),
    real("tank.length", 102, "m", at_least(0.0), "Length L of the cylindrical part only, along the tank x axis, heads excluded (overall length L + 2 tank.headDepth; >= 0, > 0 with flat ends)", |p| &mut p.simulation.tank.cylinder_length),
    real("tank.headDepth", 103, "m", at_least(0.0), "Semi-axis a of the semi-ellipsoidal heads along the axis (>= 0; 0 = flat ends)", |p| &mut p.simulation.tank.head_depth),
    real("fill.height", 104, "m", at_least(0.0), "Liquid height at rest above the bottom of the tank (0 < h < 2 tank.radius); not used when fill.volumeFraction is set", |p| &mut p.simulation.fill_height),
    real("fill.volumeFraction", 122, "1", between(0.0, 1.0), "Fill as a fraction of the tank's volume, heads included (0 < f < 1); sets the fill height instead of fill.height; 0 = not used (the default)", |p| &mut p.fill_volume_fraction),
    real("liquid.density", 105, "kg/m3", at_least(0.0), "Liquid density (> 0)", |p| &mut p.simulation.liquid.density),
    real("liquid.viscosity", 106, "Pa.s", at_least(0.0), "Dynamic (shear) viscosity of the liquid (>= 0)", |p| &mut p.simulation.liquid.viscosity),
    real("liquid.bulkModulus", 107, "Pa", at_least(0.0), "Penalty bulk modulus k of the incompressibility energy k/2 (J-1)^2 per reference volume (> 0)", |p| &mut p.simulation.liquid.bulk_modulus),
    real("liquid.bulkViscosity", 108, "Pa.s", at_least(0.0), "Penalty bulk viscosity c of the energy c/2 (dJ/dt)^2 per reference volume (>= 0)", |p| &mut p.simulation.liquid.bulk_viscosity),
    real("liquid.dilatationModulus", 129, "Pa", at_least(0.0), "Stiffness k_d of each element's linear dilatation moments, energy k_d/2 sum_i m_i^2 added to the penalty: the liquid's bulk modulus against the compression a rigid tank acceleration causes (>= 0; 0 = the paper's penalty alone)", |p| &mut p.simulation.liquid.dilatation_modulus),
    real("liquid.shearStabilization", 119, "Pa", at_least(0.0), "Shear stabilization modulus G of a weak deviatoric elastic energy G |dev E|^2 per reference volume; holds the zero-stiffness vortical modes (>= 0; stiffens sloshing by about G/(rho g h))", |p| &mut p.simulation.liquid.shear_stabilization),
    real("contact.stiffness", 109, "Pa/m1.5", at_least(0.0), "Contact pressure coefficient K in p = K d^1.5 (1 + chi dd/dt) + C dd/dt |dd/dt| (> 0)", |p| &mut p.simulation.contact.stiffness),
    real("contact.damping", 110, "Pa.s2/m2", at_least(0.0), "Contact damping C of the term C dd/dt |dd/dt| (>= 0)", |p| &mut p.simulation.contact.damping),
    real("contact.huntCrossley", 111, "s/m", at_least(0.0), "Hunt-Crossley damping factor chi (>= 0)", |p| &mut p.simulation.contact.hunt_crossley),
    real("contact.friction", 112, "1", at_least(0.0), "Coulomb friction coefficient between liquid and wall (>= 0)", |p| &mut p.simulation.contact.friction),
    real("contact.frictionSlipSpeed", 113, "m/s", at_least(0.0), "Slip speed below which friction is regularized linearly (> 0)", |p| &mut p.simulation.contact.friction_slip_speed),
    real("solver.maxStep", 114, "s", between(1e-6, 1.0), "Largest internal integration step (0 < maxStep <= 1)", |p| &mut p.simulation.solver.max_step),
    real("solver.rhoInfinity", 115, "1", between(0.0, 1.0), "Spectral radius at infinite frequency of the generalized-alpha integrator (0..1)", |p| &mut p.simulation.solver.rho_infinity),
    real("solver.newtonTolerance", 116, "1", between(0.0, 1.0), "Relative tolerance of the Newton iterations (0 < tol < 1)", |p| &mut p.simulation.solver.newton_tolerance),
    real("solver.explicitSafety", 117, "1", between(0.0, 1.0), "Safety factor on the estimated explicit stability limit (0 < s <= 1)", |p| &mut p.simulation.solver.explicit_safety),
    real("gravity", 118, "m/s2", at_least(0.0), "Magnitude of gravity, acting along world -z (>= 0)", |p| &mut p.simulation.gravity),
    real("guard.minJacobianWarning", 123, "1", between(0.0, 1.0), "Validity guard: below this smallest J = det F a step is kept with a warning (soft limit, 0 to 1)", |p| &mut p.simulation.guard.min_jacobian_soft),
    real("guard.minJacobianDiscard", 124, "1", between(0.0, 1.0), "Validity guard: at or below this smallest J = det F a step is discarded (hard limit, 0 to 1)", |p| &mut p.simulation.guard.min_jacobian_hard),
    real("guard.volumeErrorWarning", 125, "1", at_least(0.0), "Validity guard: beyond this relative volume error |V/V0 - 1| a step is kept with a warning (soft limit, >= 0)", |p| &mut p.simulation.guard.volume_error_soft),
    real("guard.volumeErrorDiscard", 126, "1", at_least(0.0), "Validity guard: beyond this relative volume error |V/V0 - 1| a step is discarded (hard limit, >= 0)", |p| &mut p.simulation.guard.volume_error_hard),
    real("guard.penetrationWarning", 127, "1", at_least(0.0), "Validity guard: beyond this largest penetration into the wall, as a fraction of tank.radius, a step is kept with a warning (soft limit, >= 0)", |p| &mut p.simulation.guard.penetration_soft),
    real("guard.penetrationDiscard", 128, "1", at_least(0.0), "Validity guard: beyond this largest penetration into the wall, as a fraction of tank.radius, a step is discarded (hard limit, >= 0)", |p| &mut p.simulation.guard.penetration_hard),
    real("solver.viscousThreshold", 121, "1", at_least(0.0), "The viscous stress is computed only when the estimated viscous damping ratio 2 nu k^2/omega of the first sloshing mode reaches this value (>= 0; 0 = always; water in the default tank: 7e-7)", |p| &mut p.simulation.solver.viscous_threshold),
    real("vtk.interval", 120, "s", at_least(0.0), "Time between VTK snapshots when vtk.directory is set: written at the start time and at the first communication point at or after each further multiple (> 0)", |p| &mut p.vtk.interval),
    // ---- Integer parameters ----
    count("contact.pointsPerEdge", 201, between(1.0, 8.0), "Contact sample points per element edge on boundary faces (1..8; n x n per face)", |p| &mut p.simulation.contact.points_per_edge),
    count("mesh.nx", 202, between(1.0, 32.0), "Liquid elements along the tank axis (1..32)", |p| &mut p.simulation.mesh.nx),
    count("mesh.ny", 203, between(1.0, 32.0), "Liquid elements across the tank (1..32)", |p| &mut p.simulation.mesh.ny),
    count("mesh.nz", 204, between(1.0, 32.0), "Liquid elements vertically (1..32; nx ny nz <= 4096)", |p| &mut p.simulation.mesh.nz),
    choice("solver.method", 205, &SOLVER_METHOD, "Time integrator: 1 explicit central difference, 2 implicit generalized-alpha", |p| p.simulation.solver.method.code(), |p, c| set_code(&mut p.simulation.solver.method, IntegratorKind::from_code(c))),
    count("solver.quadrature", 206, between(2.0, 4.0), "Gauss points per direction of the element quadrature (2..4)", |p| &mut p.simulation.solver.quadrature),
    choice("solver.volumetricRule", 207, &VOLUMETRIC_RULE, "Where J-1 is evaluated: 1 full quadrature, 2 reduced 2x2x2, 3 mean dilatation", |p| p.simulation.solver.volumetric_rule.code(), |p, c| set_code(&mut p.simulation.solver.volumetric_rule, VolumetricRule::from_code(c))),
    count("vtk.pointsPerEdge", 208, between(3.0, 16.0), "VTK samples per element edge (3..16): (n-1)^3 hexahedra per element show the curved element shape", |p| &mut p.vtk.points_per_edge),
    // ---- Boolean parameters ----
    flag("motion.velocityInputs", 301, "true: tank.v* and tank.w* are read at every communication point; false: velocities are reconstructed from the poses", |p| &mut p.velocity_inputs),
    flag("solver.jacobianReuse", 302, "true: the implicit integrator keeps its factorized iteration matrix across steps and refreshes it when Newton contracts slowly; false: forms and factorizes it at the start of every step", |p| &mut p.simulation.solver.jacobian_reuse),
    flag("solver.singlePrecision", 303, "true: the implicit integrator factorizes its iteration matrix and solves with it in single precision (fast); false: in double precision, which with solver.secantUpdates = false makes results a smooth function of the inputs (runs whose inputs differ by an ulp stay together)", |p| &mut p.simulation.solver.single_precision),
    flag("solver.secantUpdates", 304, "true: Broyden's secant updates improve the kept iteration matrix within a step (fewer refreshes); false: plain corrections with the kept matrix (see solver.singlePrecision)", |p| &mut p.simulation.solver.secant_updates),
    flag("solver.predictedConvergence", 305, "true: an implicit step is accepted when the Newton iteration's observed contraction predicts the corrected iterate's residual within the tolerance, without evaluating it (one force evaluation fewer in most steps); false: every accepted iterate is evaluated", |p| &mut p.simulation.solver.predicted_convergence),
    // ---- String parameter ----
    text("vtk.directory", 401, "VTK output directory (created if needed; relative to the working directory of the process): tank.vtu, liquid_NNNNNN.vtu and the series liquid.pvd, all in the tank frame; empty = no output (the default)", |p| &mut p.vtk.directory),
    // ---- calculated parameter ----
    calculated("fill.heightUsed", 501, "m", "The fill height at rest the simulation uses: fill.height, or the height of fill.volumeFraction", |c| c.fill_height),
    // ---- outputs, world frame ----
    output("force.x", 1001, "N", "Force of the liquid on the tank, world x", |o| o.force_world[0]),
    output("force.y", 1002, "N", "Force of the liquid on the tank, world y", |o| o.force_world[1]),
    output("force.z", 1003, "N", "Force of the liquid on the tank, world z (about -weight at rest)", |o| o.force_world[2]),
    output("moment.x", 1004, "N.m", "Moment of the liquid force about the tank origin, world x", |o| o.moment_world[0]),
    output("moment.y", 1005, "N.m", "Moment of the liquid force about the tank origin, world y", |o| o.moment_world[1]),
    output("moment.z", 1006, "N.m", "Moment of the liquid force about the tank origin, world z", |o| o.moment_world[2]),
    output("centroid.x", 1007, "m", "Liquid centroid, world x", |o| o.centroid_world[0]),
    output("centroid.y", 1008, "m", "Liquid centroid, world y", |o| o.centroid_world[1]),
    output("centroid.z", 1009, "m", "Liquid centroid, world z", |o| o.centroid_world[2]),
    // ---- outputs, tank frame ----
    output("forceTank.x", 1010, "N", "Force of the liquid on the tank, tank x (along the axis)", |o| o.force_tank[0]),
    output("forceTank.y", 1011, "N", "Force of the liquid on the tank, tank y", |o| o.force_tank[1]),
    output("forceTank.z", 1012, "N", "Force of the liquid on the tank, tank z", |o| o.force_tank[2]),
    output("momentTank.x", 1013, "N.m", "Moment of the liquid force about the tank origin, tank x", |o| o.moment_tank[0]),
    output("momentTank.y", 1014, "N.m", "Moment of the liquid force about the tank origin, tank y", |o| o.moment_tank[1]),
    output("momentTank.z", 1015, "N.m", "Moment of the liquid force about the tank origin, tank z", |o| o.moment_tank[2]),
    output("centroidTank.x", 1016, "m", "Liquid centroid, tank x", |o| o.centroid_tank[0]),
    output("centroidTank.y", 1017, "m", "Liquid centroid, tank y", |o| o.centroid_tank[1]),
    output("centroidTank.z", 1018, "m", "Liquid centroid, tank z", |o| o.centroid_tank[2]),
    // ---- outputs, liquid and solver diagnostics ----
    output("liquid.mass", 1019, "kg", "Liquid mass (integral of density over the reference volume; constant)", |o| o.mass),
    output("liquid.volume", 1020, "m3", "Current liquid volume (integral of J over the reference volume)", |o| o.volume),
    output("liquid.volumeError", 1021, "1", "Relative volume error V/V0 - 1 (incompressibility penalty quality)", |o| o.volume_error),
    output("liquid.kineticEnergy", 1022, "J", "Kinetic energy of the liquid, world frame", |o| o.kinetic_energy),
    output("liquid.potentialEnergy", 1023, "J", "Gravity (relative to z = 0), penalty and contact energies", |o| o.potential_energy),
    output("liquid.minJacobian", 1024, "1", "Smallest J = det F over the quadrature points (mesh quality; must stay > 0)", |o| o.min_jacobian),
    output("contact.maxPenetration", 1025, "m", "Largest penetration of the liquid boundary into the wall: over the whole surface, sampled on 9 points per element edge (edges and corners of the faces included), and the contact points", |o| o.max_penetration),
    output("liquid.maxRelativeSpeed", 1026, "m/s", "Largest node speed relative to the tank's rigid motion", |o| o.max_relative_speed),
    output("forceMean.x", 1027, "N", "Force of the liquid on the tank averaged over the last communication step (impulse / step, from the liquid's momentum balance), world x: feed this back to conserve momentum exactly", |o| o.force_mean_world[0]),
    output("forceMean.y", 1028, "N", "The same, world y", |o| o.force_mean_world[1]),
    output("forceMean.z", 1029, "N", "The same, world z", |o| o.force_mean_world[2]),
    counter("solver.steps", 2001, "Internal integration steps since the start (saturates at 2^31-1)", |o| o.steps),
    counter("solver.newtonIterations", 2002, "Newton iterations since the start, implicit integrator (saturates at 2^31-1)", |o| o.newton_iterations),
    counter("solver.factorizations", 2003, "Factorizations of the implicit iteration matrix since the start (saturates at 2^31-1): the Newton matrix is formed again when Newton contracts slowly", |o| o.factorizations),
];
