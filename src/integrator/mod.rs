//! Time integrators and the static equilibrium solve.
//!
//! - [`explicit`]: central difference (velocity Verlet) with the automatic stable step;
//! - [`implicit`]: generalized-α (Chung & Hulbert 1993) with Newton, the analytic tangent and
//!   Jacobian reuse;
//! - [`statics`]: hydrostatic equilibrium by pseudo-transient Newton before t = 0.
//!
//! All work on the state (X, Ẋ, Ẍ) as 3×n matrices (see `model`), with the tank's kinematics
//! given as a function of time inside the step.

pub mod explicit;
pub mod implicit;
pub mod statics;

use serde::{Deserialize, Serialize};

/// Integrator memory that must survive a state save/restore (bit-identical continuation).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct IntegratorMemory {
    /// Estimated explicit stability limit \[s\] (0 = not yet estimated).
    pub stable_step: f64,
    /// Time of that estimate \[s\].
    pub stable_step_time: f64,
    /// Largest penetration when it was estimated \[m\] (contact stiffens as δ^{1/2}).
    pub stable_step_penetration: f64,
    /// Step the implicit integrator used last \[s\].
    pub implicit_step: f64,
    /// Internal steps taken.
    pub steps: u64,
    /// Newton iterations taken.
    pub newton_iterations: u64,
    /// Jacobian factorizations.
    pub factorizations: u64,
    /// Where the implicit integrator's current iteration matrix was formed.
    pub jacobian_anchor: Option<implicit::JacobianAnchor>,
}

/// Why a step failed.
#[derive(Clone, Debug, PartialEq)]
pub enum StepFailure {
    NonFinite { time: f64 },
    NewtonFailed { time: f64, iterations: usize, residual: f64 },
    TooManySteps { time: f64, steps: usize },
}
