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

use crate::element::iteration::IterationTerms;
use crate::linalg::Factorization;
use crate::model::Model;
use crate::tank::motion::TankKinematics;
use nalgebra::DMatrix;

/// Outcome of the static solve.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticSolve {
    pub iterations: usize,
    /// |Q| / (m g) at the end.
    pub residual: f64,
    pub converged: bool,
}

/// Moves X to the hydrostatic equilibrium with the tank at rest at `tank`.
pub fn hydrostatic_equilibrium(
    model: &Model,
    x: &mut DMatrix<f64>,
    tank: &TankKinematics,
    tolerance: f64,
) -> StaticSolve {
    let n = model.scalar_dofs();
    let zero = DMatrix::zeros(3, n);
    let scale = model.total_mass * model.gravity.norm().max(1e-12);
    let energy = |x: &DMatrix<f64>, eval: &crate::model::ForceEvaluation| {
        -model.gravity.dot(&model.centroid(x)) * model.total_mass
            + eval.penalty_energy
            + eval.contact_energy
    };
    let eval = model.forces(x, &zero, tank);
    let mut e_now = energy(x, &eval);
    let mut q = eval.total;
    let mut residual = q.norm() / scale;
    let mut tau: f64 = 0.01;
    let mut iterations = 0;
    // The shear stabilization's stiffness, formed once at the starting state and reused while
    // every step is accepted: it only holds the soft vortical modes (G = 10 Pa against
    // k = 1e6 Pa) and the strains of the solve are ~1 %, so the Newton matrix stays as good
    // for less work per iteration. After the first rejected step (large deformations: a soft
    // contact, fills near full) it is re-formed at every iteration. The residual is exact,
    // so is the solution.
    let mut frozen_shear = Some(
        model.iteration_matrix(x, &zero, tank, 0.0, 1.0, 0.0, IterationTerms::AT_REST)
            - model.iteration_matrix(x, &zero, tank, 0.0, 1.0, 0.0, IterationTerms::PENALTY),
    );
    while iterations < 300 {
        if residual <= tolerance {
            return StaticSolve { iterations, residual, converged: true };
        }
        iterations += 1;
        // K + M/τ² with the tangent at rest (the iteration matrix with the shear
        // stabilization is exact there; its shear part possibly frozen, see above): the soft vortical
        // modes are held only by the shear stabilization, which the lean dynamic iteration
        // matrix leaves out (fine for dynamics, where M/(βh²) dominates, but singular here)
        let k = match &frozen_shear {
            Some(shear) => {
                model.iteration_matrix(
                    x,
                    &zero,
                    tank,
                    1.0 / (tau * tau),
                    1.0,
                    0.0,
                    IterationTerms::PENALTY,
                ) + shear
            }
            None => model.iteration_matrix(
                x,
                &zero,
                tank,
                1.0 / (tau * tau),
                1.0,
                0.0,
                IterationTerms::AT_REST,
            ),
        };
        let Some(factor) = Factorization::new(k, false) else {
            tau *= 0.25;
            frozen_shear = None;
            continue;
        };
        let mut delta = q.clone();
        factor.solve_in_place(delta.as_mut_slice());
        let trial = &*x + delta;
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
            frozen_shear = None;
            if tau < 1e-8 {
                break;
            }
        }
    }
    // Stalled below the round-off floor of the assembled force (no step lowers |Q| or E any
    // more): accept a residual within 100× the tolerance, a force imbalance of ~10⁻⁸ m g.
    StaticSolve { iterations, residual, converged: residual <= 100.0 * tolerance }
}
