//! Time integrators and the static equilibrium solve.
//!
//! - [`explicit`]: central difference (velocity Verlet) with the automatic stable step;
//! - [`implicit`]: generalized-α (Chung & Hulbert 1993) with Newton, the iteration matrix and
//!   Jacobian reuse;
//! - [`liquid`]: the liquid [`Model`](crate::model::Model) driven by the tank along a motion
//!   segment, as a [`System`];
//! - [`statics`]: hydrostatic equilibrium by pseudo-transient Newton before t = 0.
//!
//! Both time integrators step a [`System`] M Ẍ = Q(X, Ẋ, t): they own the stepping from the
//! [`State`]'s time to a target time (step size, sub-steps, step halving) and return a
//! [`StepReport`], or a [`Failure`] after which the caller rolls the state back. Each method
//! keeps its own memory across calls (`explicit::Memory`, `implicit::Memory`).

pub mod explicit;
pub mod implicit;
pub mod liquid;
pub mod low_rank;
pub mod statics;

use crate::linalg::{NewtonMatrix, OutOfMemory};
use nalgebra::DMatrix;

/// A mechanical system M Ẍ = Q(X, Ẋ, t) that the integrators can step.
///
/// The state is a matrix (3×n for the liquid, 1×1 for an oscillator); its column-major
/// entries are the degrees of freedom, in the order of the iteration matrix's rows. M is
/// constant and acts on the state as [`System::mass_times`].
pub trait System {
    /// What Q depends on beside X and Ẋ at one instant (the tank's kinematics for the liquid):
    /// the implicit integrator keeps the one its iteration matrix was formed at.
    type Drive: Clone;
    /// One evaluation of Q, with whatever else the caller reads from it.
    type Evaluation: Evaluation;

    /// The drive at time t.
    fn drive_at(&self, t: f64) -> Self::Drive;
    /// Q(X, Ẋ) under `drive`.
    fn forces(
        &mut self,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        drive: &Self::Drive,
    ) -> Self::Evaluation;
    /// M A.
    fn mass_times(&self, a: &DMatrix<f64>) -> DMatrix<f64>;
    /// M⁻¹ Q: the accelerations of a force.
    fn accelerations(&mut self, q: &DMatrix<f64>) -> DMatrix<f64>;
    /// The iteration matrix c_M M + c_K K + c_C C (K = −∂Q/∂X, C = −∂Q/∂Ẋ) at (X, Ẋ) over
    /// the degrees of freedom, dense or in band storage. It only has to approximate that
    /// Jacobian: Newton's residual is exact. An error if its memory cannot be had.
    fn iteration_matrix(
        &mut self,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        drive: &Self::Drive,
        coefficients: &IterationCoefficients,
    ) -> Result<NewtonMatrix, OutOfMemory>;
    /// The stiff low-rank part of the iteration matrix at (X, Ẋ) that
    /// [`System::iteration_matrix`] leaves out, if any: generalized-α applies it from the
    /// current state at every step by the Woodbury identity ([`low_rank`]) and reuses the
    /// factor of the rest. None by default.
    fn low_rank_part(
        &mut self,
        _x: &DMatrix<f64>,
        _coefficients: &IterationCoefficients,
    ) -> Option<low_rank::LowRankPart> {
        None
    }
    /// The force scale Newton's tolerance is relative to (the liquid's weight m g).
    fn residual_scale(&self) -> f64;
    /// The implicit step's predictor: adds to Aₙ the change of acceleration expected from
    /// t0 to t1 (the liquid keeps its acceleration relative to the tank). None by default.
    fn predict_acceleration(&self, _a: &mut DMatrix<f64>, _t0: f64, _t1: f64) {}
    /// Whether the system is at rest over the coming advance, so that the implicit
    /// integrator may take longer steps (`implicit::REST_STEP_FACTOR`). False by default.
    fn at_rest(&self) -> bool {
        false
    }
    /// A measure that grows as the system stiffens (the liquid's largest contact penetration:
    /// contact stiffens as δ^{1/2}), at the start of the advance: the explicit integrator
    /// estimates its stable step again when it has grown by 30 %. 0 by default.
    fn stiffening(&self) -> f64 {
        0.0
    }
    /// Where the integrator adds the wall time of its own work (factorizations and solves);
    /// None: not recorded.
    fn profile(&mut self) -> Option<&mut Profile> {
        None
    }
}

/// The weights of the iteration matrix c_M M + c_K K + c_C C.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationCoefficients {
    /// c_M, of the mass M.
    pub mass: f64,
    /// c_K, of the stiffness K = −∂Q/∂X.
    pub stiffness: f64,
    /// c_C, of the damping C = −∂Q/∂Ẋ.
    pub damping: f64,
}

/// What an integrator reads from a force evaluation.
pub trait Evaluation {
    /// Q (the state's shape).
    fn q(&self) -> &DMatrix<f64>;
}

impl Evaluation for DMatrix<f64> {
    fn q(&self) -> &DMatrix<f64> {
        self
    }
}

/// The state the integrators advance: X, Ẋ, Ẍ and Q(X, Ẋ, t) at time t. Generalized-α needs
/// Qₙ; the explicit scheme keeps it current at the end of every advance.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// t \[s\].
    pub time: f64,
    /// X.
    pub x: DMatrix<f64>,
    /// Ẋ.
    pub v: DMatrix<f64>,
    /// Ẍ (for generalized-α its own acceleration variable, not M⁻¹Q).
    pub a: DMatrix<f64>,
    /// Q(X, Ẋ, t).
    pub q: DMatrix<f64>,
}

/// What one advance did: the accepted steps and their Newton work. The reason it stopped is
/// the result's: `Ok` reached the target time, a [`Failure`] says why not.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Steps accepted.
    pub steps: u64,
    /// Newton iterations of the accepted steps (implicit).
    pub newton_iterations: u64,
    /// Factorizations of the iteration matrix in the accepted steps (implicit).
    pub factorizations: u64,
    /// Times the step was halved after a failed step (implicit).
    pub halvings: u64,
    /// The step the advance ended with \[s\].
    pub last_step: f64,
}

/// Why a step failed.
#[derive(Clone, Debug, PartialEq)]
pub enum StepFailure {
    /// The state became non-finite in the step ending at `time`.
    NonFinite { time: f64 },
    /// Newton did not converge in the step ending at `time` (at the smallest step).
    NewtonFailed { time: f64, iterations: usize, residual: f64 },
    /// The explicit stable step would need `steps` steps from `time` on.
    TooManySteps { time: f64, steps: usize },
    /// The iteration matrix's memory (`bytes`) could not be had in the step ending at `time`.
    OutOfMemory { time: f64, bytes: u64 },
}

/// An advance that stopped short of its target: why, and the work done until then. The state
/// is left where the failure found it; the caller rolls it back.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    pub reason: StepFailure,
    pub report: StepReport,
}

/// Wall time of each part of the work \[s\] and the number of force evaluations, accumulated
/// by whoever owns it (`Simulation` keeps one; not part of the simulation state, never read
/// by the solver).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Profile {
    /// Element internal forces \[s\].
    pub element_forces: f64,
    /// Contact search and forces \[s\].
    pub contact: f64,
    /// Iteration matrix and tangent assembly (elements and contact) \[s\].
    pub tangent: f64,
    /// Factorizations of the iteration matrix \[s\].
    pub factorization: f64,
    /// Linear solves (mass matrix and iteration matrix) \[s\].
    pub solves: f64,
    /// Number of force evaluations.
    pub force_evaluations: u64,
}

/// Adds the time since `start` to the part of `system`'s profile that `part` picks.
fn record<S: System>(
    system: &mut S,
    start: std::time::Instant,
    part: fn(&mut Profile) -> &mut f64,
) {
    if let Some(profile) = system.profile() {
        *part(profile) += start.elapsed().as_secs_f64();
    }
}

/// Number of equal steps of at most `h_max` that cover `span`, robust to a span a few ulps
/// longer than a multiple of h_max (a 1-ulp-long remainder must not cost a step).
pub fn substeps(span: f64, h_max: f64) -> usize {
    ((span / h_max) * (1.0 - 1e-9)).ceil().max(1.0) as usize
}
