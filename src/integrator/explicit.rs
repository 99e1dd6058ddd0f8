//! Central difference / velocity Verlet for M Ẍ = Q(X, Ẋ, t):
//!
//! ```text
//! V½ = Vₙ + ½h Aₙ,  Xₙ₊₁ = Xₙ + h V½,  Aₙ₊₁ = M⁻¹ Q(Xₙ₊₁, V½, tₙ₊₁),  Vₙ₊₁ = V½ + ½h Aₙ₊₁
//! ```
//!
//! (the velocity-dependent forces see the half-step velocity). Second-order accurate and
//! symplectic without damping (the energy error stays bounded, O((ωh)²), with no drift);
//! stable for h ≤ (2/ω)(√(1 + ζ²) − ζ), with ω² the largest eigenvalue of M⁻¹K and
//! ζ = λ_max(M⁻¹C)/(2ω) (the damped central-difference limit). Both eigenvalues are estimated
//! by power iteration with matrix-free products: K y ≈ −[Q(X + εy) − Q(X − εy)]/2ε, likewise
//! C y with Ẋ perturbed. [`advance`] takes equal steps of the estimated limit times
//! `solver.explicitSafety` (at most `solver.maxStep`), estimating it again when it may have
//! shrunk.

use super::{substeps, Evaluation, Failure, State, StepFailure, StepReport, System};
use crate::config::SolverParameters;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Most steps one advance may take before it gives up (a degenerate stable step would hang
/// the caller).
pub const MAX_SUBSTEPS: usize = 2_000_000;
/// The stable step is estimated again after this much time \[s\] ...
const ESTIMATE_AGE: f64 = 1.0;
/// ... or when [`System::stiffening`] has grown by this factor since the estimate.
const STIFFENING_GROWTH: f64 = 1.3;

/// What the explicit scheme keeps between advances (part of a saved state).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Memory {
    /// The step in use: the estimated stability limit times the safety factor \[s\]
    /// (0 = not yet estimated).
    pub stable_step: f64,
    /// Time of the estimate \[s\].
    pub estimated_at: f64,
    /// [`System::stiffening`] at the estimate (at least 1e-6).
    pub stiffening: f64,
}

/// Advances `state` to `t_end` with equal steps; `memory` is this method's. On failure the
/// state is left where it failed.
pub fn advance<S: System>(
    system: &mut S,
    state: &mut State,
    memory: &mut Memory,
    solver: &SolverParameters,
    t_end: f64,
) -> Result<(StepReport, S::Evaluation), Failure> {
    let t0 = state.time;
    let stiffening = system.stiffening();
    let stale = memory.stable_step <= 0.0
        || stiffening > STIFFENING_GROWTH * memory.stiffening
        || t0 - memory.estimated_at > ESTIMATE_AGE;
    if stale {
        let drive = system.drive_at(t0);
        let h = stable_step(system, &state.x, &state.v, &drive);
        memory.stable_step = h * solver.explicit_safety;
        memory.estimated_at = t0;
        memory.stiffening = stiffening.max(1e-6);
    }
    let h_max = memory.stable_step.min(solver.max_step);
    let n = substeps(t_end - t0, h_max);
    let mut report = StepReport::default();
    if n > MAX_SUBSTEPS {
        let reason = StepFailure::TooManySteps { time: t0, steps: n };
        return Err(Failure { reason, report });
    }
    let h = (t_end - t0) / n as f64;
    report.last_step = h;
    let mut last = None;
    for i in 1..=n {
        let ti = if i == n { t_end } else { t0 + h * i as f64 };
        match step(system, state, h, ti) {
            Ok(eval) => last = Some(eval),
            Err(reason) => return Err(Failure { reason, report }),
        }
        report.steps += 1;
    }
    let eval = last.expect("at least one step");
    state.q = eval.q().clone();
    Ok((report, eval))
}

/// Power-iteration estimate of the stability limit at (X, Ẋ) \[s\], before safety.
pub fn stable_step<S: System>(
    system: &mut S,
    x: &DMatrix<f64>,
    v: &DMatrix<f64>,
    drive: &S::Drive,
) -> f64 {
    let lambda_k = largest_eigenvalue(system, x, |s, y| {
        let eps = 1e-7 / y.amax().max(1e-300);
        let qp = s.forces(&(x + eps * y), v, drive);
        let qm = s.forces(&(x - eps * y), v, drive);
        -(qp.q() - qm.q()) / (2.0 * eps)
    });
    let lambda_c = largest_eigenvalue(system, x, |s, y| {
        let eps = 1e-5 / y.amax().max(1e-300);
        let qp = s.forces(x, &(v + eps * y), drive);
        let qm = s.forces(x, &(v - eps * y), drive);
        -(qp.q() - qm.q()) / (2.0 * eps)
    });
    let omega = lambda_k.max(1e-12).sqrt();
    let zeta = lambda_c.max(0.0) / (2.0 * omega);
    2.0 / omega * ((1.0 + zeta * zeta).sqrt() - zeta)
}

/// λ_max of M⁻¹ K for a matrix-free product y ↦ K y (power iteration in the M-inner product),
/// on vectors of the shape of `like`.
fn largest_eigenvalue<S: System>(
    system: &mut S,
    like: &DMatrix<f64>,
    product: impl Fn(&mut S, &DMatrix<f64>) -> DMatrix<f64>,
) -> f64 {
    // deterministic start vector with all components
    let mut y = DMatrix::from_fn(like.nrows(), like.ncols(), |i, a| {
        1.0 + 0.37 * ((7 * a + 3 * i) % 11) as f64
    });
    let mut lambda = 0.0;
    for it in 0..60 {
        let ky = product(system, &y);
        let z = system.accelerations(&ky);
        let norm = z.norm();
        if norm == 0.0 || !norm.is_finite() {
            return 0.0;
        }
        let new_lambda = norm / y.norm();
        y = z / norm;
        if it > 8 && (new_lambda - lambda).abs() <= 1e-3 * new_lambda {
            return new_lambda;
        }
        lambda = new_lambda;
    }
    lambda
}

/// One velocity-Verlet step of length h to `time_end` (the state's a holds Aₙ on entry and
/// Aₙ₊₁ on exit).
fn step<S: System>(
    system: &mut S,
    state: &mut State,
    h: f64,
    time_end: f64,
) -> Result<S::Evaluation, StepFailure> {
    let drive = system.drive_at(time_end);
    state.v += 0.5 * h * &state.a;
    state.x += h * &state.v;
    let eval = system.forces(&state.x, &state.v, &drive);
    state.a = system.accelerations(eval.q());
    state.v += 0.5 * h * &state.a;
    state.time = time_end;
    if !state.a.iter().all(|a| a.is_finite()) || !state.x.iter().all(|a| a.is_finite()) {
        return Err(StepFailure::NonFinite { time: time_end });
    }
    Ok(eval)
}
