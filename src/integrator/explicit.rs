//! Central difference / velocity Verlet for M̄ Ẍᵀ = Q(X, Ẋ, t)ᵀ:
//!
//! ```text
//! V½ = Vₙ + ½h Aₙ,  Xₙ₊₁ = Xₙ + h V½,  Aₙ₊₁ = M̄⁻¹ Q(Xₙ₊₁, V½, tₙ₊₁),  Vₙ₊₁ = V½ + ½h Aₙ₊₁
//! ```
//!
//! (the velocity-dependent forces see the half-step velocity). Symplectic without damping;
//! stable for h ≤ (2/ω)(√(1 + ζ²) − ζ), with ω² the largest eigenvalue of M⁻¹K and
//! ζ = λ_max(M⁻¹C)/(2ω) (the damped central-difference limit). Both eigenvalues are estimated
//! by power iteration with matrix-free products: K y ≈ −[Q(X + εy) − Q(X − εy)]/2ε, likewise
//! C y with Ẋ perturbed.

use super::StepFailure;
use crate::model::Model;
use crate::tank::motion::TankKinematics;
use nalgebra::DMatrix;

/// Power-iteration estimate of the explicit stability limit at (X, Ẋ) \[s\], before safety.
pub fn stable_step(
    model: &Model,
    x: &DMatrix<f64>,
    v: &DMatrix<f64>,
    tank: &TankKinematics,
) -> f64 {
    let lambda_k = largest_eigenvalue(model, |y| {
        let eps = 1e-7 / y.amax().max(1e-300);
        let qp = model.forces(&(x + eps * y), v, tank).total;
        let qm = model.forces(&(x - eps * y), v, tank).total;
        -(qp - qm) / (2.0 * eps)
    });
    let lambda_c = largest_eigenvalue(model, |y| {
        let eps = 1e-5 / y.amax().max(1e-300);
        let qp = model.forces(x, &(v + eps * y), tank).total;
        let qm = model.forces(x, &(v - eps * y), tank).total;
        -(qp - qm) / (2.0 * eps)
    });
    let omega = lambda_k.max(1e-12).sqrt();
    let zeta = lambda_c.max(0.0) / (2.0 * omega);
    2.0 / omega * ((1.0 + zeta * zeta).sqrt() - zeta)
}

/// λ_max of M⁻¹ K for a matrix-free product y ↦ K y (power iteration in the M-inner product).
fn largest_eigenvalue(model: &Model, product: impl Fn(&DMatrix<f64>) -> DMatrix<f64>) -> f64 {
    let n = model.scalar_dofs();
    // deterministic start vector with all components
    let mut y = DMatrix::from_fn(3, n, |i, a| 1.0 + 0.37 * ((7 * a + 3 * i) % 11) as f64);
    let mut lambda = 0.0;
    for it in 0..60 {
        let ky = product(&y);
        let z = model.accelerations(&ky);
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

/// One velocity-Verlet step from t to t + h; `accel` holds Aₙ on entry and Aₙ₊₁ on exit.
pub fn step(
    model: &Model,
    x: &mut DMatrix<f64>,
    v: &mut DMatrix<f64>,
    accel: &mut DMatrix<f64>,
    h: f64,
    tank_end: &TankKinematics,
    time_end: f64,
) -> Result<crate::model::ForceEvaluation, StepFailure> {
    *v += 0.5 * h * &*accel;
    *x += h * &*v;
    let eval = model.forces(x, v, tank_end);
    *accel = model.accelerations(&eval.total);
    *v += 0.5 * h * &*accel;
    if !accel.iter().all(|a| a.is_finite()) || !x.iter().all(|a| a.is_finite()) {
        return Err(StepFailure::NonFinite { time: time_end });
    }
    Ok(eval)
}
