//! A stiff low-rank part of the implicit iteration matrix, applied fresh at every step by the
//! Woodbury identity while the rest of the matrix is reused.
//!
//! With the iteration matrix A = A_s + G D Gᵀ (G: 3n × r, D = diag(w), w_j > 0) and the
//! factor of A_s at hand,
//!
//! ```text
//! A⁻¹ b = A_s⁻¹ b − W S⁻¹ Gᵀ A_s⁻¹ b,   W = A_s⁻¹ G,   S = D⁻¹ + Gᵀ W   (r × r)
//! ```
//!
//! (Woodbury 1950; Golub & Van Loan, Matrix Computations, §2.1.4). Forming it costs r
//! solves with A_s's factor and the r × r factorization of S; each Newton solve then costs
//! one solve with A_s and two products with 3n × r matrices.
//!
//! Why: the dilatation moments put k_d ≈ 2e9 Pa on 4 directions an element. Their part of
//! the matrix, c_K k_d Σ Γ_i Γ_iᵀ, dwarfs the rest, and Γ_i (the moments' gradients) turns
//! with the liquid: a matrix formed a few steps back then no longer contracts, and the
//! whole matrix would be formed and factorized again at nearly every step. Forming G is
//! cheap (the moments' gradients at the main points), so the integrator keeps the soft
//! part's factor and takes the stiff part from the current state at every step.
//!
//! With A_s's factor exact, this is the inverse of A_s + G D Gᵀ in exact arithmetic. With a
//! single-precision factor it is the inverse of Ã_s + G D Gᵀ, Ã_s the matrix that factor
//! represents, since W is formed with that same factor; the Newton iterations see the
//! approximation error of Ã_s alone, not amplified by the stiff part.

use crate::linalg::Factorization;
use nalgebra::{DMatrix, DVector, Dyn, LU};

/// The stiff part Σ_j w_j g_j g_jᵀ of an iteration matrix (module doc): its directions g_j
/// (the columns of G, in the iteration matrix's DOF order) and their weights w_j > 0 (the
/// iteration coefficient c_K included).
#[derive(Clone, Debug)]
pub struct LowRankPart {
    pub directions: DMatrix<f64>,
    pub weights: Vec<f64>,
}

/// A⁻¹ = (A_s + G D Gᵀ)⁻¹ from A_s's factor (module doc).
pub struct WoodburySolve {
    kind: Kind,
    /// LU of S = D⁻¹ + Gᵀ A_s⁻¹ G (r × r; symmetric positive definite for a symmetric
    /// definite A_s: D⁻¹ plus the Gram matrix of G in A_s⁻¹'s inner product).
    capacitance: LU<f64, Dyn, Dyn>,
    rank: usize,
}

enum Kind {
    /// A dense Cholesky factor A_s = L Lᵀ: Y = L⁻¹ G, S = D⁻¹ + Yᵀ Y, and
    /// A⁻¹ b = L⁻ᵀ (I − Y S⁻¹ Yᵀ) L⁻¹ b. Forming Y costs half of r solves.
    Split { y: DMatrix<f64> },
    /// Any other factor: W = A_s⁻¹ G (r solves), S = D⁻¹ + Gᵀ W, and
    /// A⁻¹ b = A_s⁻¹ b − W S⁻¹ Gᵀ A_s⁻¹ b.
    Whole { g: DMatrix<f64>, w: DMatrix<f64> },
}

impl WoodburySolve {
    /// Prepares the solves with A_s's `factor` and the stiff `part`; None if S is singular
    /// or a weight is not positive.
    pub fn new(factor: &Factorization, part: LowRankPart) -> Option<Self> {
        let g = part.directions;
        let (kind, mut s) = match factor.dense_cholesky() {
            Some(l) => {
                let y = l.forward_columns(&g);
                // (a product with the transpose copied: matrixmultiply's kernels)
                let s = y.transpose() * &y;
                (Kind::Split { y }, s)
            }
            None => {
                let mut w = g.clone();
                for mut column in w.column_iter_mut() {
                    factor.solve_in_place(column.as_mut_slice());
                }
                let s = g.transpose() * &w;
                (Kind::Whole { g, w }, s)
            }
        };
        for (j, weight) in part.weights.iter().enumerate() {
            if !(*weight > 0.0) {
                return None;
            }
            s[(j, j)] += 1.0 / weight;
        }
        let capacitance = s.lu();
        if !capacitance.is_invertible() {
            return None;
        }
        Some(WoodburySolve { kind, capacitance, rank: part.weights.len() })
    }

    /// Solves A x = b in place.
    pub fn solve_in_place(&self, factor: &Factorization, b: &mut [f64]) {
        match &self.kind {
            Kind::Split { y } => {
                let l = factor.dense_cholesky().expect("the factor Y was formed with");
                l.forward_in_place(b);
                subtract_projection(b, y, y, &self.capacitance);
                l.backward_in_place(b);
            }
            Kind::Whole { g, w } => {
                factor.solve_in_place(b);
                subtract_projection(b, g, w, &self.capacitance);
            }
        }
    }

    /// The rank r of the stiff part.
    pub fn rank(&self) -> usize {
        self.rank
    }
}

/// z −= V S⁻¹ Uᵀ z.
fn subtract_projection(z: &mut [f64], u: &DMatrix<f64>, v: &DMatrix<f64>, s: &LU<f64, Dyn, Dyn>) {
    let zv = nalgebra::DVectorView::from_slice(z, z.len());
    let y: DVector<f64> = s.solve(&u.tr_mul(&zv)).expect("S is invertible (checked)");
    let correction = v * y;
    for (zi, ci) in z.iter_mut().zip(correction.iter()) {
        *zi -= ci;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A⁻¹ b by Woodbury equals the dense solve of A_s + G D Gᵀ, with a stiff part 1e8 times
    /// the soft one (the dilatation moments' ratio at a 10 ms step): on a dense Cholesky
    /// factor (the split form) and on an LU of a clearly nonsymmetric A_s (the whole form).
    #[test]
    fn woodbury_solve_equals_the_dense_solve_of_the_whole_matrix() {
        for skew in [0.0, 0.2] {
            check_woodbury(skew);
        }
    }

    fn check_woodbury(skew: f64) {
        let n = 12;
        let r = 3;
        let a_s = DMatrix::from_fn(n, n, |i, j| {
            let base = 1.0 / (1.0 + (i as f64 - j as f64).abs());
            let base = base + if i < j { skew } else { 0.0 };
            if i == j {
                base + 2.0
            } else {
                base * 0.3
            }
        });
        let g = DMatrix::from_fn(n, r, |i, j| ((i * 7 + j * 3) as f64).sin());
        let weights = vec![1e8, 3e7, 2e8];
        let d = DMatrix::from_diagonal(&DVector::from_vec(weights.clone()));
        let a = &a_s + &g * d * g.transpose();
        let b = DVector::from_fn(n, |i, _| (i as f64).cos());
        let exact = a.clone().lu().solve(&b).unwrap();
        let factor = Factorization::new(a_s, false).unwrap();
        assert_eq!(factor.dense_cholesky().is_some(), skew == 0.0, "the factor of the case");
        let solve = WoodburySolve::new(&factor, LowRankPart { directions: g, weights }).unwrap();
        let mut z = b.clone();
        solve.solve_in_place(&factor, z.as_mut_slice());
        let residual = (&a * &z - &b).norm() / b.norm();
        assert!(residual < 1e-6, "skew {skew}: relative residual {residual:e}");
        let error = (&z - &exact).norm() / exact.norm();
        assert!(error < 1e-6, "relative error {error:e}");
        assert_eq!(solve.rank(), r);
    }

    #[test]
    fn a_weight_that_is_not_positive_is_refused() {
        let factor = Factorization::new(DMatrix::<f64>::identity(3, 3), false).unwrap();
        let part = LowRankPart { directions: DMatrix::from_element(3, 1, 1.0), weights: vec![0.0] };
        assert!(WoodburySolve::new(&factor, part).is_none());
    }
}
