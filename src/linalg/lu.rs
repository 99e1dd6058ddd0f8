//! Dense LU factorization with partial pivoting, P A = L U, blocked (right-looking, LAPACK's
//! dgetrf scheme): each panel of `BLOCK` columns is factorized column by column, the block
//! row of U is a unit-lower triangular solve, and the trailing submatrix takes the update
//! A₂₂ −= L₂₁ U₁₂ as one matrix product, which is where the n³/3 multiply-adds are and where
//! matrixmultiply's SIMD kernels pay (examples/timing.rs compares it with nalgebra's
//! unblocked LU). The pivots are the same as the
//! unblocked algorithm's (the panel sees fully updated columns), so the factors agree with
//! nalgebra's to rounding.

use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut};

/// Columns per panel.
const BLOCK: usize = 32;

/// The factors of P A = L U (L unit lower, U upper, stored in one column-major matrix).
#[derive(Clone, Debug)]
pub struct DenseLu {
    n: usize,
    lu: Vec<f64>,
    /// Row interchanges: at step j, rows j and pivots[j] were swapped.
    pivots: Vec<usize>,
}

impl DenseLu {
    /// Factorizes a square matrix; None if a pivot is zero or not finite (singular matrix).
    pub fn new(a: DMatrix<f64>) -> Option<Self> {
        assert_eq!(a.nrows(), a.ncols(), "DenseLu: square matrix expected");
        let n = a.nrows();
        let mut lu: Vec<f64> = a.as_slice().to_vec();
        let mut pivots = vec![0; n];
        factorize(n, &mut lu, &mut pivots)?;
        Some(DenseLu { n, lu, pivots })
    }

    /// Solves A x = b in place.
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let (n, a) = (self.n, &self.lu);
        assert_eq!(b.len(), n, "DenseLu::solve_in_place: length");
        for (j, &p) in self.pivots.iter().enumerate() {
            b.swap(j, p);
        }
        // L y = P b (unit diagonal), column-oriented
        for j in 0..n {
            let y = b[j];
            if y != 0.0 {
                let col = &a[j * n..(j + 1) * n];
                for i in j + 1..n {
                    b[i] -= col[i] * y;
                }
            }
        }
        // U x = y
        for j in (0..n).rev() {
            let col = &a[j * n..(j + 1) * n];
            b[j] /= col[j];
            let x = b[j];
            if x != 0.0 {
                for i in 0..j {
                    b[i] -= col[i] * x;
                }
            }
        }
    }
}

fn factorize(n: usize, a: &mut [f64], pivots: &mut [usize]) -> Option<()> {
    let at = |i: usize, j: usize| i + j * n;
    let mut u12 = vec![0.0; BLOCK * n];
    let mut k0 = 0;
    while k0 < n {
        let kb = BLOCK.min(n - k0);
        let k1 = k0 + kb;
        // panel: columns k0..k1, rows k0..n, unblocked with row swaps over the whole matrix
        for j in k0..k1 {
            let mut p = j;
            let mut best = a[at(j, j)].abs();
            for i in j + 1..n {
                let v = a[at(i, j)].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            // a zero pivot (singular), or NaN/∞ anywhere in the column
            if best == 0.0 || !best.is_finite() {
                return None;
            }
            pivots[j] = p;
            // the swap within the panel now; the other columns take the panel's swaps
            // together once it is done (LAPACK's dlaswp: each column is then walked
            // contiguously instead of each swap striding across all n columns)
            if p != j {
                for c in k0..k1 {
                    a.swap(at(j, c), at(p, c));
                }
            }
            let inv = 1.0 / a[at(j, j)];
            for i in j + 1..n {
                a[at(i, j)] *= inv;
            }
            // rank-1 update of the rest of the panel
            for c in j + 1..k1 {
                let u = a[at(j, c)];
                if u != 0.0 {
                    for i in j + 1..n {
                        a[at(i, c)] -= a[at(i, j)] * u;
                    }
                }
            }
        }
        for c in (0..k0).chain(k1..n) {
            let col = &mut a[c * n..(c + 1) * n];
            for (j, &pivot) in pivots.iter().enumerate().take(k1).skip(k0) {
                col.swap(j, pivot);
            }
        }
        if k1 < n {
            // U₁₂ = L₁₁⁻¹ A₁₂ (unit lower triangular, forward substitution per column)
            for c in k1..n {
                for l in k0..k1 {
                    let u = a[at(l, c)];
                    if u != 0.0 {
                        for i in l + 1..k1 {
                            a[at(i, c)] -= a[at(i, l)] * u;
                        }
                    }
                }
            }
            // A₂₂ −= L₂₁ U₁₂: U₁₂ shares columns with A₂₂, so it is copied (kb·m numbers
            // against the product's kb·m² multiply-adds); L₂₁ lies left of column k1
            let m = n - k1;
            for c in 0..m {
                let src = at(k0, k1 + c);
                u12[c * kb..(c + 1) * kb].copy_from_slice(&a[src..src + kb]);
            }
            let (left, right) = a.split_at_mut(k1 * n);
            let l21 = DMatrixView::from_slice_with_strides(&left[k0 * n + k1..], m, kb, 1, n);
            let u = DMatrixView::from_slice(&u12[..kb * m], kb, m);
            let mut a22 = DMatrixViewMut::from_slice_with_strides_mut(&mut right[k1..], m, m, 1, n);
            a22.gemm(-1.0, &l21, &u, 1.0);
        }
        k0 = k1;
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_matrix(n: usize, seed: u64) -> DMatrix<f64> {
        let mut s = seed;
        DMatrix::from_fn(n, n, |i, j| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let r = ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5;
            r + if i == j { 0.1 } else { 0.0 }
        })
    }

    #[test]
    fn solves_like_nalgebra_for_sizes_around_the_block() {
        for n in [1, 2, 31, 32, 33, 65, 100, 288] {
            let a = test_matrix(n, n as u64);
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let lu = DenseLu::new(a.clone()).expect("regular");
            let mut x = b.clone();
            lu.solve_in_place(&mut x);
            let reference =
                a.clone().lu().solve(&nalgebra::DVector::from_column_slice(&b)).unwrap();
            let residual = &a * nalgebra::DVector::from_column_slice(&x)
                - nalgebra::DVector::from_column_slice(&b);
            let scale = a.norm() * reference.norm();
            assert!(residual.norm() <= 1e-13 * scale, "n {n}: residual {}", residual.norm());
            let diff = (nalgebra::DVector::from_column_slice(&x) - &reference).norm();
            assert!(diff <= 1e-10 * reference.norm(), "n {n}: differs from nalgebra by {diff}");
        }
    }

    #[test]
    fn singular_matrices_are_refused() {
        let mut a = test_matrix(40, 3);
        for i in 0..40 {
            a[(i, 7)] = 0.0;
        }
        assert!(DenseLu::new(a).is_none());
        assert!(DenseLu::new(DMatrix::from_element(3, 3, f64::NAN)).is_none());
    }
}
