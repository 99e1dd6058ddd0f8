//! Parameters of a TankSlosh simulation, their units, defaults and allowed ranges.
//!
//! Every field documents its unit and default. [`SimulationConfig::validate`] checks every
//! range and returns a [`ParameterError`] that names the parameter (with the FMI variable name,
//! e.g. `fill.height`) and the allowed range, so that the FMI layer can log it unchanged.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Largest element count per direction (`mesh.nx`, `mesh.ny`, `mesh.nz`): beyond it the dense
/// and banded solvers and the explicit step make a run impractically slow on one core.
pub const MAX_ELEMENTS_PER_DIRECTION: usize = 32;
/// Largest total element count nx·ny·nz.
pub const MAX_ELEMENTS_TOTAL: usize = 4096;

/// Below this estimated viscous damping ratio of the fundamental sloshing mode the viscous
/// stress is not computed: it is negligible against the damping the integrator and the
/// penalty give the mode (ζ ≈ 1e-3, docs/accuracy.md). Water in the default tank
/// (ζ_visc ≈ 8e-7) skips it; a heavy oil of 1 Pa·s (ζ_visc ≈ 8e-4) keeps it.
pub const VISCOUS_DAMPING_THRESHOLD: f64 = 1e-4;

/// Tank geometry in its own frame: origin at the tank centre on its axis, x along the axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TankParameters {
    /// Radius R of the cylinder \[m\] (`tank.radius`, default 1.4, the paper's 2.8 m diameter).
    pub radius: f64,
    /// Length L of the cylindrical part only, heads excluded \[m\] (`tank.length`, default 12,
    /// the paper's); the tank's overall length is L + 2a.
    pub cylinder_length: f64,
    /// Semi-axis a of the semi-ellipsoidal heads along the tank axis \[m\] (`tank.headDepth`);
    /// 0 = flat ends. Default 0: the paper gives no head shape, and the reference values of the
    /// longitudinal sloshing frequency and sloshing mass (docs/method.md §6) are for flat ends.
    pub head_depth: f64,
}

impl TankParameters {
    /// Inner volume of the tank \[m³\]: the cylinder π R² L and the two semi-ellipsoidal
    /// heads, together an ellipsoid of semi-axes a, R, R: 4/3 π R² a.
    pub fn volume(&self) -> f64 {
        let r = self.radius;
        std::f64::consts::PI * r * r * (self.cylinder_length + 4.0 / 3.0 * self.head_depth)
    }

    /// The fill height at rest \[m\] whose liquid volume (heads included,
    /// [`crate::mesh::exact_liquid_volume`]) is `fraction` of [`TankParameters::volume`], for
    /// 0 < fraction < 1 and a valid tank. The volume grows monotonically with the height, so
    /// bisection on [0, 2R] finds it to the last bits (deterministically: the same tank and
    /// fraction give the same height on every machine).
    pub fn fill_height_for_volume_fraction(&self, fraction: f64) -> f64 {
        let target = fraction * self.volume();
        let (mut low, mut high) = (0.0, 2.0 * self.radius);
        for _ in 0..200 {
            let mid = 0.5 * (low + high);
            if mid <= low || mid >= high {
                break;
            }
            if crate::mesh::exact_liquid_volume(self, mid) < target {
                low = mid;
            } else {
                high = mid;
            }
        }
        0.5 * (low + high)
    }
}

/// Properties of the liquid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LiquidParameters {
    /// Density ρ [kg/m³] (`liquid.density`, default 1000).
    pub density: f64,
    /// Dynamic (shear) viscosity μ [Pa·s] (`liquid.viscosity`, default 9.3e-4, the paper's).
    /// The viscous stress is computed only where it matters: see
    /// [`SimulationConfig::viscous_damping_estimate`] and [`VISCOUS_DAMPING_THRESHOLD`].
    pub viscosity: f64,
    /// Penalty bulk modulus k of the position-level incompressibility energy ½k(J−1)² per unit
    /// reference volume \[Pa\] (`liquid.bulkModulus`, default 1e6, the paper's k_IC).
    pub bulk_modulus: f64,
    /// Penalty bulk viscosity c of the velocity-level energy ½cJ̇² per unit reference volume
    /// [Pa·s] (`liquid.bulkViscosity`, default 1e4, the paper's c_TD).
    pub bulk_viscosity: f64,
    /// Shear stabilization modulus G \[Pa\] (`liquid.shearStabilization`): a weak deviatoric
    /// elastic energy G|dev E|² per unit reference volume. A shear-free penalty fluid has
    /// "vortical" modes of zero stiffness, and the discretization turns some of them slightly
    /// unstable at the hydrostatic state (an e-folding time of seconds); G holds them. It
    /// stiffens sloshing by about G/(ρ g h): see docs/accuracy.md for its measured effect.
    pub shear_stabilization: f64,
    /// Stiffness k_d \[Pa\] of each element's linear dilatation moments
    /// (`liquid.dilatationModulus`): the energy ½k_d Σ_i m_i², m_i = ∫φ_i (J − 1) dV0 over the
    /// element's orthonormal linear functions φ_i, on top of the penalty ½k∫(J−1)². The
    /// compression a rigid acceleration of the tank causes is linear in depth, so k + k_d is
    /// the liquid's stiffness against it, while the higher-order dilatations keep k
    /// (docs/method.md §3). 0 = the paper's penalty alone.
    #[serde(default)]
    pub dilatation_modulus: f64,
}

/// Liquid–wall contact law (paper eq. 19), per unit reference area of the liquid's boundary:
/// each sample point i carries the tributary area A_i and the pressure
/// p = K δ^{3/2} (1 + χ δ̇) + C δ̇|δ̇|, so that the paper's point stiffness is K·A_i.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactParameters {
    /// K [Pa/m^1.5] (`contact.stiffness`, default 1e8: about 2.7 mm penetration under the
    /// 13.7 kPa hydrostatic pressure at the bottom of a half-full 2.8 m tank).
    pub stiffness: f64,
    /// C of the paper's damping term C δ̇|δ̇| [Pa·s²/m²] (`contact.damping`, default 0).
    pub damping: f64,
    /// χ of the Hunt–Crossley damping term K δ^{3/2} χ δ̇ [s/m] (`contact.huntCrossley`,
    /// default 0). χ ≈ 50 s/m (restitution → 0 at sloshing impact speeds) removes most of the
    /// contact chatter of large sloshing without changing free sloshing, but the force
    /// sampled at communication points then no longer integrates to the liquid's momentum
    /// change in a coupled run, so it is off by default (docs/decisions.md).
    pub hunt_crossley: f64,
    /// Coulomb friction coefficient μ_f \[1\] (`contact.friction`, default 0: liquid–wall
    /// friction has no physical basis).
    pub friction: f64,
    /// Slip speed below which Coulomb friction is regularized linearly [m/s].
    pub friction_slip_speed: f64,
    /// Contact sample points per element edge on each boundary face (n×n points per face;
    /// `contact.pointsPerEdge`, default 4): the fewest for which the hydrostatic state of the
    /// default mesh has no unstable mode (examples/eig.rs; with 3 it is strongly unstable),
    /// and no error of the benchmark sweep changes from 4 to 5 (docs/decisions.md).
    pub points_per_edge: usize,
}

/// Where the incompressibility penalty (J − 1) is evaluated (docs/method.md §3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum VolumetricRule {
    /// At every point of the element quadrature: U = ½k∫(J−1)² dV0.
    Full,
    /// At the 2×2×2 Gauss points only (reduced integration of the penalty).
    Reduced,
    /// Once per element with the mean dilatation J̄ = V/V0: U = ½kV0(J̄−1)².
    MeanDilatation,
}

impl VolumetricRule {
    /// The integer code of the FMI parameter `solver.volumetricRule`.
    pub fn code(self) -> i32 {
        match self {
            VolumetricRule::Full => 1,
            VolumetricRule::Reduced => 2,
            VolumetricRule::MeanDilatation => 3,
        }
    }
    /// Inverse of [`VolumetricRule::code`].
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            1 => Some(VolumetricRule::Full),
            2 => Some(VolumetricRule::Reduced),
            3 => Some(VolumetricRule::MeanDilatation),
            _ => None,
        }
    }
}

/// Time integrator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum IntegratorKind {
    /// Central difference (velocity Verlet) with the automatic stable step.
    Explicit,
    /// Generalized-α with Newton, the analytic tangent and Jacobian reuse.
    Implicit,
}

impl IntegratorKind {
    /// The integer code of the FMI parameter `solver.method` (1 explicit, 2 implicit).
    pub fn code(self) -> i32 {
        match self {
            IntegratorKind::Explicit => 1,
            IntegratorKind::Implicit => 2,
        }
    }
    /// Inverse of [`IntegratorKind::code`].
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            1 => Some(IntegratorKind::Explicit),
            2 => Some(IntegratorKind::Implicit),
            _ => None,
        }
    }
}

/// Mesh of the liquid: elements along the tank axis, across, and vertically.
///
/// Default 1 × 3 × 2: the coarsest mesh found to meet every accuracy target of
/// docs/accuracy.md (first transverse frequency within 2 % at h/D = 0.3, 0.5, 0.7, first
/// longitudinal within 2 %, sloshing masses within 10 %, quasi-static shifts within 3 % and
/// 5 %, and a ×10 stiffer penalty moving both frequencies by less than 1 %). One element along
/// the 12 m tank carries the first longitudinal mode; coarser sections failed one target each:
/// 1×1×2 and 1×2×3 lock under a ×10 penalty (+4.5 %, −1.8 %), 1×2×2 misses h/D = 0.7 (+2.1 %).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeshParameters {
    /// Elements along the tank (`mesh.nx`).
    pub nx: usize,
    /// Elements across (`mesh.ny`).
    pub ny: usize,
    /// Elements vertically (`mesh.nz`).
    pub nz: usize,
}

/// The default of a switch that is on unless said otherwise (older saved states lack it).
fn enabled() -> bool {
    true
}

/// Solver settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolverParameters {
    /// Integrator (`solver.method`).
    pub method: IntegratorKind,
    /// Largest internal step \[s\] (`solver.maxStep`); the explicit integrator also respects its
    /// stable step.
    pub max_step: f64,
    /// Gauss points per direction of the element quadrature, 2…4 (`solver.quadrature`).
    pub quadrature: usize,
    /// Where (J − 1) is evaluated (`solver.volumetricRule`).
    pub volumetric_rule: VolumetricRule,
    /// Spectral radius at infinite frequency of the generalized-α integrator, 0…1.
    pub rho_infinity: f64,
    /// Tolerance of the implicit integrator's Newton iterations on |residual| / (m g)
    /// (`solver.newtonTolerance`, default 3e-5; the static solve always uses 1e-10). Every
    /// step takes at least one Newton correction (`integrator::implicit`): accepting the
    /// predictor lets the energy of a liquid at rest creep up. 3e-5 keeps the force error well
    /// below the scene's discretization error; looser tolerances make the force noisy enough
    /// in slow manoeuvres that the bogie loads no longer sum to the weight within 1e-4
    /// (tests/test_axle_load.py). The sweep behind the choice: docs/decisions.md.
    pub newton_tolerance: f64,
    /// Safety factor applied to the estimated explicit stability limit, (0, 1].
    pub explicit_safety: f64,
    /// Keep the implicit integrator's factorized iteration matrix across steps, refreshing it
    /// only when Newton contracts slowly (`solver.jacobianReuse`, default true); false forms
    /// and factorizes it at the start of every step (for the benchmark's comparison).
    pub jacobian_reuse: bool,
    /// Factorize the implicit integrator's iteration matrix, and solve with it, in single
    /// precision (`solver.singlePrecision`, default true); false: in double precision.
    /// A single-precision solve rounds each Newton correction to 24 bits, which makes the
    /// converged step a discontinuous function of its inputs at the level of 6e-8 of the
    /// first correction: two runs whose inputs differ by an ulp then differ by far more
    /// (docs/method.md §8).
    #[serde(default = "enabled")]
    pub single_precision: bool,
    /// Broyden's secant updates of the kept iteration matrix within a step
    /// (`solver.secantUpdates`, default true): fewer matrix refreshes, but the corrections
    /// then depend on ratios of successive corrections, and the step's sensitivity to its
    /// inputs no longer shrinks with the Newton error (docs/method.md §8).
    #[serde(default = "enabled")]
    pub secant_updates: bool,
    /// Accept an implicit step when the Newton iteration's observed contraction predicts the
    /// corrected iterate's residual within the tolerance, without evaluating its forces
    /// (`solver.predictedConvergence`, default true; module doc of `integrator::implicit`);
    /// false: every accepted iterate is evaluated.
    #[serde(default = "enabled")]
    pub predicted_convergence: bool,
    /// The viscous stress is computed only when the estimated viscous damping ratio
    /// [`SimulationConfig::viscous_damping_estimate`] reaches this value
    /// (`solver.viscousThreshold`, default [`VISCOUS_DAMPING_THRESHOLD`]; 0 = always).
    pub viscous_threshold: f64,
}

/// The validity guards' limits, checked after every communication step (`crate::validity`):
/// beyond a hard limit the step is discarded, between the soft and the hard limit it is kept
/// with a warning. The defaults lie 2.8–4.4× beyond the largest excursions of the paper's
/// scenes on the default mesh (min J 0.91, |V/V0 − 1| 0.0072, penetration 0.034 R).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GuardLimits {
    /// Soft lower limit of min J \[1\] (`guard.minJacobianWarning`, default 0.75).
    pub min_jacobian_soft: f64,
    /// Hard lower limit of min J \[1\] (`guard.minJacobianDiscard`, default 0.5): at or below
    /// it the step is discarded.
    pub min_jacobian_hard: f64,
    /// Soft limit of |V/V0 − 1| \[1\] (`guard.volumeErrorWarning`, default 0.03).
    pub volume_error_soft: f64,
    /// Hard limit of |V/V0 − 1| \[1\] (`guard.volumeErrorDiscard`, default 0.1).
    pub volume_error_hard: f64,
    /// Soft limit of the largest penetration, as a fraction of the tank radius \[1\]
    /// (`guard.penetrationWarning`, default 0.15).
    pub penetration_soft: f64,
    /// Hard limit of the largest penetration, as a fraction of the tank radius \[1\]
    /// (`guard.penetrationDiscard`, default 0.5).
    pub penetration_hard: f64,
}

impl Default for GuardLimits {
    fn default() -> Self {
        GuardLimits {
            min_jacobian_soft: 0.75,
            min_jacobian_hard: 0.5,
            volume_error_soft: 0.03,
            volume_error_hard: 0.1,
            penetration_soft: 0.15,
            penetration_hard: 0.5,
        }
    }
}

impl GuardLimits {
    /// min J limits in [0, 1], the others ≥ 0. A warning limit beyond its discard limit is
    /// allowed: it never warns before the discard.
    fn validate(&self) -> Result<(), ParameterError> {
        let g = self;
        for (name, value) in [
            ("guard.minJacobianWarning", g.min_jacobian_soft),
            ("guard.minJacobianDiscard", g.min_jacobian_hard),
        ] {
            check(name, value, (0.0..=1.0).contains(&value), format!("0 ≤ {name} ≤ 1"))?;
        }
        for (name, value) in [
            ("guard.volumeErrorWarning", g.volume_error_soft),
            ("guard.volumeErrorDiscard", g.volume_error_hard),
            ("guard.penetrationWarning", g.penetration_soft),
            ("guard.penetrationDiscard", g.penetration_hard),
        ] {
            check(name, value, value >= 0.0, format!("{name} ≥ 0"))?;
        }
        Ok(())
    }
}

/// Everything that defines a simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimulationConfig {
    pub tank: TankParameters,
    /// Fill height h of the liquid at rest, measured from the bottom of the tank \[m\]
    /// (`fill.height`, default 1.4 = half full), 0 < h < 2R.
    pub fill_height: f64,
    pub liquid: LiquidParameters,
    pub contact: ContactParameters,
    pub mesh: MeshParameters,
    pub solver: SolverParameters,
    /// Magnitude of gravity [m/s²] (`gravity`, default 9.81), acting along −z of the world.
    pub gravity: f64,
    /// The validity guards' limits.
    pub guard: GuardLimits,
}

impl Default for SimulationConfig {
    fn default() -> Self {
        SimulationConfig {
            tank: TankParameters { radius: 1.4, cylinder_length: 12.0, head_depth: 0.0 },
            fill_height: 1.4,
            liquid: LiquidParameters {
                density: 1000.0,
                viscosity: 9.3e-4,
                bulk_modulus: 1.0e6,
                bulk_viscosity: 1.0e4,
                shear_stabilization: 10.0,
                dilatation_modulus: 0.0,
            },
            contact: ContactParameters {
                stiffness: 1.0e8,
                damping: 0.0,
                hunt_crossley: 0.0,
                friction: 0.0,
                friction_slip_speed: 1.0e-3,
                points_per_edge: 4,
            },
            mesh: MeshParameters { nx: 1, ny: 3, nz: 2 },
            solver: SolverParameters {
                method: IntegratorKind::Implicit,
                max_step: 0.01,
                quadrature: 4,
                volumetric_rule: VolumetricRule::Full,
                rho_infinity: 0.8,
                newton_tolerance: 3.0e-5,
                explicit_safety: 0.8,
                jacobian_reuse: true,
                single_precision: true,
                secant_updates: true,
                predicted_convergence: true,
                viscous_threshold: VISCOUS_DAMPING_THRESHOLD,
            },
            gravity: 9.81,
            guard: GuardLimits::default(),
        }
    }
}

/// An invalid parameter: its name (the FMI variable name), its value and the allowed range.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterError {
    /// FMI variable name, e.g. `fill.height`.
    pub name: &'static str,
    /// The rejected value.
    pub value: f64,
    /// The allowed range in words, e.g. `0 < fill.height < 2.8 (= 2 tank.radius) [m]`.
    pub allowed: String,
}

impl fmt::Display for ParameterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {} is not allowed: {}", self.name, self.value, self.allowed)
    }
}

impl std::error::Error for ParameterError {}

fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    allowed: impl Into<String>,
) -> Result<(), ParameterError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(ParameterError { name, value, allowed: allowed.into() })
    }
}

fn check_count(name: &'static str, value: usize) -> Result<(), ParameterError> {
    check(
        name,
        value as f64,
        (1..=MAX_ELEMENTS_PER_DIRECTION).contains(&value),
        format!("an integer 1 ≤ {name} ≤ {MAX_ELEMENTS_PER_DIRECTION}"),
    )
}

impl SimulationConfig {
    /// Checks every parameter against its allowed range; the first violation is returned.
    /// Viscous damping ratio of the fundamental transverse sloshing mode of a bulk (resolved,
    /// boundary-layer-free) flow, ζ = 2νk²/ω (the decay rate 2νk² of a linear gravity wave,
    /// Lamb, Hydrodynamics §348), with k = π/(2R), ω² = g k tanh(k h) and ν = μ/ρ: the
    /// measure the viscous-stress threshold is applied to.
    pub fn viscous_damping_estimate(&self) -> f64 {
        let k = std::f64::consts::PI / (2.0 * self.tank.radius);
        let omega = (self.gravity.max(1e-9) * k * (k * self.fill_height).tanh()).sqrt();
        let nu = self.liquid.viscosity / self.liquid.density;
        2.0 * nu * k * k / omega.max(1e-12)
    }

    pub fn validate(&self) -> Result<(), ParameterError> {
        let r = self.tank.radius;
        check("tank.radius", r, r > 0.0, "tank.radius > 0 [m]")?;
        let l = self.tank.cylinder_length;
        check("tank.length", l, l >= 0.0, "tank.length ≥ 0 [m]")?;
        let a = self.tank.head_depth;
        check("tank.headDepth", a, a >= 0.0, "tank.headDepth ≥ 0 [m] (0 = flat ends)")?;
        check(
            "tank.length",
            l,
            l > 0.0 || a > 0.0,
            "tank.length > 0 when tank.headDepth = 0 (the tank needs a volume) [m]",
        )?;
        let h = self.fill_height;
        check(
            "fill.height",
            h,
            h > 0.0 && h < 2.0 * r,
            format!("0 < fill.height < {} (= 2 tank.radius) [m]", 2.0 * r),
        )?;
        let q = &self.liquid;
        check("liquid.density", q.density, q.density > 0.0, "liquid.density > 0 [kg/m3]")?;
        check("liquid.viscosity", q.viscosity, q.viscosity >= 0.0, "liquid.viscosity ≥ 0 [Pa.s]")?;
        check(
            "liquid.bulkModulus",
            q.bulk_modulus,
            q.bulk_modulus > 0.0,
            "liquid.bulkModulus > 0 [Pa]",
        )?;
        check(
            "liquid.shearStabilization",
            q.shear_stabilization,
            q.shear_stabilization >= 0.0,
            "liquid.shearStabilization ≥ 0 [Pa]",
        )?;
        check(
            "liquid.dilatationModulus",
            q.dilatation_modulus,
            q.dilatation_modulus >= 0.0,
            "liquid.dilatationModulus ≥ 0 [Pa]",
        )?;
        check(
            "liquid.bulkViscosity",
            q.bulk_viscosity,
            q.bulk_viscosity >= 0.0,
            "liquid.bulkViscosity ≥ 0 [Pa.s]",
        )?;
        let c = &self.contact;
        check(
            "contact.stiffness",
            c.stiffness,
            c.stiffness > 0.0,
            "contact.stiffness > 0 [Pa/m1.5]",
        )?;
        check("contact.damping", c.damping, c.damping >= 0.0, "contact.damping ≥ 0 [Pa.s2/m2]")?;
        check(
            "contact.huntCrossley",
            c.hunt_crossley,
            c.hunt_crossley >= 0.0,
            "contact.huntCrossley ≥ 0 [s/m]",
        )?;
        check("contact.friction", c.friction, c.friction >= 0.0, "contact.friction ≥ 0 [1]")?;
        check(
            "contact.frictionSlipSpeed",
            c.friction_slip_speed,
            c.friction_slip_speed > 0.0,
            "contact.frictionSlipSpeed > 0 [m/s]",
        )?;
        check(
            "contact.pointsPerEdge",
            c.points_per_edge as f64,
            (1..=8).contains(&c.points_per_edge),
            "an integer 1 ≤ contact.pointsPerEdge ≤ 8",
        )?;
        self.guard.validate()?;
        check_count("mesh.nx", self.mesh.nx)?;
        check_count("mesh.ny", self.mesh.ny)?;
        check_count("mesh.nz", self.mesh.nz)?;
        let total = self.mesh.nx * self.mesh.ny * self.mesh.nz;
        check(
            "mesh.nx",
            self.mesh.nx as f64,
            total <= MAX_ELEMENTS_TOTAL,
            format!("mesh.nx · mesh.ny · mesh.nz ≤ {MAX_ELEMENTS_TOTAL} (is {total})"),
        )?;
        let s = &self.solver;
        check(
            "solver.maxStep",
            s.max_step,
            (1e-6..=1.0).contains(&s.max_step),
            "1e-6 ≤ solver.maxStep ≤ 1 [s] (a smaller step would take millions of internal steps per communication step)",
        )?;
        check(
            "solver.quadrature",
            s.quadrature as f64,
            (2..=4).contains(&s.quadrature),
            "an integer 2 ≤ solver.quadrature ≤ 4 (Gauss points per direction)",
        )?;
        check(
            "solver.rhoInfinity",
            s.rho_infinity,
            (0.0..=1.0).contains(&s.rho_infinity),
            "0 ≤ solver.rhoInfinity ≤ 1",
        )?;
        check(
            "solver.newtonTolerance",
            s.newton_tolerance,
            s.newton_tolerance > 0.0 && s.newton_tolerance < 1.0,
            "0 < solver.newtonTolerance < 1",
        )?;
        check(
            "solver.explicitSafety",
            s.explicit_safety,
            s.explicit_safety > 0.0 && s.explicit_safety <= 1.0,
            "0 < solver.explicitSafety ≤ 1",
        )?;
        check(
            "solver.viscousThreshold",
            s.viscous_threshold,
            s.viscous_threshold >= 0.0 && s.viscous_threshold.is_finite(),
            "solver.viscousThreshold ≥ 0 (finite)",
        )?;
        check("gravity", self.gravity, self.gravity >= 0.0, "gravity ≥ 0 [m/s2]")?;
        Ok(())
    }
}
