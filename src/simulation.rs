//! The simulation: owns the state of the liquid, advances it to any time, and reports the
//! outputs.
//!
//! - `new` validates the configuration, meshes the liquid, finds its hydrostatic equilibrium
//!   relative to the tank at the initial pose, and starts it moving rigidly with the tank's
//!   initial velocity (a car running at 30 m/s starts with its liquid at 30 m/s);
//! - `set_input` records the master's tank input at the current communication point;
//! - `advance_to(t)` has the configured integrator ([`crate::integrator`]) step the liquid
//!   exactly to t along the reconstructed tank path ([`crate::tank::motion`]); it is
//!   transactional: on failure the state of the call's start is kept and an error says why
//!   (the NaN guard: non-finite state is caught after every internal step);
//! - `state`/`set_state` save and restore everything needed for a bit-identical continuation.

use crate::config::{
    IntegratorKind, MeshParameters, ParameterError, SimulationConfig, VolumetricRule,
};
use crate::consistency::{self, RateMismatch};
use crate::integrator::explicit::{self, MAX_SUBSTEPS};
use crate::integrator::implicit::{self, JacobianAnchor};
use crate::integrator::liquid::TankLiquid;
use crate::integrator::{Failure, Profile, State, StepFailure, StepReport};
use crate::model::{column3, set_column3, ForceEvaluation, Model};
use crate::output::surface::{SurfaceSampler, SURFACE_POINTS_PER_EDGE};
use crate::rest_state;
use crate::sizing::{self, Estimate, MEMORY_LIMIT_BYTES};
use crate::tank::motion::{
    rotation_from_angles, MotionSegment, MotionTracker, TankInput, TankKinematics, POSE_CHANNELS,
};
use crate::validity::{self, Monitor, Severity, Violation};
use nalgebra::{DMatrix, Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Everything a user reads after an advance.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Outputs {
    /// Simulation time \[s\].
    pub time: f64,
    /// Force of the liquid on the tank, world frame \[N\].
    pub force_world: [f64; 3],
    /// Moment of the liquid's force on the tank about the tank origin, world frame [N·m].
    pub moment_world: [f64; 3],
    /// The force of the liquid on the tank averaged over the last advance, world frame \[N\]:
    /// its impulse divided by the span, from the liquid's momentum balance
    /// m g − (P_end − P_start)/Δt (P = ∫ρṙ dV0, exact for the discrete model). A master that
    /// feeds this back conserves the momentum of tank + liquid exactly, whatever happens inside
    /// the step (impacts, contact chatter); `force_world` is the instantaneous value at the end.
    /// Equal to `force_world` before the first advance.
    pub force_mean_world: [f64; 3],
    /// Liquid centroid, world frame \[m\].
    pub centroid_world: [f64; 3],
    /// The same force in the tank frame \[N\].
    pub force_tank: [f64; 3],
    /// The same moment in the tank frame [N·m].
    pub moment_tank: [f64; 3],
    /// Liquid centroid in the tank frame \[m\].
    pub centroid_tank: [f64; 3],
    /// Liquid mass ∫ρ dV0 \[kg\].
    pub mass: f64,
    /// Current liquid volume ∫J dV0 \[m³\].
    pub volume: f64,
    /// Relative volume error V/V0 − 1 \[1\].
    pub volume_error: f64,
    /// Kinetic energy ½ėᵀMė \[J\].
    pub kinetic_energy: f64,
    /// Potential energy: gravity (relative to z = 0 of the world), penalty and contact \[J\].
    pub potential_energy: f64,
    /// Smallest J over the quadrature points \[1\].
    pub min_jacobian: f64,
    /// Largest penetration of the liquid boundary into the wall, over the whole surface
    /// sampled densely and the contact points ([`crate::output::surface`]) \[m\].
    pub max_penetration: f64,
    /// Largest penetration at the contact sample points alone (what the contact law sees; the
    /// explicit integrator's stiffening measure) \[m\].
    #[serde(default)]
    pub contact_penetration: f64,
    /// Largest speed of a node relative to the tank's rigid motion [m/s].
    pub max_relative_speed: f64,
    /// Internal steps taken since the start.
    pub steps: u64,
    /// Newton iterations since the start (implicit integrator and static solve).
    pub newton_iterations: u64,
    /// Factorizations of the implicit iteration matrix since the start.
    #[serde(default)]
    pub factorizations: u64,
    /// The internal step of the last advance \[s\].
    pub last_step_size: f64,
}

/// A warning of an advance: the answer is doubtful, or the inputs contradict each other. The
/// shell around the core (the FMI layer) words it with its own names for the variables;
/// `Display` uses the core's.
#[derive(Clone, Debug, PartialEq)]
pub enum Advisory {
    /// A quantity between its soft and its hard validity limit ([`crate::validity`]).
    Doubtful(Violation),
    /// Pose samples contradicting a given rate ([`crate::consistency`]).
    Inputs(RateMismatch),
    /// A communication step long against the first sloshing period \[s\].
    LongStep { step: f64, period: f64, largest_safe: f64 },
}

impl fmt::Display for Advisory {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Advisory::Doubtful(v) => write!(f, "{v}"),
            Advisory::Inputs(m) => {
                let (pose, rate) = (format!("pose[{}]", m.channel), format!("rate[{}]", m.channel));
                f.write_str(&m.describe(&pose, &rate, "leave the velocities out of TankInput"))
            }
            Advisory::LongStep { step, period, largest_safe } => write!(
                f,
                "the communication step {step} s is long against the first sloshing period {period:.3} s (the inputs are extrapolated over the whole step): steps up to {largest_safe:.3} s keep the documented accuracy (README, Safe communication steps)"
            ),
        }
    }
}

/// Why the simulation refused or failed.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// A parameter outside its allowed range.
    Parameter(ParameterError),
    /// The model could not be built (a degenerate element).
    Model(String),
    /// A non-finite input value.
    Input { name: &'static str, value: f64 },
    /// advance_to(t) with t not after the current time.
    TimeNotAhead { now: f64, requested: f64 },
    /// The state became non-finite inside a step; the state of the last communication point
    /// is kept.
    NonFinite { time: f64 },
    /// Newton did not converge at the smallest allowed step.
    NewtonFailed { time: f64, iterations: usize, residual: f64 },
    /// The explicit integrator's stable step would need more internal steps than allowed.
    TooManySteps { time: f64, steps: usize },
    /// The static equilibrium solve before t = 0 did not converge.
    StaticSolveFailed { iterations: usize, residual: f64 },
    /// The static solve ended at a state beyond a hard validity limit ([`crate::validity`]):
    /// no liquid at rest, but a mesh settled into modes its volumetric rule leaves without
    /// stiffness (`rule`).
    InvalidRestState { violation: Violation, rule: VolumetricRule },
    /// A restored state does not fit this simulation's mesh or configuration.
    StateMismatch(String),
    /// The step produced a state beyond a hard validity limit ([`crate::validity`]); the state
    /// of the step's start is kept.
    Invalid(Violation),
    /// The mesh's Newton matrices would exceed [`crate::sizing::MEMORY_LIMIT_BYTES`].
    MeshTooLarge { estimate: Estimate, fits: MeshParameters },
    /// The allocation of the mesh's Newton matrices failed.
    OutOfMemory { bytes: u64 },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Parameter(e) => write!(f, "{e}"),
            SimError::Model(why) => write!(f, "cannot mesh the liquid: {why}"),
            SimError::Input { name, value } => write!(f, "input {name} = {value} is not finite"),
            SimError::TimeNotAhead { now, requested } => {
                write!(f, "cannot advance from t = {now} s to t = {requested} s: the target must lie ahead")
            }
            SimError::NonFinite { time } => {
                write!(f, "the liquid state became non-finite near t = {time} s; the last good state is kept")
            }
            SimError::NewtonFailed { time, iterations, residual } => write!(
                f,
                "Newton iteration failed at t = {time} s after {iterations} iterations (residual {residual:e}) at the smallest step; the last good state is kept"
            ),
            SimError::TooManySteps { time, steps } => write!(
                f,
                "the step from t = {time} s would need {steps} internal explicit steps (more than {MAX_SUBSTEPS}): the stable step is degenerate; the last good state is kept"
            ),
            SimError::StaticSolveFailed { iterations, residual } => write!(
                f,
                "the hydrostatic equilibrium solve did not converge in {iterations} iterations (residual {residual:e})"
            ),
            SimError::InvalidRestState { violation, rule } => {
                f.write_str(&rest_state_message(&violation.describe_value(violation.quantity.label()), *rule))
            }
            SimError::StateMismatch(why) => write!(f, "state does not fit this simulation: {why}"),
            SimError::Invalid(v) => write!(f, "{v}; the last good state is kept"),
            SimError::MeshTooLarge { estimate, fits } => write!(
                f,
                "the mesh needs {estimate}, more than the limit of {:.3} GB: the largest mesh near it that fits is mesh.nx = {}, mesh.ny = {}, mesh.nz = {}",
                MEMORY_LIMIT_BYTES as f64 / 1e9,
                fits.nx,
                fits.ny,
                fits.nz
            ),
            SimError::OutOfMemory { bytes } => write!(
                f,
                "could not allocate the {:.3} GB of the mesh's Newton matrices: choose a coarser mesh",
                *bytes as f64 / 1e9
            ),
        }
    }
}

impl std::error::Error for SimError {}

/// The message of [`SimError::InvalidRestState`], the violated quantity worded as `what`
/// (e.g. "min_jacobian = -14.4852 is at or below its hard limit 0.5").
pub fn rest_state_message(what: &str, rule: VolumetricRule) -> String {
    let hint = match rule {
        VolumetricRule::Full => {
            "the mesh or the penalties cannot hold the liquid at rest: try a finer mesh or the default liquid and contact parameters".to_string()
        }
        VolumetricRule::Reduced | VolumetricRule::MeanDilatation => format!(
            "solver.volumetricRule = {} evaluates J - 1 at fewer points than the element has modes, and the liquid settles into the modes those points do not see (its elements fold): use solver.volumetricRule = 1 (every quadrature point, the default)",
            rule.code()
        ),
    };
    format!("the hydrostatic state is not a liquid at rest: {what}; {hint}")
}

impl From<ParameterError> for SimError {
    fn from(e: ParameterError) -> Self {
        SimError::Parameter(e)
    }
}

/// The complete dynamic state of a simulation (serializable; holds no pointers). Restoring it
/// into a simulation built from the same configuration continues bit-identically.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimulationState {
    pub time: f64,
    pub positions: Vec<f64>,
    pub velocities: Vec<f64>,
    pub accelerations: Vec<f64>,
    /// Q at the current state (generalized-α needs Qₙ).
    pub forces: Vec<f64>,
    pub tracker: MotionTracker,
    pub outputs: Outputs,
    pub integrator: IntegratorMemory,
}

/// The integrator's part of a saved state: the totals since the start and the memory of the
/// configured method (the other method's part stays at its default).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct IntegratorMemory {
    /// Internal steps taken.
    pub steps: u64,
    /// Newton iterations taken (implicit steps and the static solve).
    pub newton_iterations: u64,
    /// Factorizations of the implicit iteration matrix.
    pub factorizations: u64,
    /// The explicit scheme's stable step.
    pub explicit: explicit::Memory,
    /// Where the implicit scheme's current iteration matrix was formed.
    pub jacobian_anchor: Option<SavedJacobianAnchor>,
}

/// [`JacobianAnchor`] as plain numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedJacobianAnchor {
    pub h: f64,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    /// Tank position, velocity, rotation (column-major), angular velocity.
    pub tank: Vec<f64>,
}

impl SavedJacobianAnchor {
    fn new(anchor: &JacobianAnchor<TankKinematics>) -> Self {
        let tank = &anchor.drive;
        let mut t = Vec::with_capacity(18);
        t.extend_from_slice(tank.position.as_slice());
        t.extend_from_slice(tank.velocity.as_slice());
        t.extend_from_slice(tank.rotation.as_slice());
        t.extend_from_slice(tank.angular_velocity.as_slice());
        SavedJacobianAnchor {
            h: anchor.h,
            x: anchor.x.as_slice().to_vec(),
            v: anchor.v.as_slice().to_vec(),
            tank: t,
        }
    }

    /// The anchor of a 3×n state; the lengths are checked by [`Simulation::set_state`].
    fn anchor(&self, n: usize) -> JacobianAnchor<TankKinematics> {
        let t = &self.tank;
        JacobianAnchor {
            h: self.h,
            x: DMatrix::from_column_slice(3, n, &self.x),
            v: DMatrix::from_column_slice(3, n, &self.v),
            drive: TankKinematics {
                position: Vector3::from_column_slice(&t[0..3]),
                velocity: Vector3::from_column_slice(&t[3..6]),
                rotation: Matrix3::from_column_slice(&t[6..15]),
                angular_velocity: Vector3::from_column_slice(&t[15..18]),
            },
        }
    }
}

/// Adaptive steps at rest: the liquid has settled when its nodes move slower than this
/// relative to the tank [m/s]; with the tank standing still the implicit step may then grow
/// (`integrator::implicit::REST_STEP_FACTOR`).
const SETTLED_SPEED: f64 = 1e-3;
/// Relative time tolerance: a requested time this close to the current one is "now".
const TIME_TOLERANCE: f64 = 1e-12;

/// The configured integrator with its memory.
// One per simulation, so the size of the larger variant does not matter.
#[allow(clippy::large_enum_variant)]
enum Method {
    Explicit(explicit::Memory),
    Implicit(implicit::Memory<TankKinematics>),
}

/// A running simulation of the liquid in one tank.
pub struct Simulation {
    config: SimulationConfig,
    model: Model,
    /// The liquid boundary sampled for `contact.maxPenetration`.
    surface: SurfaceSampler,
    state: State,
    tracker: MotionTracker,
    /// Steps, Newton iterations and factorizations since the start.
    totals: StepReport,
    method: Method,
    outputs: Outputs,
    profile: Profile,
    /// The open soft-limit episodes (not part of the saved state: a restore reopens them).
    monitor: Monitor,
    /// Warnings of the last advance (soft limits crossed, inconsistent inputs).
    warnings: Vec<Advisory>,
    /// Input-consistency warnings already given, per pose channel (each warns once).
    first_motion_warned: [bool; POSE_CHANNELS],
    rates_warned: [bool; POSE_CHANNELS],
    first_motion_checked: bool,
    step_warned: bool,
}

impl Simulation {
    /// Validates the configuration, meshes the liquid, finds the hydrostatic equilibrium
    /// relative to the tank at its initial pose, and starts the liquid moving rigidly with
    /// the tank's initial velocity, at `start_time`.
    pub fn new(
        config: SimulationConfig,
        start_time: f64,
        initial: &TankInput,
    ) -> Result<Self, SimError> {
        config.validate()?;
        if let Some((name, value)) = initial.first_non_finite() {
            return Err(SimError::Input { name, value });
        }
        let estimate = sizing::estimate(&config.mesh);
        if !sizing::fits(&config.mesh) {
            return Err(SimError::MeshTooLarge {
                estimate,
                fits: sizing::largest_fitting(&config.mesh),
            });
        }
        sizing::reserve(&estimate).map_err(|bytes| SimError::OutOfMemory { bytes })?;
        let model = Model::new(&config).map_err(|e| SimError::Model(e.0))?;
        let tracker = MotionTracker::new(start_time, initial);
        let moving = tracker.current();
        let at_rest = TankKinematics {
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            ..moving.clone()
        };
        // The liquid at rest in a rolled tank is the unrolled one turned back about the axis
        // (the section is circular): world = R + R_z(yaw) R_y(pitch) X_tank, solved at R = 0
        // and moved to R (`rest_state`).
        let level = rotation_from_angles(&[0.0, initial.angles[1], initial.angles[2]]);
        let start = place(&model.reference_state(), &level, &Vector3::zeros());
        let (mut x, iterations) =
            rest_state::rest_state(&config, &model, &at_rest, &initial.angles, start)?;
        for a in (0..x.ncols()).step_by(4) {
            let r = column3(&x, a) + at_rest.position;
            set_column3(&mut x, a, &r);
        }
        let v = rigid_velocity(&x, &moving);
        let eval = model.forces(&x, &v, &moving);
        let a = model.accelerations(&eval.total);
        let state = State { time: start_time, x, v, a, q: eval.total.clone() };
        let method = match config.solver.method {
            IntegratorKind::Explicit => Method::Explicit(explicit::Memory::default()),
            IntegratorKind::Implicit => Method::Implicit(implicit::Memory::default()),
        };
        let surface = SurfaceSampler::new(&model, SURFACE_POINTS_PER_EDGE);
        let mut sim = Simulation {
            config,
            model,
            surface,
            state,
            tracker,
            totals: StepReport { newton_iterations: iterations as u64, ..Default::default() },
            method,
            outputs: Outputs::default(),
            profile: Profile::default(),
            monitor: Monitor::default(),
            warnings: Vec::new(),
            first_motion_warned: [false; POSE_CHANNELS],
            rates_warned: [false; POSE_CHANNELS],
            first_motion_checked: false,
            step_warned: false,
        };
        sim.update_outputs(&eval, &moving, 0.0, eval.force_on_tank);
        let found = validity::check(&sim.outputs, &sim.config.guard, sim.config.tank.radius);
        if let Some(hard) = found.into_iter().find(|v| v.severity == Severity::Hard) {
            let rule = sim.config.solver.volumetric_rule;
            return Err(SimError::InvalidRestState { violation: hard, rule });
        }
        Ok(sim)
    }

    /// The configuration.
    pub fn config(&self) -> &SimulationConfig {
        &self.config
    }

    /// The assembled model (mesh, elements, contact samples).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Current time \[s\].
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Current coordinates (3×n, see `model`) and velocities.
    pub fn coordinates(&self) -> (&DMatrix<f64>, &DMatrix<f64>) {
        (&self.state.x, &self.state.v)
    }

    /// The tank's kinematics at the current time.
    pub fn tank(&self) -> TankKinematics {
        self.tracker.current()
    }

    /// Where the wall time of the advances went (not part of the state).
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// Sets the tank input at the current time (a communication point).
    pub fn set_input(&mut self, input: &TankInput) -> Result<(), SimError> {
        if let Some((name, value)) = input.first_non_finite() {
            return Err(SimError::Input { name, value });
        }
        self.check_input(input);
        self.tracker.record(self.state.time, input);
        Ok(())
    }

    /// Warns when the new sample contradicts the initial velocity (first motion) or its own
    /// velocity inputs ([`crate::consistency`]).
    fn check_input(&mut self, input: &TankInput) {
        let Some((t0, q0, rates0)) = self.tracker.last_sample() else { return };
        let dt = self.state.time - t0;
        if !(dt > TIME_TOLERANCE * t0.abs().max(1.0)) {
            return;
        }
        let q1 = input.pose();
        let found = if !self.first_motion_checked {
            self.first_motion_checked = true;
            consistency::check_rates(dt, &q0, &q1, &rates0, true, &mut self.first_motion_warned)
        } else if input.velocity.is_some() {
            let rates1 = input.pose_rates();
            let mut mean = [None; POSE_CHANNELS];
            for c in 0..POSE_CHANNELS {
                if let (Some(a), Some(b)) = (rates0[c], rates1[c]) {
                    mean[c] = Some(0.5 * (a + b));
                }
            }
            consistency::check_rates(dt, &q0, &q1, &mean, false, &mut self.rates_warned)
        } else {
            Vec::new()
        };
        self.warnings.extend(found.into_iter().map(Advisory::Inputs));
    }

    /// The outputs at the current time.
    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }

    /// The warnings of the last `set_input` and `advance_to`: a soft validity limit crossed
    /// (once per episode) or inputs that contradict each other. Taking them clears them.
    pub fn take_warnings(&mut self) -> Vec<Advisory> {
        std::mem::take(&mut self.warnings)
    }

    /// Advances to exactly t (t > time), sub-stepping internally. Transactional: on error the
    /// state of the call's start is kept.
    pub fn advance_to(&mut self, t: f64) -> Result<(), SimError> {
        let span = t - self.state.time;
        if !(span > TIME_TOLERANCE * self.state.time.abs().max(1.0)) {
            return Err(SimError::TimeNotAhead { now: self.state.time, requested: t });
        }
        let saved = (self.state.clone(), self.integrator_memory());
        let kept = (self.tracker.clone(), self.outputs.clone());
        let safe = consistency::largest_safe_step(&self.config);
        if span > safe * (1.0 + 1e-9) && !self.step_warned {
            self.step_warned = true;
            self.warnings.push(Advisory::LongStep {
                step: span,
                period: consistency::first_sloshing_period(&self.config),
                largest_safe: safe,
            });
        }
        let momentum_start = self.model.momentum(&self.state.v);
        let t_start = self.state.time;
        let segment = self.tracker.segment_to(t);
        match self.integrate(&segment, t) {
            Ok((report, eval)) => {
                self.totals.steps += report.steps;
                self.totals.newton_iterations += report.newton_iterations;
                self.totals.factorizations += report.factorizations;
                self.tracker.finish_segment(&segment);
                let tank = segment.kinematics_at(t);
                let mean = self.model.total_mass * self.model.gravity
                    - (self.model.momentum(&self.state.v) - momentum_start) / (t - t_start);
                self.update_outputs(&eval, &tank, report.last_step, mean);
                let found =
                    validity::check(&self.outputs, &self.config.guard, self.config.tank.radius);
                if let Some(hard) = found.iter().find(|v| v.severity == Severity::Hard) {
                    let hard = hard.clone();
                    self.state = saved.0;
                    self.restore_integrator_memory(&saved.1);
                    (self.tracker, self.outputs) = kept;
                    return Err(SimError::Invalid(hard));
                }
                let fresh = self.monitor.new_episodes(&found);
                self.warnings.extend(fresh.into_iter().map(Advisory::Doubtful));
                Ok(())
            }
            Err(Failure { reason, .. }) => {
                self.state = saved.0;
                self.restore_integrator_memory(&saved.1);
                Err(match reason {
                    StepFailure::NonFinite { time } => SimError::NonFinite { time },
                    StepFailure::NewtonFailed { time, iterations, residual } => {
                        SimError::NewtonFailed { time, iterations, residual }
                    }
                    StepFailure::TooManySteps { time, steps } => {
                        SimError::TooManySteps { time, steps }
                    }
                    StepFailure::OutOfMemory { bytes, .. } => SimError::OutOfMemory { bytes },
                })
            }
        }
    }

    /// Runs the configured integrator along `segment` to t.
    fn integrate(
        &mut self,
        segment: &MotionSegment,
        t: f64,
    ) -> Result<(StepReport, ForceEvaluation), Failure> {
        let mut liquid = TankLiquid {
            model: &self.model,
            segment,
            // depends only on the saved state, so a restored run makes the same choice
            settled: self.totals.steps > 0 && self.outputs.max_relative_speed < SETTLED_SPEED,
            penetration: self.outputs.contact_penetration,
            profile: &mut self.profile,
        };
        let solver = &self.config.solver;
        match &mut self.method {
            Method::Explicit(memory) => {
                explicit::advance(&mut liquid, &mut self.state, memory, solver, t)
            }
            Method::Implicit(memory) => {
                implicit::advance(&mut liquid, &mut self.state, memory, solver, t)
            }
        }
    }

    /// Fills the outputs; `force_mean` is the step's mean force on the tank (before any step:
    /// the instantaneous one).
    fn update_outputs(
        &mut self,
        eval: &ForceEvaluation,
        tank: &TankKinematics,
        h: f64,
        force_mean: Vector3<f64>,
    ) {
        let (x, v) = (&self.state.x, &self.state.v);
        let at: Matrix3<f64> = tank.rotation.transpose();
        let centroid = self.model.centroid(x);
        let ke = self.model.kinetic_energy(v);
        let gravity_pe = -self.model.total_mass * self.model.gravity.dot(&centroid);
        let rigid = rigid_velocity(x, tank);
        let mut max_rel: f64 = 0.0;
        for k in 0..self.model.mesh.node_count() {
            max_rel = max_rel.max((column3(v, 4 * k) - column3(&rigid, 4 * k)).norm());
        }
        let arr = |v: Vector3<f64>| [v.x, v.y, v.z];
        self.outputs = Outputs {
            time: self.state.time,
            force_world: arr(eval.force_on_tank),
            moment_world: arr(eval.moment_on_tank),
            force_mean_world: arr(force_mean),
            centroid_world: arr(centroid),
            force_tank: arr(at * eval.force_on_tank),
            moment_tank: arr(at * eval.moment_on_tank),
            centroid_tank: arr(at * (centroid - tank.position)),
            mass: self.model.total_mass,
            volume: eval.volume,
            volume_error: eval.volume / self.model.reference_volume - 1.0,
            kinetic_energy: ke,
            potential_energy: gravity_pe + eval.penalty_energy + eval.contact_energy,
            min_jacobian: eval.min_jacobian,
            max_penetration: self.surface.max_penetration(
                &self.model,
                x,
                tank,
                eval.max_penetration,
            ),
            contact_penetration: eval.max_penetration,
            max_relative_speed: max_rel,
            steps: self.totals.steps,
            newton_iterations: self.totals.newton_iterations,
            factorizations: self.totals.factorizations,
            last_step_size: h,
        };
    }

    /// The integrator's part of the saved state.
    fn integrator_memory(&self) -> IntegratorMemory {
        let (explicit, jacobian_anchor) = match &self.method {
            Method::Explicit(memory) => (memory.clone(), None),
            Method::Implicit(memory) => {
                (explicit::Memory::default(), memory.anchor().map(SavedJacobianAnchor::new))
            }
        };
        IntegratorMemory {
            steps: self.totals.steps,
            newton_iterations: self.totals.newton_iterations,
            factorizations: self.totals.factorizations,
            explicit,
            jacobian_anchor,
        }
    }

    /// Restores the integrator's part of a saved state (its shape already checked).
    fn restore_integrator_memory(&mut self, saved: &IntegratorMemory) {
        self.totals = StepReport {
            steps: saved.steps,
            newton_iterations: saved.newton_iterations,
            factorizations: saved.factorizations,
            ..Default::default()
        };
        let n = self.model.scalar_dofs();
        match &mut self.method {
            Method::Explicit(memory) => *memory = saved.explicit.clone(),
            Method::Implicit(memory) => {
                memory.restore(saved.jacobian_anchor.as_ref().map(|a| a.anchor(n)))
            }
        }
    }

    /// A copy of the dynamic state.
    pub fn state(&self) -> SimulationState {
        SimulationState {
            time: self.state.time,
            positions: self.state.x.as_slice().to_vec(),
            velocities: self.state.v.as_slice().to_vec(),
            accelerations: self.state.a.as_slice().to_vec(),
            forces: self.state.q.as_slice().to_vec(),
            tracker: self.tracker.clone(),
            outputs: self.outputs.clone(),
            integrator: self.integrator_memory(),
        }
    }

    /// Restores a state taken from a simulation of the same configuration.
    pub fn set_state(&mut self, state: &SimulationState) -> Result<(), SimError> {
        let len = 3 * self.model.scalar_dofs();
        for (name, v) in [
            ("positions", &state.positions),
            ("velocities", &state.velocities),
            ("accelerations", &state.accelerations),
            ("forces", &state.forces),
        ] {
            if v.len() != len {
                return Err(SimError::StateMismatch(format!(
                    "{name} has {} numbers, the mesh needs {len}",
                    v.len()
                )));
            }
            if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
                return Err(SimError::StateMismatch(format!(
                    "{name} holds the non-finite value {bad}"
                )));
            }
        }
        if let Some(anchor) = &state.integrator.jacobian_anchor {
            for (name, v, expected) in
                [("x", &anchor.x, len), ("v", &anchor.v, len), ("tank", &anchor.tank, 18)]
            {
                if v.len() != expected {
                    return Err(SimError::StateMismatch(format!(
                        "the Jacobian anchor's {name} has {} numbers, {expected} expected",
                        v.len()
                    )));
                }
            }
        }
        if !state.time.is_finite() {
            return Err(SimError::StateMismatch(format!("time {} is not finite", state.time)));
        }
        let n = self.model.scalar_dofs();
        let matrix = |v: &[f64]| DMatrix::from_column_slice(3, n, v);
        self.state = State {
            time: state.time,
            x: matrix(&state.positions),
            v: matrix(&state.velocities),
            a: matrix(&state.accelerations),
            q: matrix(&state.forces),
        };
        self.tracker = state.tracker.clone();
        self.outputs = state.outputs.clone();
        self.restore_integrator_memory(&state.integrator);
        Ok(())
    }
}

/// X_world = R + A X for positions, A X for gradients.
fn place(reference: &DMatrix<f64>, rotation: &Matrix3<f64>, origin: &Vector3<f64>) -> DMatrix<f64> {
    let mut x = reference.clone();
    for a in 0..x.ncols() {
        let mut p = rotation * column3(reference, a);
        if a % 4 == 0 {
            p += origin;
        }
        set_column3(&mut x, a, &p);
    }
    x
}

/// Velocities of the rigid motion of the tank: ṙ = V + ω × (r − R), ṙ_X = ω × r_X.
fn rigid_velocity(x: &DMatrix<f64>, tank: &TankKinematics) -> DMatrix<f64> {
    let mut v = DMatrix::zeros(3, x.ncols());
    for a in 0..x.ncols() {
        let col = column3(x, a);
        let w = if a % 4 == 0 {
            tank.velocity + tank.angular_velocity.cross(&(col - tank.position))
        } else {
            tank.angular_velocity.cross(&col)
        };
        set_column3(&mut v, a, &w);
    }
    v
}
