//! The internal force of one element for the Full (J − 1) rule with the quadrature points
//! batched into matrix products (the fast path of `fluid::internal_forces`).
//!
//! With Gs = [∇_X s at q]_q (32 × 3n_q, `BrickElement::stacked_gradients`):
//!
//! ```text
//! [F_qᵀ]_q = Gsᵀ ēᵀ,  [Ḟ_qᵀ]_q = Gsᵀ ė̄ᵀ            (3n_q × 3 each)
//! Qᵀ = Σ_q ∇_X s (w P_q)ᵀ = Gs [w P_qᵀ]_q            (32 × 3)
//! ```
//!
//! and the per-point stresses in between are those of `fluid` (penalty p cof F, viscous,
//! shear stabilization). The products run through nalgebra's views, which hand dynamic
//! sizes to matrixmultiply's SIMD kernels. Tested against the point-by-point loop
//! (`fluid::internal_forces_loop`) in `tests.rs`.

use super::brick::BrickElement;
use super::fluid::{cofactor, shear_piola, viscous_piola, ElementForces, FluidMaterial, PointKinematics};
use super::{ElementCoordinates, SHAPE_FUNCTIONS};
use nalgebra::{DMatrixView, DMatrixViewMut, Matrix3};

/// Most quadrature points (4 × 4 × 4).
const MAX_POINTS: usize = 64;

/// The stress of the Full rule at one point.
pub struct PointStress {
    /// First Piola stress P: penalty p cof F, viscous, shear stabilization [Pa].
    pub piola: Matrix3<f64>,
    /// Stored energy density ½k(J − 1)² + W_shear [J/m³].
    pub energy_density: f64,
    /// J = det F.
    pub j: f64,
}

/// P at a point from F and Ḟ (the terms of `fluid`, Full rule: every term at the point).
#[inline]
pub fn point_stress(mat: &FluidMaterial, f: &Matrix3<f64>, fdot: &Matrix3<f64>) -> PointStress {
    let (k, c) = (mat.bulk_modulus, mat.bulk_viscosity);
    let cof = cofactor(f);
    let j = f.column(0).dot(&cof.column(0));
    let jdot = cof.component_mul(fdot).sum();
    let mut piola = (k * (j - 1.0) + c * jdot) * cof;
    let mut energy_density = 0.5 * k * (j - 1.0).powi(2);
    if mat.include_viscous {
        piola += viscous_piola(mat.viscosity, &PointKinematics { f: *f, fdot: *fdot, cof, j, jdot });
    }
    if mat.shear_modulus > 0.0 {
        let (p_shear, w) = shear_piola(mat.shear_modulus, f);
        piola += p_shear;
        energy_density += w;
    }
    PointStress { piola, energy_density, j }
}

/// Internal force for the Full rule (every term at every main point).
pub fn internal_forces_full(el: &BrickElement, mat: &FluidMaterial, e: &ElementCoordinates, edot: &ElementCoordinates) -> ElementForces {
    let nq = el.points.len();
    assert!(nq <= MAX_POINTS, "batched kernel: at most {MAX_POINTS} points");
    let rows = 3 * nq;
    let s = SHAPE_FUNCTIONS;
    let gs = DMatrixView::from_slice(&el.stacked_gradients, s, rows);
    let gs_t = DMatrixView::from_slice_with_strides(&el.stacked_gradients, rows, s, s, 1);
    // [ēᵀ ė̄ᵀ] (32 × 6) and [F_qᵀ Ḟ_qᵀ]_q (3n_q × 6): ff[(3q + α) + rows i] = F_iα at q,
    // ff[(3q + α) + rows (3 + i)] = Ḟ_iα. Six columns, not two products of three: nalgebra
    // hands only products whose every dimension exceeds 5 to matrixmultiply.
    let mut coords = [0.0; SHAPE_FUNCTIONS * 6];
    for a in 0..s {
        for i in 0..3 {
            coords[a + s * i] = e[(i, a)];
            coords[a + s * (3 + i)] = edot[(i, a)];
        }
    }
    let mut ff = [0.0; 6 * 3 * MAX_POINTS];
    {
        let b = DMatrixView::from_slice(&coords, s, 6);
        let mut c = DMatrixViewMut::from_slice(&mut ff[..6 * rows], rows, 6);
        c.gemm(1.0, &gs_t, &b, 0.0);
    }
    // w P_qᵀ stacked (3n_q × 3), padded to six columns (see above)
    let mut stress = [0.0; 6 * 3 * MAX_POINTS];
    let (mut energy, mut volume, mut min_j) = (0.0, 0.0, f64::INFINITY);
    for (q, p) in el.points.iter().enumerate() {
        let f = Matrix3::from_fn(|i, a| ff[3 * q + a + rows * i]);
        let fdot = Matrix3::from_fn(|i, a| ff[3 * q + a + rows * (3 + i)]);
        let s = point_stress(mat, &f, &fdot);
        volume += p.weight * s.j;
        min_j = min_j.min(s.j);
        energy += p.weight * s.energy_density;
        for i in 0..3 {
            for a in 0..3 {
                stress[3 * q + a + rows * i] = p.weight * s.piola[(i, a)];
            }
        }
    }
    let mut qt = [0.0; SHAPE_FUNCTIONS * 6];
    {
        let sv = DMatrixView::from_slice(&stress[..6 * rows], rows, 6);
        let mut c = DMatrixViewMut::from_slice(&mut qt, s, 6);
        c.gemm(1.0, &gs, &sv, 0.0);
    }
    let force = ElementCoordinates::from_fn(|i, a| qt[a + s * i]);
    ElementForces { force, energy, volume, min_jacobian: min_j }
}
