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
//! one solve with A_s and two products with 3n × r matrices. With a Cholesky factor
//! A_s = Pᵀ L Lᵀ P the identity is taken between the two triangular halves, with
//! Y = L⁻¹ P G and S = D⁻¹ + Yᵀ Y: forming it then costs r forward substitutions only.
//!
//! Why: the dilatation moments put k_d ≈ 2e9 Pa on 4 directions an element. Their part of
//! the matrix, c_K k_d Σ Γ_i Γ_iᵀ, dwarfs the rest, and Γ_i (the moments' gradients) turns
//! with the liquid: a matrix formed a few steps back then no longer contracts, and the
//! whole matrix would be formed and factorized again at nearly every step. Forming G is
//! cheap (the moments' gradients at the main points), so the integrator keeps the soft
//! part's factor and takes the stiff part from the current state at every step.
//!
//! With A_s's factor exact, this is the inverse of A_s + G D Gᵀ in exact arithmetic. A
//! single-precision factor (the implicit steps') rounds Y and the solves to about 6e-8, and
//! the stiff part multiplies what that leaves in its directions by its weight against A_s:
//! the solve is then accurate to about 6e-8 times that ratio (1e3–1e4 for the moments at a
//! 10 ms step, so about 1e-4: a Newton matrix only has to contract, the residual is exact).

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
}

enum Kind {
    /// A Cholesky factor A_s = Pᵀ L Lᵀ P (dense, or band in its layout's numbering P):
    /// Y = L⁻¹ P G, S = D⁻¹ + Yᵀ Y, and A⁻¹ b = Pᵀ L⁻ᵀ (I − Y S⁻¹ Yᵀ) L⁻¹ P b. Forming Y costs
    /// half of r solves (less where G's columns start low in the band).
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
        let (kind, mut s) = match factor.cholesky_halves() {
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
        Some(WoodburySolve { kind, capacitance })
    }

    /// Solves A x = b in place.
    pub fn solve_in_place(&self, factor: &Factorization, b: &mut [f64]) {
        match &self.kind {
            Kind::Split { y } => {
                let l = factor.cholesky_halves().expect("the factor Y was formed with");
                l.solve_projected(b, |u| subtract_projection(u, y, y, &self.capacitance));
            }
            Kind::Whole { g, w } => {
                factor.solve_in_place(b);
                subtract_projection(b, g, w, &self.capacitance);
            }
        }
    }

    /// The rank r of the stiff part.
    pub fn rank(&self) -> usize {
        match &self.kind {
            Kind::Split { y } => y.ncols(),
            Kind::Whole { g, .. } => g.ncols(),
        }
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

    use crate::linalg::{BandLayout, BandMatrix, CholeskyHalves};
    use std::sync::Arc;

    /// A⁻¹ b by Woodbury equals the dense solve of A_s + G D Gᵀ, with a stiff part 1e8 times
    /// the soft one (the dilatation moments' ratio at a 10 ms step), on every kind of
    /// factor: a dense Cholesky, a band Cholesky of a dense matrix and of a band matrix in
    /// its layout's numbering (the split form), and an LU of a clearly nonsymmetric A_s (the
    /// whole form). G's columns start at different rows, as an element's moments do.
    #[test]
    fn woodbury_solve_equals_the_dense_solve_of_the_whole_matrix() {
        let dense = |n: usize, skew: f64| {
            DMatrix::from_fn(n, n, |i, j| {
                let base = 1.0 / (1.0 + (i as f64 - j as f64).abs());
                let base = base + if i < j { skew } else { 0.0 };
                if i == j {
                    base + 2.0
                } else {
                    base * 0.3
                }
            })
        };
        let a = dense(12, 0.0);
        check_woodbury(&a, Factorization::new(a.clone(), false).unwrap(), "dense Cholesky");
        let a = dense(12, 0.2);
        check_woodbury(&a, Factorization::new(a.clone(), false).unwrap(), "LU");
        let a =
            dense(200, 0.0).map_with_location(|i, j, v| if i.abs_diff(j) <= 12 { v } else { 0.0 });
        check_woodbury(&a, Factorization::new(a.clone(), true).unwrap(), "band Cholesky, f32");
        let layout = Arc::new(BandLayout::for_grid([3, 2, 2], 12));
        let position = layout.position.clone();
        let near = |i: usize, j: usize| position[i].abs_diff(position[j]) <= layout.bandwidth;
        let a =
            dense(layout.order, 0.0).map_with_location(|i, j, v| if near(i, j) { v } else { 0.0 });
        let mut band = BandMatrix::zeros(layout.clone()).unwrap();
        for j in 0..layout.order {
            for i in 0..layout.order {
                if a[(i, j)] != 0.0 {
                    band.add(i, j, a[(i, j)]);
                }
            }
        }
        let band = crate::linalg::NewtonMatrix::Band(band);
        check_woodbury(&a, Factorization::new(band, false).unwrap(), "layout band Cholesky");
    }

    fn check_woodbury(a_s: &DMatrix<f64>, factor: Factorization, case: &str) {
        let n = a_s.nrows();
        let r = 3;
        let halves = factor.cholesky_halves();
        let kind = match (&factor, &halves) {
            (Factorization::Lu(_), None) => "LU",
            (_, Some(CholeskyHalves::Dense(_))) => "dense Cholesky",
            (_, Some(CholeskyHalves::Band(_, None))) => "band Cholesky, f32",
            (_, Some(CholeskyHalves::Band(_, Some(_)))) => "layout band Cholesky",
            _ => "other",
        };
        assert_eq!(kind, case, "the factor of the case");
        // column j nonzero from row j n/4 on
        let g = DMatrix::from_fn(n, r, |i, j| {
            if i >= j * n / 4 {
                ((i * 7 + j * 3) as f64).sin()
            } else {
                0.0
            }
        });
        // the stiff part 1e8 times the soft one; 1e3 times in single precision, whose
        // rounding in Y and in the solves the stiff part amplifies (module doc)
        let single = case.contains("f32");
        let scale = if single { 1e3 } else { 1e8 };
        let weights = vec![scale, 0.3 * scale, 2.0 * scale];
        let d = DMatrix::from_diagonal(&DVector::from_vec(weights.clone()));
        let a = a_s + &g * d * g.transpose();
        let b = DVector::from_fn(n, |i, _| (i as f64).cos());
        let exact = a.clone().lu().solve(&b).unwrap();
        let solve = WoodburySolve::new(&factor, LowRankPart { directions: g, weights }).unwrap();
        let mut z = b.clone();
        solve.solve_in_place(&factor, z.as_mut_slice());
        let tolerance = if single { 1e-3 } else { 1e-6 };
        let residual = (&a * &z - &b).norm() / b.norm();
        assert!(residual < tolerance, "{case}: relative residual {residual:e}");
        let error = (&z - &exact).norm() / exact.norm();
        assert!(error < tolerance, "{case}: relative error {error:e}");
        assert_eq!(solve.rank(), r);
    }

    #[test]
    fn a_weight_that_is_not_positive_is_refused() {
        let factor = Factorization::new(DMatrix::<f64>::identity(3, 3), false).unwrap();
        let part = LowRankPart { directions: DMatrix::from_element(3, 1, 1.0), weights: vec![0.0] };
        assert!(WoodburySolve::new(&factor, part).is_none());
    }
}
