//! Hydrostatic equilibrium Q(X, 0) = 0 of the liquid in the tank at rest.
//!
//! The fluid has no shear stiffness, so K is singular along the volume-preserving
//! ("vortical") modes, and the contact stiffness 1.5 K δ^{1/2} vanishes at first touch.
//! Pseudo-transient continuation regularizes both: each iteration solves
//! (K + M/τ²) ΔX = Q(X) — an implicit-Euler step of pseudo-time τ with the velocity reset to
//! zero — accepts it if the residual or the potential energy falls (Q = −∇E: a short
//! pseudo-time step always lowers E, while |Q| may rise on the way down an ill-conditioned
//! valley), and then lengthens τ (×2; pure Newton as τ → ∞), else shortens τ (÷4) and
//! retries. It stops at |Q| ≤ tol · m g, or, when no step improves any more (round-off), at
//! |Q| ≤ 100 tol · m g.

use crate::model::Model;
use crate::tank::motion::TankKinematics;
use nalgebra::{DMatrix, DVector};

/// Outcome of the static solve.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticSolve {
    pub iterations: usize,
    /// |Q| / (m g) at the end.
    pub residual: f64,
    pub converged: bool,
}

/// Moves X to the hydrostatic equilibrium with the tank at rest at `tank`.
pub fn hydrostatic_equilibrium(model: &Model, x: &mut DMatrix<f64>, tank: &TankKinematics, tolerance: f64) -> StaticSolve {
    let n = model.scalar_dofs();
    let zero = DMatrix::zeros(3, n);
    let scale = model.total_mass * model.gravity.norm().max(1e-12);
    let energy = |x: &DMatrix<f64>, eval: &crate::model::ForceEvaluation| {
        -model.gravity.dot(&model.centroid(x)) * model.total_mass + eval.penalty_energy + eval.contact_energy
    };
    let eval = model.forces(x, &zero, tank);
    let mut e_now = energy(x, &eval);
    let mut q = eval.total;
    let mut residual = q.norm() / scale;
    let mut tau: f64 = 0.01;
    let mut iterations = 0;
    while iterations < 300 {
        if residual <= tolerance {
            return StaticSolve { iterations, residual, converged: true };
        }
        iterations += 1;
        // the exact tangent: the soft vortical modes are held only by the shear
        // stabilization, which the lean iteration tangent leaves out (fine for dynamics,
        // where M/(βh²) dominates, but singular here)
        let (mut k, _) = model.tangent(x, &zero, tank);
        let inv_tau2 = 1.0 / (tau * tau);
        for a in 0..n {
            for b in 0..n {
                let m = model.mass.entry(a, b);
                if m != 0.0 {
                    for i in 0..3 {
                        k[(3 * a + i, 3 * b + i)] += m * inv_tau2;
                    }
                }
            }
        }
        let rhs = DVector::from_column_slice(q.as_slice());
        let Some(delta) = k.lu().solve(&rhs) else {
            tau *= 0.25;
            continue;
        };
        let trial = &*x + DMatrix::from_column_slice(3, n, delta.as_slice());
        let eval_trial = model.forces(&trial, &zero, tank);
        let e_trial = energy(&trial, &eval_trial);
        let q_trial = eval_trial.total;
        let r_trial = q_trial.norm() / scale;
        let lower_energy = e_trial < e_now - 1e-14 * e_now.abs();
        if r_trial.is_finite() && (r_trial < residual || lower_energy) {
            *x = trial;
            q = q_trial;
            residual = r_trial;
            e_now = e_trial;
            tau = (tau * 2.0).min(1e4);
        } else {
            tau *= 0.25;
            if tau < 1e-8 {
                break;
            }
        }
    }
    // Stalled below the round-off floor of the assembled force (no step lowers |Q| or E any
    // more): accept a residual within 100× the tolerance, a force imbalance of ~10⁻⁸ m g.
    StaticSolve { iterations, residual, converged: residual <= 100.0 * tolerance }
}
