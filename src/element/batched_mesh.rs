//! The internal forces of ALL elements of a mesh for the Full (J − 1) rule in two matrix
//! products per evaluation (the fast path of `Model::forces`).
//!
//! The shape functions are s_a = c_a φ_a(ξ) with c_a = 1, a, b, c for a node's position and
//! its three gradients (shape.rs), so with the parent-domain gradients Φ_q = [∂φ_a/∂ξ_β] at
//! point q (the same for every element) and T_q = diag(1/a, 1/b, 1/c) J_0⁻¹ (per element and
//! point, `QuadraturePoint::parent_map`):
//!
//! ```text
//! ∇_X s = diag(c) Φ_q T_q
//! F_q = ē ∇_X s = F̂_q T_q,             F̂_q = (ē diag(c)) Φ_q
//! Q_ia = Σ_q w (P_q ∇_X sᵀ)_ia = c_a Σ_q Σ_β Φ_q,aβ P̂_q,iβ,   P̂_q = w P_q T_qᵀ
//! ```
//!
//! Stacking the points' Φ side by side (Φ: 32 × 3n_q) and every element's scaled coordinates
//! side by side, both products involve the one constant Φ for the whole mesh:
//!
//! ```text
//! [F̂ᵀ, F̂̇ᵀ]_{q, e} = Φᵀ [diag(c) ēᵀ, diag(c) ė̄ᵀ]_e      (3n_q × 6n_el)
//! [Q̂ᵀ]_e = Φ [P̂ᵀ]_{q, e}                                (32 × 3n_el)
//! ```
//!
//! matrixmultiply packs each operand once per product, so Φ is packed twice per evaluation
//! instead of twice per element, and the products have 6n_el and 3n_el columns instead of 6
//! (measured per element on the default mesh: see docs/performance.md). The per-point stress
//! is `batched::point_stress`, the same as the element kernel's; tested against it and the
//! point loop in `tests.rs`.

use super::batched::point_stress;
use super::brick::BrickElement;
use super::fluid::{ElementForces, FluidMaterial};
use super::quadrature::gauss_cube;
use super::shape::{shape_functions, ShapeGradients};
use super::{ElementCoordinates, SHAPE_FUNCTIONS};
use nalgebra::{DMatrixView, DMatrixViewMut, Matrix3};

/// The constant data of the mesh kernel.
#[derive(Clone, Debug)]
pub struct MeshForceKernel {
    /// Quadrature points per element n_q.
    points: usize,
    /// Φ: ∂φ_a/∂ξ_β of the unit box at the points, 32 × 3n_q column-major (column 3q + β).
    parent: Vec<f64>,
    /// c_a of each element (32 per element).
    scales: Vec<[f64; SHAPE_FUNCTIONS]>,
}

impl MeshForceKernel {
    /// The kernel of the main quadrature of `elements` (n × n × n points, the order every
    /// element was built with).
    pub fn new(elements: &[BrickElement], quadrature: usize) -> Self {
        let pts = gauss_cube(quadrature);
        let mut parent = Vec::with_capacity(SHAPE_FUNCTIONS * 3 * pts.len());
        for (xi, _) in &pts {
            let mut values = [0.0; SHAPE_FUNCTIONS];
            let mut grad = ShapeGradients::zeros();
            shape_functions(*xi, [1.0; 3], &mut values, &mut grad);
            parent.extend_from_slice(grad.as_slice());
        }
        let scales = elements
            .iter()
            .map(|el| {
                let mut c = [1.0; SHAPE_FUNCTIONS];
                for k in 0..super::NODES {
                    for m in 0..3 {
                        c[4 * k + 1 + m] = el.size[m];
                    }
                }
                c
            })
            .collect();
        MeshForceKernel { points: pts.len(), parent, scales }
    }

    /// Internal forces of every element (in the order of `elements`) at coordinates `e` and
    /// rates `edot` (one 3×32 matrix per element).
    pub fn internal_forces(
        &self,
        elements: &[BrickElement],
        mat: &FluidMaterial,
        e: &[ElementCoordinates],
        edot: &[ElementCoordinates],
    ) -> Vec<ElementForces> {
        let nel = elements.len();
        let nq = self.points;
        let rows = 3 * nq;
        let s = SHAPE_FUNCTIONS;
        assert!(e.len() == nel && edot.len() == nel, "one coordinate matrix per element");
        assert!(elements.iter().all(|el| el.points.len() == nq), "every element on the kernel's quadrature");
        // [diag(c) ēᵀ, diag(c) ė̄ᵀ] per element: 32 × 6 n_el
        let mut coords = vec![0.0; s * 6 * nel];
        for (el, block) in coords.chunks_exact_mut(6 * s).enumerate() {
            let c = &self.scales[el];
            for a in 0..s {
                for i in 0..3 {
                    block[a + s * i] = c[a] * e[el][(i, a)];
                    block[a + s * (3 + i)] = c[a] * edot[el][(i, a)];
                }
            }
        }
        // ff[(3q + β) + rows (6 el + i)] = F̂_iβ, column 6 el + 3 + i: the rate
        let mut ff = vec![0.0; rows * 6 * nel];
        {
            let phi_t = DMatrixView::from_slice_with_strides(&self.parent, rows, s, s, 1);
            let b = DMatrixView::from_slice(&coords, s, 6 * nel);
            let mut c = DMatrixViewMut::from_slice(&mut ff, rows, 6 * nel);
            c.gemm(1.0, &phi_t, &b, 0.0);
        }
        // P̂ᵀ stacked: stress[(3q + β) + rows (3 el + i)]; at least six columns (nalgebra hands
        // only products whose every dimension exceeds 5 to matrixmultiply)
        let cols = (3 * nel).max(6);
        let mut stress = vec![0.0; rows * cols];
        let mut out = Vec::with_capacity(nel);
        for (el, brick) in elements.iter().enumerate() {
            let (mut energy, mut volume, mut min_j) = (0.0, 0.0, f64::INFINITY);
            let fcols = &ff[rows * 6 * el..rows * 6 * (el + 1)];
            for (q, p) in brick.points.iter().enumerate() {
                let f_hat = Matrix3::from_fn(|i, b| fcols[3 * q + b + rows * i]);
                let fdot_hat = Matrix3::from_fn(|i, b| fcols[3 * q + b + rows * (3 + i)]);
                let t = &p.parent_map;
                let st = point_stress(mat, &(f_hat * t), &(fdot_hat * t));
                volume += p.weight * st.j;
                min_j = min_j.min(st.j);
                energy += p.weight * st.energy_density;
                let p_hat = p.weight * st.piola * t.transpose();
                for i in 0..3 {
                    for b in 0..3 {
                        stress[3 * q + b + rows * (3 * el + i)] = p_hat[(i, b)];
                    }
                }
            }
            out.push(ElementForces { force: ElementCoordinates::zeros(), energy, volume, min_jacobian: min_j });
        }
        let mut qt = vec![0.0; s * cols];
        {
            let phi = DMatrixView::from_slice(&self.parent, s, rows);
            let sv = DMatrixView::from_slice(&stress, rows, cols);
            let mut c = DMatrixViewMut::from_slice(&mut qt, s, cols);
            c.gemm(1.0, &phi, &sv, 0.0);
        }
        for (el, f) in out.iter_mut().enumerate() {
            let c = &self.scales[el];
            f.force = ElementCoordinates::from_fn(|i, a| c[a] * qt[a + s * (3 * el + i)]);
        }
        out
    }
}
