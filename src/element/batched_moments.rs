//! The gradients Γ_i = ∂m_i/∂ē of every element's dilatation moments (`fluid` module doc) in
//! two matrix products for the whole mesh, on the data of the mesh force kernel
//! (`batched_mesh`, whose module doc has the notation). With F̂_q = (ē diag c) Φ_q,
//! F_q = F̂_q T_q and ∇_X s = diag(c) Φ_q T_q,
//!
//! ```text
//! (Γ_i)_{ka} = Σ_q w φ_i(q) (cof F_q ∇_X sᵀ)_{ka} = c_a Σ_q Σ_β Φ_q,aβ Ĉ_iq,kβ,
//! Ĉ_iq = φ_i(q) w cof F_q T_qᵀ
//! ```
//!
//! so, like the internal force (where P̂ = w P Tᵀ stands in place of Ĉ), the gradients of
//! all elements are Φ times the stacked Ĉᵀ (32 × 12 n_el), after F̂ᵀ = Φᵀ [diag(c) ēᵀ]
//! (3n_q × 3n_el). The per-point algebra is the cofactor and two 3 × 3 products. Tested
//! against the reference loop `fluid::DilatationMoments::at`.

use super::batched_mesh::MeshForceKernel;
use super::brick::{BrickElement, PRESSURE_FUNCTIONS};
use super::fluid::cofactor;
use super::{ElementCoordinates, SHAPE_FUNCTIONS};
use nalgebra::{DMatrixView, DMatrixViewMut, Matrix3, SMatrix};

/// The four Γ_i (3 × 32) of one element.
pub type MomentGradients = [SMatrix<f64, 3, SHAPE_FUNCTIONS>; PRESSURE_FUNCTIONS];

impl MeshForceKernel {
    /// Γ_i of every element at coordinates `e` (module doc), on the main quadrature points.
    pub fn dilatation_gradients(
        &self,
        elements: &[BrickElement],
        e: &[ElementCoordinates],
    ) -> Vec<MomentGradients> {
        let nel = elements.len();
        let nq = self.points;
        let rows = 3 * nq;
        let s = SHAPE_FUNCTIONS;
        let r = 3 * PRESSURE_FUNCTIONS;
        assert_eq!(e.len(), nel, "one coordinate matrix per element");
        // at least six columns (nalgebra hands matrixmultiply only products whose every
        // dimension exceeds 5); the padding stays zero
        let fcols_n = (3 * nel).max(6);
        let mut coords = vec![0.0; s * fcols_n];
        for (el, ex) in e.iter().enumerate() {
            let c = &self.scales[el];
            for a in 0..s {
                for i in 0..3 {
                    coords[a + s * (3 * el + i)] = c[a] * ex[(i, a)];
                }
            }
        }
        // ff[(β n_q + q) + rows (3 el + i)] = F̂_iβ at q
        let mut ff = vec![0.0; rows * fcols_n];
        {
            let phi_t = DMatrixView::from_slice_with_strides(&self.parent, rows, s, s, 1);
            let b = DMatrixView::from_slice(&coords, s, fcols_n);
            let mut c = DMatrixViewMut::from_slice(&mut ff, rows, fcols_n);
            c.gemm(1.0, &phi_t, &b, 0.0);
        }
        // ch[(β n_q + q) + rows (r el + 3 i + k)] = Ĉ_iq,kβ
        let mut ch = vec![0.0; rows * r * nel];
        for (el, brick) in elements.iter().enumerate() {
            let maps = &self.maps[9 * nq * el..9 * nq * (el + 1)];
            for (q, phi) in brick.pressure_basis.iter().enumerate() {
                let f_hat = Matrix3::from_fn(|i, b| ff[b * nq + q + rows * (3 * el + i)]);
                let t = Matrix3::from_fn(|a, b| maps[(3 * a + b) * nq + q]);
                let c_hat = self.weights[el * nq + q] * cofactor(&(f_hat * t)) * t.transpose();
                for (i, phi_i) in phi.iter().enumerate() {
                    for k in 0..3 {
                        for b in 0..3 {
                            ch[b * nq + q + rows * (r * el + 3 * i + k)] = phi_i * c_hat[(k, b)];
                        }
                    }
                }
            }
        }
        let mut gt = vec![0.0; s * r * nel];
        {
            let phi = DMatrixView::from_slice(&self.parent, s, rows);
            let cv = DMatrixView::from_slice(&ch, rows, r * nel);
            let mut out = DMatrixViewMut::from_slice(&mut gt, s, r * nel);
            out.gemm(1.0, &phi, &cv, 0.0);
        }
        (0..nel)
            .map(|el| {
                let c = &self.scales[el];
                std::array::from_fn(|i| {
                    SMatrix::from_fn(|k, a| c[a] * gt[a + s * (r * el + 3 * i + k)])
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::element::brick::straight_box;
    use crate::element::fluid::DilatationMoments;

    /// Three elements of different sizes on curved references, deformed: the batched
    /// gradients equal the reference loop's.
    #[test]
    fn batched_gradients_equal_the_reference_loop() {
        let sizes = [[1.2, 0.8, 0.6], [0.5, 1.7, 0.9], [2.0, 0.4, 1.1]];
        let mut seed = 3u64;
        let mut next = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for q in [3, 4] {
            let mut elements = Vec::new();
            let mut coords = Vec::new();
            for size in sizes {
                let e0 = straight_box(size) + ElementCoordinates::from_fn(|_, _| 0.03 * next());
                let el = BrickElement::new([0; 8], size, &e0, q, true).expect("valid element");
                coords.push(e0 + ElementCoordinates::from_fn(|_, _| 0.05 * next()));
                elements.push(el);
            }
            let kernel = MeshForceKernel::new(&elements, q);
            let batched = kernel.dilatation_gradients(&elements, &coords);
            for (el, (brick, ex)) in elements.iter().zip(&coords).enumerate() {
                let reference = DilatationMoments::at(brick, ex);
                for (i, (fast, slow)) in batched[el].iter().zip(&reference.gamma).enumerate() {
                    let d = (fast - slow).norm() / slow.norm();
                    assert!(d < 1e-13, "q {q} element {el} moment {i}: {d:e}");
                }
            }
        }
    }
}
