//! The simulation: owns the state of the liquid, advances it to any time, and reports the
//! outputs.
//!
//! - `new` validates the configuration, meshes the liquid, finds its hydrostatic equilibrium
//!   relative to the tank at the initial pose, and starts it moving rigidly with the tank's
//!   initial velocity (a car running at 30 m/s starts with its liquid at 30 m/s);
//! - `set_input` records the master's tank input at the current communication point;
//! - `advance_to(t)` integrates exactly to t along the reconstructed tank path
//!   ([`crate::tank::motion`]), sub-stepping internally; it is transactional: on failure the
//!   state of the call's start is kept and an error says why (the NaN guard: non-finite state
//!   is caught after every internal step);
//! - `state`/`set_state` save and restore everything needed for a bit-identical continuation.

use crate::config::{IntegratorKind, ParameterError, SimulationConfig};
use crate::integrator::implicit::{GeneralizedAlpha, JacobianCache};
use crate::integrator::statics::hydrostatic_equilibrium;
use crate::integrator::{explicit, implicit, IntegratorMemory, StepFailure};
use crate::model::{column3, set_column3, ForceEvaluation, Model};
use crate::tank::motion::{rotation_from_angles, MotionTracker, TankInput, TankKinematics};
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
    /// Largest contact penetration \[m\].
    pub max_penetration: f64,
    /// Largest speed of a node relative to the tank's rigid motion [m/s].
    pub max_relative_speed: f64,
    /// Internal steps taken since the start.
    pub steps: u64,
    /// Newton iterations since the start (implicit integrator and static solve).
    pub newton_iterations: u64,
    /// The internal step of the last advance \[s\].
    pub last_step_size: f64,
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
    /// A restored state does not fit this simulation's mesh or configuration.
    StateMismatch(String),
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
            SimError::StateMismatch(why) => write!(f, "state does not fit this simulation: {why}"),
        }
    }
}

impl std::error::Error for SimError {}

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

/// Smallest implicit step, as a fraction of `solver.maxStep`, before Newton failure is final.
const MIN_STEP_FRACTION: f64 = 1.0 / 256.0;
/// Most internal steps one advance may take (explicit integrator) before it gives up.
const MAX_SUBSTEPS: usize = 2_000_000;
/// Adaptive steps at rest: while the tank stands still and the liquid has settled (nodes
/// slower than `SETTLED_SPEED` relative to the tank), the implicit step may grow to
/// `REST_STEP_FACTOR` × `solver.maxStep` (it never exceeds the communication step). Settled
/// sloshing of < 1 mm/s has an amplitude below 1 mm, where the larger step's period error
/// (≈ (ωh)²/12 ≈ 0.7 % at h = 0.1 s) and numerical damping do not matter; the penalty and
/// contact modes are damped by the implicit integrator at any step.
const REST_STEP_FACTOR: f64 = 10.0;
/// Largest relative node speed [m/s] of a settled liquid (see `REST_STEP_FACTOR`).
const SETTLED_SPEED: f64 = 1e-3;
/// Relative time tolerance: a requested time this close to the current one is "now".
const TIME_TOLERANCE: f64 = 1e-12;

/// A running simulation of the liquid in one tank.
pub struct Simulation {
    config: SimulationConfig,
    model: Model,
    time: f64,
    x: DMatrix<f64>,
    v: DMatrix<f64>,
    a: DMatrix<f64>,
    q: DMatrix<f64>,
    tracker: MotionTracker,
    memory: IntegratorMemory,
    outputs: Outputs,
    cache: JacobianCache,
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
        let model = Model::new(&config).map_err(|e| SimError::Model(e.0))?;
        let tracker = MotionTracker::new(start_time, initial);
        let moving = tracker.current();
        let at_rest = TankKinematics {
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            ..moving.clone()
        };
        // The liquid at rest in a rolled tank is the unrolled one turned back about the axis
        // (the section is circular): world = R + R_z(yaw) R_y(pitch) X_tank.
        let level = rotation_from_angles(&[0.0, initial.angles[1], initial.angles[2]]);
        let mut x = place(&model.reference_state(), &level, &at_rest.position);
        let solve = hydrostatic_equilibrium(&model, &mut x, &at_rest, 1e-10);
        if !solve.converged {
            return Err(SimError::StaticSolveFailed {
                iterations: solve.iterations,
                residual: solve.residual,
            });
        }
        let v = rigid_velocity(&x, &moving);
        let eval = model.forces(&x, &v, &moving);
        let a = model.accelerations(&eval.total);
        let memory =
            IntegratorMemory { newton_iterations: solve.iterations as u64, ..Default::default() };
        let mut sim = Simulation {
            q: eval.total.clone(),
            config,
            model,
            time: start_time,
            x,
            v,
            a,
            tracker,
            memory,
            outputs: Outputs::default(),
            cache: JacobianCache::new(),
        };
        sim.update_outputs(&eval, &moving, 0.0, eval.force_on_tank);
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
        self.time
    }

    /// Current coordinates (3×n, see `model`) and velocities.
    pub fn coordinates(&self) -> (&DMatrix<f64>, &DMatrix<f64>) {
        (&self.x, &self.v)
    }

    /// The tank's kinematics at the current time.
    pub fn tank(&self) -> TankKinematics {
        self.tracker.current()
    }

    /// Sets the tank input at the current time (a communication point).
    pub fn set_input(&mut self, input: &TankInput) -> Result<(), SimError> {
        if let Some((name, value)) = input.first_non_finite() {
            return Err(SimError::Input { name, value });
        }
        self.tracker.record(self.time, input);
        Ok(())
    }

    /// The outputs at the current time.
    pub fn outputs(&self) -> &Outputs {
        &self.outputs
    }

    /// Advances to exactly t (t > time), sub-stepping internally. Transactional: on error the
    /// state of the call's start is kept.
    pub fn advance_to(&mut self, t: f64) -> Result<(), SimError> {
        let span = t - self.time;
        if !(span > TIME_TOLERANCE * self.time.abs().max(1.0)) {
            return Err(SimError::TimeNotAhead { now: self.time, requested: t });
        }
        let saved =
            (self.x.clone(), self.v.clone(), self.a.clone(), self.q.clone(), self.memory.clone());
        let momentum_start = self.model.momentum(&self.v);
        let t_start = self.time;
        let segment = self.tracker.segment_to(t);
        let result = match self.config.solver.method {
            IntegratorKind::Explicit => self.advance_explicit(&segment, t),
            IntegratorKind::Implicit => self.advance_implicit(&segment, t),
        };
        match result {
            Ok((eval, h)) => {
                self.tracker.finish_segment(&segment);
                self.time = t;
                let tank = segment.kinematics_at(t);
                let mean = self.model.total_mass * self.model.gravity
                    - (self.model.momentum(&self.v) - momentum_start) / (t - t_start);
                self.update_outputs(&eval, &tank, h, mean);
                Ok(())
            }
            Err(failure) => {
                (self.x, self.v, self.a, self.q, self.memory) = saved;
                self.cache.restore(self.memory.jacobian_anchor.clone());
                Err(match failure {
                    StepFailure::NonFinite { time } => SimError::NonFinite { time },
                    StepFailure::NewtonFailed { time, iterations, residual } => {
                        SimError::NewtonFailed { time, iterations, residual }
                    }
                    StepFailure::TooManySteps { time, steps } => {
                        SimError::TooManySteps { time, steps }
                    }
                })
            }
        }
    }

    /// Number of equal sub-steps of at most `h_max` that cover `span`, robust to a span a few
    /// ulps longer than a multiple of h_max (fmi-notes: never ceil() a 1-ulp-long step).
    fn substeps(span: f64, h_max: f64) -> usize {
        ((span / h_max) * (1.0 - 1e-9)).ceil().max(1.0) as usize
    }

    fn advance_explicit(
        &mut self,
        segment: &crate::tank::motion::MotionSegment,
        t_end: f64,
    ) -> Result<(ForceEvaluation, f64), StepFailure> {
        let t0 = self.time;
        let pen_now = self.outputs.max_penetration;
        let stale = self.memory.stable_step <= 0.0
            || pen_now > 1.3 * self.memory.stable_step_penetration
            || t0 - self.memory.stable_step_time > 1.0;
        if stale {
            let tank = segment.kinematics_at(t0);
            let h = explicit::stable_step(&self.model, &self.x, &self.v, &tank);
            self.memory.stable_step = h * self.config.solver.explicit_safety;
            self.memory.stable_step_time = t0;
            self.memory.stable_step_penetration = pen_now.max(1e-6);
        }
        let h_max = self.memory.stable_step.min(self.config.solver.max_step);
        let n = Self::substeps(t_end - t0, h_max);
        if n > MAX_SUBSTEPS {
            // a degenerate stable step (a stiff state, or a crafted one) would hang the master
            return Err(StepFailure::TooManySteps { time: t0, steps: n });
        }
        let h = (t_end - t0) / n as f64;
        let mut last = None;
        for i in 1..=n {
            let ti = if i == n { t_end } else { t0 + h * i as f64 };
            let tank = segment.kinematics_at(ti);
            let eval =
                explicit::step(&self.model, &mut self.x, &mut self.v, &mut self.a, h, &tank, ti)?;
            self.memory.steps += 1;
            last = Some(eval);
        }
        let eval = last.expect("at least one step");
        self.q = eval.total.clone();
        Ok((eval, h))
    }

    fn advance_implicit(
        &mut self,
        segment: &crate::tank::motion::MotionSegment,
        t_end: f64,
    ) -> Result<(ForceEvaluation, f64), StepFailure> {
        let ga = GeneralizedAlpha::new(self.config.solver.rho_infinity);
        let t0 = self.time;
        let h_max = self.config.solver.max_step
            * if self.settled_at_rest(segment) { REST_STEP_FACTOR } else { 1.0 };
        // the matrix of the saved state (after a restore, the cache holds only its anchor)
        if self.cache.anchor != self.memory.jacobian_anchor {
            self.cache.restore(self.memory.jacobian_anchor.clone());
        }
        let (eval, h) =
            self.implicit_steps(segment, &ga, t0, t_end, h_max, h_max * MIN_STEP_FRACTION)?;
        self.memory.jacobian_anchor = self.cache.anchor.clone();
        Ok((eval, h))
    }

    /// Whether the tank stands still over the segment (same pose at both ends, zero rates:
    /// the Hermite segment is then constant) and the liquid has settled (every node slower
    /// than [`SETTLED_SPEED`] relative to the tank at the last communication point). Depends
    /// only on the saved state, so a restored run makes the same choice.
    fn settled_at_rest(&self, segment: &crate::tank::motion::MotionSegment) -> bool {
        let still = |r: &[f64]| r.iter().all(|&v| v == 0.0);
        self.memory.steps > 0
            && segment.q0 == segment.q1
            && still(&segment.qdot0)
            && still(&segment.qdot1)
            && self.outputs.max_relative_speed < SETTLED_SPEED
    }

    /// Integrates from t_start to t_end with equal steps of at most h_max; a failed step is
    /// retried with half the step for the rest of the span, down to h_min (`implicit::step`
    /// leaves the state unchanged when it fails). Returns the last evaluation and the step
    /// used at the end.
    fn implicit_steps(
        &mut self,
        segment: &crate::tank::motion::MotionSegment,
        ga: &GeneralizedAlpha,
        t_start: f64,
        t_end: f64,
        h_max: f64,
        h_min: f64,
    ) -> Result<(ForceEvaluation, f64), StepFailure> {
        let tol = self.config.solver.newton_tolerance;
        let reuse = self.config.solver.jacobian_reuse;
        let mut n = Self::substeps(t_end - t_start, h_max);
        let mut h = (t_end - t_start) / n as f64;
        let mut t = t_start;
        let mut base = t_start;
        let mut done = 0;
        let mut last = None;
        while done < n {
            let ti = if done + 1 == n { t_end } else { base + h * (done + 1) as f64 };
            let tank = segment.kinematics_at(ti);
            let (a0, a1) =
                (segment.channel_accelerations_at(t), segment.channel_accelerations_at(ti));
            let accel_change = Vector3::new(a1[0] - a0[0], a1[1] - a0[1], a1[2] - a0[2]);
            if !reuse {
                self.cache.clear();
            }
            match implicit::step(
                &self.model,
                ga,
                &mut self.cache,
                &mut self.x,
                &mut self.v,
                &mut self.a,
                &mut self.q,
                ti - t,
                &tank,
                ti,
                tol,
                &accel_change,
            ) {
                Ok((eval, stats)) => {
                    self.memory.steps += 1;
                    self.memory.newton_iterations += stats.iterations as u64;
                    self.memory.factorizations += stats.factorizations as u64;
                    t = ti;
                    done += 1;
                    last = Some(eval);
                }
                Err(failure) => {
                    if h * 0.5 < h_min {
                        return Err(failure);
                    }
                    h *= 0.5;
                    n = Self::substeps(t_end - t, h);
                    h = (t_end - t) / n as f64;
                    base = t;
                    done = 0;
                }
            }
        }
        self.memory.implicit_step = h;
        Ok((last.expect("at least one step"), h))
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
        let at: Matrix3<f64> = tank.rotation.transpose();
        let centroid = self.model.centroid(&self.x);
        let ke = self.model.kinetic_energy(&self.v);
        let gravity_pe = -self.model.total_mass * self.model.gravity.dot(&centroid);
        let rigid = rigid_velocity(&self.x, tank);
        let mut max_rel: f64 = 0.0;
        for k in 0..self.model.mesh.node_count() {
            max_rel = max_rel.max((column3(&self.v, 4 * k) - column3(&rigid, 4 * k)).norm());
        }
        let arr = |v: Vector3<f64>| [v.x, v.y, v.z];
        self.outputs = Outputs {
            time: self.time,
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
            max_penetration: eval.max_penetration,
            max_relative_speed: max_rel,
            steps: self.memory.steps,
            newton_iterations: self.memory.newton_iterations,
            last_step_size: h,
        };
    }

    /// A copy of the dynamic state.
    pub fn state(&self) -> SimulationState {
        SimulationState {
            time: self.time,
            positions: self.x.as_slice().to_vec(),
            velocities: self.v.as_slice().to_vec(),
            accelerations: self.a.as_slice().to_vec(),
            forces: self.q.as_slice().to_vec(),
            tracker: self.tracker.clone(),
            outputs: self.outputs.clone(),
            integrator: self.memory.clone(),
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
        if !state.time.is_finite() {
            return Err(SimError::StateMismatch(format!("time {} is not finite", state.time)));
        }
        let n = self.model.scalar_dofs();
        self.time = state.time;
        self.x = DMatrix::from_column_slice(3, n, &state.positions);
        self.v = DMatrix::from_column_slice(3, n, &state.velocities);
        self.a = DMatrix::from_column_slice(3, n, &state.accelerations);
        self.q = DMatrix::from_column_slice(3, n, &state.forces);
        self.tracker = state.tracker.clone();
        self.outputs = state.outputs.clone();
        self.memory = state.integrator.clone();
        self.cache.restore(self.memory.jacobian_anchor.clone());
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
