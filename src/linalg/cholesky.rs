//! Dense Cholesky factorization A = L Lᵀ of a symmetric positive definite matrix, blocked
//! (right-looking, LAPACK's dpotrf scheme, lower triangle): each panel of `BLOCK` columns is
//! factorized column by column over all rows below the diagonal, and the trailing lower
//! triangle takes A₂₂ −= L₂₁ L₂₁ᵀ one block column at a time as matrix products
//! (matrixmultiply's SIMD kernels), so that only the lower half is updated. No pivoting and
//! half the multiply-adds of the LU (n³/3 against 2n³/3), and a third of that again in single
//! precision (`DenseCholesky::of_symmetric_part`; examples/timing.rs times all three).
//!
//! Only the lower triangle of the input is read: the caller passes a symmetric matrix (or
//! decides which symmetric part to factorize, see `integrator::implicit`).

use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, RealField};

/// Columns per panel.
const BLOCK: usize = 32;

/// The factor L of A = L Lᵀ: L in the lower triangle of a column-major n×n array, Lᵀ in
/// its upper triangle, in double or single precision.
#[derive(Clone, Debug)]
pub struct DenseCholesky {
    n: usize,
    factor: Factor,
}

#[derive(Clone, Debug)]
enum Factor {
    Double(Vec<f64>),
    Single(Vec<f32>),
}

impl DenseCholesky {
    /// Factorizes the symmetric matrix whose lower triangle `a` holds, in double precision;
    /// None unless it is positive definite (a pivot ≤ 0, or not finite).
    pub fn new(a: DMatrix<f64>) -> Option<Self> {
        assert_eq!(a.nrows(), a.ncols(), "DenseCholesky: square matrix expected");
        let n = a.nrows();
        let mut l: Vec<f64> = a.as_slice().to_vec();
        factorize(n, &mut l)?;
        Some(DenseCholesky { n, factor: Factor::Double(l) })
    }

    /// The factor of the symmetric part ½(A + Aᵀ), if A is symmetric to within
    /// ‖A − Aᵀ‖_F ≤ `tolerance` ‖A‖_F and that part is positive definite; None otherwise.
    /// One pass over A builds the symmetric part's lower triangle directly in the working
    /// precision (no copy of A, no separate conversion). With `single_precision` the
    /// factorization and the solves run in f32 (the products at twice the SIMD width, half the
    /// memory traffic): the factor of a matrix of condition number κ then solves to a relative
    /// error of about κ · 6e-8, enough for a Newton iteration matrix, which only approximates
    /// the Jacobian (the residual is evaluated in double precision), not for an
    /// ill-conditioned system.
    pub fn of_symmetric_part(
        a: &DMatrix<f64>,
        tolerance: f64,
        single_precision: bool,
    ) -> Option<Self> {
        assert_eq!(a.nrows(), a.ncols(), "DenseCholesky: square matrix expected");
        let n = a.nrows();
        let factor = if single_precision {
            let mut l = symmetric_part::<f32>(a, tolerance, |x| x as f32)?;
            factorize(n, &mut l)?;
            Factor::Single(l)
        } else {
            let mut l = symmetric_part::<f64>(a, tolerance, |x| x)?;
            factorize(n, &mut l)?;
            Factor::Double(l)
        };
        Some(DenseCholesky { n, factor })
    }

    /// Solves A x = b in place (L y = b, then Lᵀ x = y; in f32 for a single-precision
    /// factor, see `of_symmetric_part`).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        self.substitute(b, triangular_solves, triangular_solves);
    }

    /// L y = b in place (in f32 for a single-precision factor).
    pub fn forward_in_place(&self, b: &mut [f64]) {
        self.substitute(b, forward_substitution, forward_substitution);
    }

    /// Lᵀ x = y in place (in f32 for a single-precision factor).
    pub fn backward_in_place(&self, b: &mut [f64]) {
        self.substitute(b, back_substitution, back_substitution);
    }

    /// Runs a substitution on b, in f32 for a single-precision factor.
    fn substitute(
        &self,
        b: &mut [f64],
        single: fn(usize, &[f32], &mut [f32]),
        double: fn(usize, &[f64], &mut [f64]),
    ) {
        match &self.factor {
            Factor::Single(l) => {
                let mut x: Vec<f32> = b.iter().map(|&v| v as f32).collect();
                single(self.n, l, &mut x);
                for (bi, xi) in b.iter_mut().zip(&x) {
                    *bi = *xi as f64;
                }
            }
            Factor::Double(l) => double(self.n, l, b),
        }
    }

    /// Y = L⁻¹ G for the columns of G (n × r), blocked: the diagonal block of `BLOCK`
    /// columns by substitution on every column of G, then the rows below take
    /// Y₂ −= L₂₁ Y₁ as one matrix product (matrixmultiply's kernels), in the factor's
    /// precision.
    pub fn forward_columns(&self, g: &DMatrix<f64>) -> DMatrix<f64> {
        assert_eq!(g.nrows(), self.n, "DenseCholesky::forward_columns: rows");
        match &self.factor {
            Factor::Single(l) => {
                let mut y = g.map(|v| v as f32);
                forward_block(self.n, l, &mut y);
                y.map(|v| v as f64)
            }
            Factor::Double(l) => {
                let mut y = g.clone();
                forward_block(self.n, l, &mut y);
                y
            }
        }
    }
}

/// L Y = B in place for the columns of `b` (see [`DenseCholesky::forward_columns`]).
fn forward_block<T: RealField + Copy>(n: usize, l: &[T], b: &mut DMatrix<T>) {
    let r = b.ncols();
    let lv = DMatrixView::from_slice(l, n, n);
    let mut rows = vec![T::zero(); BLOCK * r];
    let mut j = 0;
    while j < n {
        let w = BLOCK.min(n - j);
        // the diagonal block's substitution on a row-major copy of its rows (the right-hand
        // sides contiguous, so that the updates run along them)
        for row in 0..w {
            for k in 0..r {
                rows[row * r + k] = b[(j + row, k)];
            }
        }
        for c in 0..w {
            let pivot = lv[(j + c, j + c)];
            let (done, rest) = rows.split_at_mut((c + 1) * r);
            let y = &mut done[c * r..];
            for v in y.iter_mut() {
                *v /= pivot;
            }
            for (row, target) in rest.chunks_exact_mut(r).take(w - c - 1).enumerate() {
                let factor = lv[(j + c + 1 + row, j + c)];
                for (t, v) in target.iter_mut().zip(y.iter()) {
                    *t -= factor * *v;
                }
            }
        }
        for row in 0..w {
            for k in 0..r {
                b[(j + row, k)] = rows[row * r + k];
            }
        }
        if j + w < n {
            let (top, mut bottom) = b.rows_range_pair_mut(j..j + w, j + w..n);
            bottom.gemm(-T::one(), &lv.view((j + w, j), (n - j - w, w)), &top, T::one());
        }
        j += w;
    }
}

/// The lower triangle of ½(A + Aᵀ) (column-major n×n, upper triangle zero) converted by
/// `cast`, or None if ‖A − Aᵀ‖_F > `tolerance` ‖A‖_F.
fn symmetric_part<T: RealField + Copy>(
    a: &DMatrix<f64>,
    tolerance: f64,
    cast: impl Fn(f64) -> T,
) -> Option<Vec<T>> {
    let n = a.nrows();
    let mut out = vec![T::zero(); n * n];
    let (mut asym, mut total) = (0.0, 0.0);
    for j in 0..n {
        let x = a[(j, j)];
        total += x * x;
        out[j + j * n] = cast(x);
        for i in j + 1..n {
            let (lower, upper) = (a[(i, j)], a[(j, i)]);
            total += lower * lower + upper * upper;
            asym += 2.0 * (lower - upper) * (lower - upper);
            out[i + j * n] = cast(0.5 * (lower + upper));
        }
    }
    (asym <= tolerance * tolerance * total).then_some(out)
}

/// Columns per step of the blocked triangular solves.
const SOLVE_BLOCK: usize = 4;

/// L y = b, then Lᵀ x = y in place, for the factor layout of [`DenseCholesky`]; blocked: four
/// columns at a time update the rest of b in one pass (b is read and written once per four
/// columns instead of once per column). The plain column loop
/// [`triangular_solves_plain`] is the reference it is tested against.
// Index loops: the substitutions read as their formulas, b[r] −= L[r, c] y[c].
#[allow(clippy::needless_range_loop)]
fn triangular_solves<T: RealField + Copy>(n: usize, l: &[T], b: &mut [T]) {
    forward_substitution(n, l, b);
    back_substitution(n, l, b);
}

/// L y = b in place (the first half of [`triangular_solves`]).
#[allow(clippy::needless_range_loop)]
fn forward_substitution<T: RealField + Copy>(n: usize, l: &[T], b: &mut [T]) {
    assert_eq!(b.len(), n, "DenseCholesky: right-hand side length");
    assert_eq!(l.len(), n * n, "DenseCholesky: factor size");
    let col = |j: usize| &l[j * n..(j + 1) * n];
    // L y = b: the diagonal block of columns j..j+4 by substitution, then
    // b[j+4..] −= L[j+4.., j..j+4] y[j..j+4]
    let mut j = 0;
    while j + SOLVE_BLOCK <= n {
        for c in j..j + SOLVE_BLOCK {
            b[c] /= col(c)[c];
            let y = b[c];
            for r in c + 1..j + SOLVE_BLOCK {
                b[r] -= col(c)[r] * y;
            }
        }
        let (y0, y1, y2, y3) = (b[j], b[j + 1], b[j + 2], b[j + 3]);
        let below = j + SOLVE_BLOCK;
        let (c0, c1, c2, c3) =
            (&col(j)[below..], &col(j + 1)[below..], &col(j + 2)[below..], &col(j + 3)[below..]);
        for ((((bi, &a0), &a1), &a2), &a3) in b[below..].iter_mut().zip(c0).zip(c1).zip(c2).zip(c3)
        {
            *bi -= a0 * y0 + a1 * y1 + a2 * y2 + a3 * y3;
        }
        j = below;
    }
    for c in j..n {
        b[c] /= col(c)[c];
        let y = b[c];
        for r in c + 1..n {
            b[r] -= col(c)[r] * y;
        }
    }
}

/// Lᵀ x = y in place (the second half of [`triangular_solves`]).
#[allow(clippy::needless_range_loop)]
fn back_substitution<T: RealField + Copy>(n: usize, l: &[T], b: &mut [T]) {
    assert_eq!(b.len(), n, "DenseCholesky: right-hand side length");
    assert_eq!(l.len(), n * n, "DenseCholesky: factor size");
    let col = |j: usize| &l[j * n..(j + 1) * n];
    // Lᵀ x = y on the upper triangle (which holds Lᵀ), from the last column: the tail that
    // does not fill a block first, then blocks of four columns j0..j0+4: their diagonal block
    // by back substitution, then b[..j0] −= Lᵀ[..j0, j0..j0+4] x[j0..j0+4]
    let blocks = n / SOLVE_BLOCK;
    for c in (blocks * SOLVE_BLOCK..n).rev() {
        b[c] /= col(c)[c];
        let x = b[c];
        for r in 0..c {
            b[r] -= col(c)[r] * x;
        }
    }
    for k in (0..blocks).rev() {
        let j0 = k * SOLVE_BLOCK;
        for c in (j0..j0 + SOLVE_BLOCK).rev() {
            b[c] /= col(c)[c];
            let x = b[c];
            for r in j0..c {
                b[r] -= col(c)[r] * x;
            }
        }
        let (x0, x1, x2, x3) = (b[j0], b[j0 + 1], b[j0 + 2], b[j0 + 3]);
        let (c0, c1, c2, c3) =
            (&col(j0)[..j0], &col(j0 + 1)[..j0], &col(j0 + 2)[..j0], &col(j0 + 3)[..j0]);
        for ((((bi, &a0), &a1), &a2), &a3) in b[..j0].iter_mut().zip(c0).zip(c1).zip(c2).zip(c3) {
            *bi -= a0 * x0 + a1 * x1 + a2 * x2 + a3 * x3;
        }
    }
}

/// The plain column-by-column substitutions (L y = b, then Lᵀ x = y): the reference of
/// [`triangular_solves`].
#[cfg(test)]
fn triangular_solves_plain<T: RealField + Copy>(n: usize, l: &[T], b: &mut [T]) {
    for j in 0..n {
        let col = &l[j * n..(j + 1) * n];
        b[j] /= col[j];
        let y = b[j];
        for (bi, li) in b[j + 1..].iter_mut().zip(&col[j + 1..]) {
            *bi -= *li * y;
        }
    }
    for j in (0..n).rev() {
        let col = &l[j * n..(j + 1) * n];
        b[j] /= col[j];
        let x = b[j];
        for (bi, ui) in b[..j].iter_mut().zip(&col[..j]) {
            *bi -= *ui * x;
        }
    }
}

/// L in the lower triangle of `a` (column-major n×n), then Lᵀ copied into the upper one so
/// that both solves walk columns contiguously.
fn factorize<T: RealField + Copy>(n: usize, a: &mut [T]) -> Option<()> {
    factorize_lower(n, a)?;
    for j in 0..n {
        for i in j + 1..n {
            a[j + i * n] = a[i + j * n];
        }
    }
    Some(())
}

fn factorize_lower<T: RealField + Copy>(n: usize, a: &mut [T]) -> Option<()> {
    let at = |i: usize, j: usize| i + j * n;
    let zero = T::zero();
    let one = T::one();
    let mut k0 = 0;
    while k0 < n {
        let kb = BLOCK.min(n - k0);
        let k1 = k0 + kb;
        // panel: columns k0..k1, rows j..n (the diagonal block and L₂₁ together)
        for j in k0..k1 {
            let d = a[at(j, j)];
            if !(d > zero) || !d.is_finite() {
                return None;
            }
            let d = d.sqrt();
            a[at(j, j)] = d;
            let inv = one / d;
            for i in j + 1..n {
                a[at(i, j)] *= inv;
            }
            for c in j + 1..k1 {
                let lcj = a[at(c, j)];
                if lcj != zero {
                    let (left, right) = a.split_at_mut(c * n);
                    let src = &left[j * n + c..j * n + n];
                    let dst = &mut right[c..n];
                    for (x, y) in dst.iter_mut().zip(src) {
                        *x -= *y * lcj;
                    }
                }
            }
        }
        // trailing lower triangle, block column by block column:
        // A[cb.., cb..cb+w] −= L₂₁[cb.., :] L₂₁[cb..cb+w, :]ᵀ
        if k1 < n {
            let (left, right) = a.split_at_mut(k1 * n);
            let mut cb = k1;
            while cb < n {
                let w = BLOCK.min(n - cb);
                let m = n - cb;
                let l_rows =
                    DMatrixView::from_slice_with_strides(&left[k0 * n + cb..], m, kb, 1, n);
                let l_block_t =
                    DMatrixView::from_slice_with_strides(&left[k0 * n + cb..], kb, w, n, 1);
                let start = (cb - k1) * n + cb;
                let mut c =
                    DMatrixViewMut::from_slice_with_strides_mut(&mut right[start..], m, w, 1, n);
                c.gemm(-one, &l_rows, &l_block_t, one);
                cb += w;
            }
        }
        k0 = k1;
    }
    Some(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A symmetric positive definite test matrix of size n (pseudo-random, diagonally
    /// weighted).
    fn spd(n: usize) -> DMatrix<f64> {
        let b = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 13) as f64 * 0.37).sin());
        &b * b.transpose() + DMatrix::identity(n, n) * (n as f64 * 0.1)
    }

    #[test]
    fn factors_and_solves_around_the_block_size() {
        for n in [1, 5, 31, 32, 33, 64, 100, 288] {
            let a = spd(n);
            let chol = DenseCholesky::new(a.clone()).expect("positive definite");
            // the factor agrees with nalgebra's
            let reference = a.clone().cholesky().expect("nalgebra: positive definite").l();
            let Factor::Double(raw) = &chol.factor else { panic!("double precision expected") };
            let l = DMatrix::from_fn(n, n, |i, j| if i >= j { raw[i + j * n] } else { 0.0 });
            assert!((&l - &reference).norm() <= 1e-12 * reference.norm(), "n {n}: factor");
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).cos()).collect();
            let b = &a * nalgebra::DVector::from_column_slice(&x);
            let mut sol = b.as_slice().to_vec();
            chol.solve_in_place(&mut sol);
            let err: f64 = sol.iter().zip(&x).map(|(s, t)| (s - t).powi(2)).sum::<f64>().sqrt();
            assert!(err <= 1e-9 * (n as f64).sqrt(), "n {n}: solve error {err:e}");
        }
    }

    #[test]
    fn single_precision_solves_are_accurate_to_the_condition_number() {
        for n in [7, 64, 288] {
            let a = spd(n);
            let double = DenseCholesky::new(a.clone()).unwrap();
            let single = DenseCholesky::of_symmetric_part(&a, 0.0, true).unwrap();
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.9).sin() * 1e4).collect();
            let (mut xd, mut xs) = (b.clone(), b.clone());
            double.solve_in_place(&mut xd);
            single.solve_in_place(&mut xs);
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let diff: Vec<f64> = xd.iter().zip(&xs).map(|(d, s)| d - s).collect();
            let eig = nalgebra::SymmetricEigen::new(a).eigenvalues;
            let cond = eig.max() / eig.min();
            let rel = norm(&diff) / norm(&xd);
            assert!(
                rel > 0.0 && rel < 1e-6 * cond,
                "n {n}: relative difference {rel:e}, cond {cond:e}"
            );
        }
    }

    #[test]
    fn blocked_solves_match_the_plain_substitutions() {
        for n in [1, 3, 4, 5, 8, 31, 32, 33, 100, 287, 288] {
            let a = spd(n);
            let chol = DenseCholesky::new(a.clone()).unwrap();
            let Factor::Double(l) = &chol.factor else { panic!("double precision expected") };
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin() * 1e3).collect();
            let (mut fast, mut plain) = (b.clone(), b.clone());
            triangular_solves(n, l, &mut fast);
            triangular_solves_plain(n, l, &mut plain);
            let scale = plain.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (f, p) in fast.iter().zip(&plain) {
                assert!((f - p).abs() <= 1e-12 * scale, "n {n}: {f} vs {p}");
            }
            // and in single precision
            let single = DenseCholesky::of_symmetric_part(&a, 0.0, true).unwrap();
            let Factor::Single(l32) = &single.factor else { panic!("single precision expected") };
            let b32: Vec<f32> = b.iter().map(|&x| x as f32).collect();
            let (mut fast, mut plain) = (b32.clone(), b32);
            triangular_solves(n, l32, &mut fast);
            triangular_solves_plain(n, l32, &mut plain);
            let scale = plain.iter().fold(0.0f32, |m, x| m.max(x.abs()));
            for (f, p) in fast.iter().zip(&plain) {
                assert!((f - p).abs() <= 1e-4 * scale, "n {n} (f32): {f} vs {p}");
            }
        }
    }

    #[test]
    fn reads_only_the_lower_triangle() {
        let n = 70;
        let a = spd(n);
        let mut garbage = a.clone();
        for j in 1..n {
            for i in 0..j {
                garbage[(i, j)] = 1e3 * (i + j) as f64;
            }
        }
        let (c1, c2) = (DenseCholesky::new(a).unwrap(), DenseCholesky::new(garbage).unwrap());
        let lower = |c: &DenseCholesky| {
            let Factor::Double(raw) = &c.factor else { panic!("double precision expected") };
            (0..n)
                .flat_map(|j| (j..n).map(move |i| (i, j)))
                .map(|(i, j)| raw[i + j * n])
                .collect::<Vec<_>>()
        };
        assert_eq!(lower(&c1), lower(&c2));
    }

    #[test]
    fn indefinite_and_non_finite_matrices_are_rejected() {
        let mut a = spd(40);
        a[(20, 20)] = -1e3;
        assert!(DenseCholesky::new(a).is_none());
        let mut b = spd(40);
        b[(35, 3)] = f64::NAN;
        assert!(DenseCholesky::new(b).is_none());
    }
}
