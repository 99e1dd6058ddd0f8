//! Generalized-α (Chung & Hulbert 1993) for M Ẍ = Q(X, Ẋ, t), with Newton on Aₙ₊₁:
//!
//! ```text
//! Xₙ₊₁ = Xₙ + h Vₙ + h²[(½ − β) Aₙ + β Aₙ₊₁],   Vₙ₊₁ = Vₙ + h[(1 − γ) Aₙ + γ Aₙ₊₁]
//! R(Aₙ₊₁) = (1 − α_m) M Aₙ₊₁ + α_m M Aₙ − (1 − α_f) Qₙ₊₁ − α_f Qₙ = 0
//! ∂R/∂Aₙ₊₁ = (1 − α_m) M + (1 − α_f)(β h² K + γ h C),  K = −∂Q/∂X, C = −∂Q/∂Ẋ
//! α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1), γ = ½ − α_m + α_f, β = ¼(1 − α_m + α_f)²
//! ```
//!
//! Second-order accurate; ρ∞ < 1 damps the penalty's pressure and contact modes while the
//! slow sloshing modes (ωh ≪ 1) keep their energy to O((ωh)³).
//!
//! The iteration matrix is factorized by `linalg::Factorization` (Cholesky of its symmetric
//! part in single precision; LU if it is not nearly symmetric or not definite) and leaves
//! out the terms that are small against c_M M (the geometric stiffness below 1 %; the
//! viscous and shear-stabilization stiffnesses): a Newton matrix only has to approximate the
//! Jacobian, the residual is exact.
//!
//! Jacobian reuse: the factorized iteration matrix is kept across steps of the same h and
//! refreshed when Newton contracts slowly. Between refreshes, Broyden's "good" secant update
//! corrects it within a step (in product form, so the factors are never touched): each
//! iteration costs one solve and a few dot products more, and the iterations contract faster
//! than with the frozen matrix (4 s lateral scene, 1×3×2: 2301 → 2109 Newton iterations and
//! 94 → 64 factorizations). The updates start afresh at every step and every refresh, so no
//! state is carried and a restored simulation stays bit-identical. The state it was formed at (its anchor) is part
//! of the saved state, so a restored simulation rebuilds the very same matrix and continues
//! bit-identically.

use super::StepFailure;
use crate::element::iteration::IterationTerms;
use crate::linalg::Factorization;
use crate::model::{ForceEvaluation, Model};
use crate::tank::motion::TankKinematics;
use nalgebra::{DMatrix, Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The iteration matrix includes the pressure's geometric stiffness when its estimated size
/// c_K · `Model::geometric_stiffness_scale` exceeds this share of the mass term c_M.
pub const GEOMETRIC_STIFFNESS_SHARE: f64 = 0.01;

/// Coefficients of generalized-α for a spectral radius ρ∞.
#[derive(Clone, Copy, Debug)]
pub struct GeneralizedAlpha {
    pub alpha_m: f64,
    pub alpha_f: f64,
    pub beta: f64,
    pub gamma: f64,
}

impl GeneralizedAlpha {
    pub fn new(rho_infinity: f64) -> Self {
        let alpha_m = (2.0 * rho_infinity - 1.0) / (rho_infinity + 1.0);
        let alpha_f = rho_infinity / (rho_infinity + 1.0);
        let gamma = 0.5 - alpha_m + alpha_f;
        let beta = 0.25 * (1.0 - alpha_m + alpha_f).powi(2);
        GeneralizedAlpha { alpha_m, alpha_f, beta, gamma }
    }
}

/// Where the iteration matrix was formed: enough to rebuild it exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JacobianAnchor {
    pub h: f64,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    /// Tank position, velocity, rotation (column-major), angular velocity.
    pub tank: Vec<f64>,
}

impl JacobianAnchor {
    fn new(h: f64, x: &DMatrix<f64>, v: &DMatrix<f64>, tank: &TankKinematics) -> Self {
        let mut t = Vec::with_capacity(18);
        t.extend_from_slice(tank.position.as_slice());
        t.extend_from_slice(tank.velocity.as_slice());
        t.extend_from_slice(tank.rotation.as_slice());
        t.extend_from_slice(tank.angular_velocity.as_slice());
        JacobianAnchor { h, x: x.as_slice().to_vec(), v: v.as_slice().to_vec(), tank: t }
    }

    fn tank(&self) -> TankKinematics {
        let t = &self.tank;
        TankKinematics {
            position: Vector3::new(t[0], t[1], t[2]),
            velocity: Vector3::new(t[3], t[4], t[5]),
            rotation: Matrix3::from_column_slice(&t[6..15]),
            angular_velocity: Vector3::new(t[15], t[16], t[17]),
        }
    }
}

/// The factorized iteration matrix and its anchor.
#[derive(Default)]
pub struct JacobianCache {
    factor: Option<Factorization>,
    /// Serializable description of the matrix in `factor` (or of the one to rebuild).
    pub anchor: Option<JacobianAnchor>,
}

impl JacobianCache {
    pub fn new() -> Self {
        JacobianCache { factor: None, anchor: None }
    }
    /// Forgets the matrix and its anchor.
    pub fn clear(&mut self) {
        self.factor = None;
        self.anchor = None;
    }
    /// Restores an anchor (after a state restore): the matrix is rebuilt on first use.
    pub fn restore(&mut self, anchor: Option<JacobianAnchor>) {
        self.factor = None;
        self.anchor = anchor;
    }

    fn form(&mut self, model: &Model, ga: &GeneralizedAlpha, anchor: JacobianAnchor) {
        let n = model.scalar_dofs();
        let x = DMatrix::from_column_slice(3, n, &anchor.x);
        let v = DMatrix::from_column_slice(3, n, &anchor.v);
        self.factor = iteration_matrix(model, ga, anchor.h, &x, &v, &anchor.tank());
        self.anchor = Some(anchor);
    }
}

/// Statistics of one step.
pub struct StepStats {
    pub iterations: usize,
    pub factorizations: usize,
}

fn mass_times(model: &Model, a: &DMatrix<f64>) -> DMatrix<f64> {
    model.mass.multiply_components(a)
}

fn iteration_matrix(
    model: &Model,
    ga: &GeneralizedAlpha,
    h: f64,
    x: &DMatrix<f64>,
    v: &DMatrix<f64>,
    tank: &TankKinematics,
) -> Option<Factorization> {
    let c_m = 1.0 - ga.alpha_m;
    let c_k = (1.0 - ga.alpha_f) * ga.beta * h * h;
    let c_c = (1.0 - ga.alpha_f) * ga.gamma * h;
    // the geometric stiffness only where it matters against the mass (6e-3 of it with the
    // default step and mesh: leaving it out saves 5-10 % of a run, the same Newton iterations)
    let geometric = c_k * model.geometric_stiffness_scale() > GEOMETRIC_STIFFNESS_SHARE * c_m;
    let terms = IterationTerms { geometric, ..IterationTerms::PENALTY };
    let jac = model.iteration_matrix(x, v, tank, c_m, c_k, c_c, terms);
    let start = std::time::Instant::now();
    let factor = Factorization::new(jac, true);
    crate::model::Profile::add(&model.profile.factorization, start);
    factor
}

/// One generalized-α step from t to t + h. `accel` holds Aₙ on entry and Aₙ₊₁ on exit;
/// `force_prev` holds Qₙ on entry and Qₙ₊₁ on exit; `tank_accel_change` is the change of the
/// tank's translational acceleration over the step (the predictor). The state is unchanged on
/// failure.
#[allow(clippy::too_many_arguments)]
pub fn step(
    model: &Model,
    ga: &GeneralizedAlpha,
    cache: &mut JacobianCache,
    x: &mut DMatrix<f64>,
    v: &mut DMatrix<f64>,
    accel: &mut DMatrix<f64>,
    force_prev: &mut DMatrix<f64>,
    h: f64,
    tank_end: &TankKinematics,
    time_end: f64,
    tolerance: f64,
    tank_accel_change: &Vector3<f64>,
) -> Result<(ForceEvaluation, StepStats), StepFailure> {
    let scale = model.total_mass * model.gravity.norm().max(1.0);
    let const_part = ga.alpha_m * mass_times(model, accel) - ga.alpha_f * &*force_prev;
    let x_pred = &*x + h * &*v + h * h * (0.5 - ga.beta) * &*accel;
    let v_pred = &*v + h * (1.0 - ga.gamma) * &*accel;
    // predictor: the liquid keeps its acceleration relative to the tank, so the position DOFs
    // take the change of the tank's translational acceleration over the step
    let mut a_new = accel.clone();
    for k in (0..a_new.ncols()).step_by(4) {
        for i in 0..3 {
            a_new[(i, k)] += tank_accel_change[i];
        }
    }
    let mut stats = StepStats { iterations: 0, factorizations: 0 };
    match &cache.anchor {
        // a matrix of another step size is stale (steps a few ulps apart share it)
        Some(a) if (a.h - h).abs() > 1e-9 * h => cache.clear(),
        Some(a) if cache.factor.is_none() => {
            // rebuild the matrix of a restored state (not counted: the original run formed it)
            let a = a.clone();
            cache.form(model, ga, a);
        }
        _ => {}
    }
    let mut refreshed = false;
    let mut last_norm = f64::INFINITY;
    // Newton steps since the matrix was formed (Broyden's secant updates, see below)
    let mut steps: Vec<DMatrix<f64>> = Vec::new();
    for it in 0..25 {
        let x_new = &x_pred + h * h * ga.beta * &a_new;
        let v_new = &v_pred + h * ga.gamma * &a_new;
        let eval = model.forces(&x_new, &v_new, tank_end);
        let residual = (1.0 - ga.alpha_m) * mass_times(model, &a_new) + &const_part
            - (1.0 - ga.alpha_f) * &eval.total;
        let norm = residual.norm();
        if !norm.is_finite() {
            return Err(StepFailure::NonFinite { time: time_end });
        }
        stats.iterations = it + 1;
        // converged, after at least one correction: accepting the predictor itself whenever
        // its residual is below the tolerance lets the error of every step at rest have the
        // same sign, and the energy of a resting liquid creeps up (tolerance 1e-5, 60 s at
        // rest: +0.02 J; with the correction: −9e-11 J, examples/probe.rs)
        if norm <= tolerance * scale && it > 0 {
            *x = x_new;
            *v = v_new;
            *accel = a_new;
            *force_prev = eval.total.clone();
            return Ok((eval, stats));
        }
        // refresh the Jacobian when missing, or (once per step) when the iteration contracts
        // slowly (by less than half) or takes long
        if cache.factor.is_none() || (it > 0 && (norm > 0.5 * last_norm || it >= 6) && !refreshed) {
            cache.form(model, ga, JacobianAnchor::new(h, &x_new, &v_new, tank_end));
            stats.factorizations += 1;
            refreshed = it > 0;
            steps.clear();
        }
        if norm > last_norm {
            // the secant updates made things worse: restart from the plain matrix
            steps.clear();
        }
        last_norm = norm;
        let Some(factor) = cache.factor.as_ref() else {
            // a singular iteration matrix
            cache.clear();
            return Err(StepFailure::NewtonFailed {
                time: time_end,
                iterations: it + 1,
                residual: norm / scale,
            });
        };
        let mut z = residual;
        let start = std::time::Instant::now();
        factor.solve_in_place(z.as_mut_slice());
        crate::model::Profile::add(&model.profile.solves, start);
        z.neg_mut();
        // Broyden's good method in product form (Kelley 1995, alg. brsol): with the steps
        // s_0..s_n since the matrix B0 was formed, z = −B0⁻¹F, z += s_{j+1}(s_j·z)/|s_j|²
        // (j < n), s_{n+1} = z / (1 − s_n·z/|s_n|²)
        if !steps.is_empty() {
            let plain = z.clone();
            let n = steps.len();
            for j in 0..n - 1 {
                let c = steps[j].dot(&z) / steps[j].norm_squared();
                z += c * &steps[j + 1];
            }
            let last = &steps[n - 1];
            let denom = 1.0 - last.dot(&z) / last.norm_squared();
            if denom.abs() > 1e-3 {
                z /= denom;
            } else {
                steps.clear();
                z = plain;
            }
        }
        a_new += &z;
        steps.push(z);
    }
    cache.clear();
    Err(StepFailure::NewtonFailed { time: time_end, iterations: 25, residual: last_norm / scale })
}
