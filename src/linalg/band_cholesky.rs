//! Blocked band Cholesky factorization A = L Lᵀ of a symmetric positive definite matrix whose
//! nonzeros lie within `b` of the diagonal (|i − j| ≤ b): the Newton iteration matrices of
//! larger meshes. The mesh numbers its nodes so that each couples only to nodes within about
//! (ny+1)(nz+1) + (nz+1) + 1 of its own number (`mesh`), so the 3n×3n matrix has a bandwidth
//! of 12 times that plus 11 whatever nx is, and L has no fill-in outside the band.
//!
//! The band's lower half is stored in panels of `BLOCK` columns, each a dense column-major
//! array of the rows its columns reach (its own columns and the b rows below them); each
//! panel is factorized column by column, then the later panels it overlaps take
//! A₂₂ −= L₂₁ L₂₁ᵀ as one matrix product each (matrixmultiply's SIMD kernels, as in
//! `cholesky`). Work n b (b + BLOCK) multiply-adds instead of the dense n³/3, memory
//! n (b + BLOCK) instead of n².

use super::band_matrix::BandMatrix;
use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut, RealField};

/// Columns per panel.
const BLOCK: usize = 32;

/// The factor L of a band matrix, panel by panel (module doc), in double or single precision.
#[derive(Clone, Debug)]
pub struct BandCholesky {
    n: usize,
    bandwidth: usize,
    factor: Factor,
}

#[derive(Clone, Debug)]
enum Factor {
    Double(Vec<Vec<f64>>),
    Single(Vec<Vec<f32>>),
}

/// The half-bandwidth of A: the largest |i − j| of a nonzero entry a_ij (0 for a diagonal
/// or zero matrix).
pub fn bandwidth(a: &DMatrix<f64>) -> usize {
    let n = a.nrows();
    let mut b = 0;
    for j in 0..n {
        // the lower part of column j from the bottom: its lowest nonzero
        if let Some(i) = (j + b + 1..n).rev().find(|&i| a[(i, j)] != 0.0) {
            b = i - j;
        }
        // row j of the upper part: its rightmost nonzero
        if let Some(i) = (j + b + 1..n).rev().find(|&i| a[(j, i)] != 0.0) {
            b = i - j;
        }
    }
    b
}

/// Rows stored for the panel of columns c0..c0 + w: down to the last row column c0 + w − 1
/// reaches.
fn panel_height(n: usize, bandwidth: usize, c0: usize, w: usize) -> usize {
    (c0 + w + bandwidth).min(n) - c0
}

impl BandCholesky {
    /// The factor of the symmetric part ½(A + Aᵀ) of a matrix whose nonzeros lie within
    /// `bandwidth` of the diagonal ([`bandwidth`]), if ‖A − Aᵀ‖_F ≤ `tolerance` ‖A‖_F and that
    /// part is positive definite; None otherwise. With `single_precision` the factorization
    /// and the solves run in f32 (as `DenseCholesky::of_symmetric_part`).
    pub fn of_symmetric_part(
        a: &DMatrix<f64>,
        bandwidth: usize,
        tolerance: f64,
        single_precision: bool,
    ) -> Option<Self> {
        assert_eq!(a.nrows(), a.ncols(), "BandCholesky: square matrix expected");
        Self::from_entries(a.nrows(), bandwidth, |i, j| a[(i, j)], tolerance, single_precision)
    }

    /// The factor of the symmetric part of a [`BandMatrix`] (of P A Pᵀ in its layout's band
    /// numbering), read from the band storage directly; as [`Self::of_symmetric_part`].
    pub fn of_band_matrix(a: &BandMatrix, tolerance: f64, single_precision: bool) -> Option<Self> {
        Self::from_entries(
            a.order(),
            a.bandwidth(),
            |r, c| a.band_entry(r, c),
            tolerance,
            single_precision,
        )
    }

    /// The factor of the symmetric part of the order-n matrix whose entries `entry` gives
    /// (nonzero only within `bandwidth` of the diagonal).
    fn from_entries(
        n: usize,
        bandwidth: usize,
        entry: impl Fn(usize, usize) -> f64,
        tolerance: f64,
        single_precision: bool,
    ) -> Option<Self> {
        let factor = if single_precision {
            let mut panels =
                band_of_symmetric_part::<f32>(n, bandwidth, &entry, tolerance, |x| x as f32)?;
            factorize(n, bandwidth, &mut panels)?;
            Factor::Single(panels)
        } else {
            let mut panels = band_of_symmetric_part::<f64>(n, bandwidth, &entry, tolerance, |x| x)?;
            factorize(n, bandwidth, &mut panels)?;
            Factor::Double(panels)
        };
        Some(BandCholesky { n, bandwidth, factor })
    }

    /// The half-bandwidth b the factor was built for.
    pub fn bandwidth(&self) -> usize {
        self.bandwidth
    }

    /// Bytes the factor holds.
    pub fn bytes(&self) -> usize {
        match &self.factor {
            Factor::Double(p) => p.iter().map(|x| x.len() * 8).sum(),
            Factor::Single(p) => p.iter().map(|x| x.len() * 4).sum(),
        }
    }

    /// Solves A x = b in place (L y = b, then Lᵀ x = y; in f32 for a single-precision
    /// factor).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        self.substitute(b, 0, solves, solves);
    }

    /// L y = b in place (in f32 for a single-precision factor).
    pub fn forward_in_place(&self, b: &mut [f64]) {
        self.substitute(b, 0, forward_from, forward_from);
    }

    /// Lᵀ x = y in place (in f32 for a single-precision factor).
    pub fn backward_in_place(&self, b: &mut [f64]) {
        self.substitute(b, 0, back_substitution, back_substitution);
    }

    /// Y = L⁻¹ G for the columns of G: each column by forward substitution from the panel of
    /// its first nonzero row on (the rows above stay zero).
    pub fn forward_columns(&self, g: &DMatrix<f64>) -> DMatrix<f64> {
        assert_eq!(g.nrows(), self.n, "BandCholesky::forward_columns: rows");
        let mut y = g.clone();
        for mut column in y.column_iter_mut() {
            let first = column.iter().position(|&v| v != 0.0).unwrap_or(self.n);
            self.substitute(column.as_mut_slice(), first, forward_from, forward_from);
        }
        y
    }

    /// Runs a substitution (from the panel of row `first` on) on b, in f32 for a
    /// single-precision factor.
    fn substitute(
        &self,
        b: &mut [f64],
        first: usize,
        single: Substitution<f32>,
        double: Substitution<f64>,
    ) {
        assert_eq!(b.len(), self.n, "BandCholesky: right-hand side length");
        match &self.factor {
            Factor::Single(panels) => {
                let mut x: Vec<f32> = b.iter().map(|&v| v as f32).collect();
                single(self.n, self.bandwidth, panels, &mut x, first);
                for (bi, xi) in b.iter_mut().zip(&x) {
                    *bi = *xi as f64;
                }
            }
            Factor::Double(panels) => double(self.n, self.bandwidth, panels, b, first),
        }
    }
}

/// The panels (module doc) of the lower band of ½(A + Aᵀ) converted by `cast`, or None if
/// ‖A − Aᵀ‖_F > `tolerance` ‖A‖_F. Entries outside the band must be zero (not checked here:
/// [`bandwidth`] gives the band that holds them all).
fn band_of_symmetric_part<T: RealField + Copy>(
    n: usize,
    bandwidth: usize,
    a: &impl Fn(usize, usize) -> f64,
    tolerance: f64,
    cast: impl Fn(f64) -> T,
) -> Option<Vec<Vec<T>>> {
    let (mut asym, mut total) = (0.0, 0.0);
    let mut panels = Vec::new();
    panels.try_reserve_exact(n.div_ceil(BLOCK)).ok()?;
    for c0 in (0..n).step_by(BLOCK) {
        let w = BLOCK.min(n - c0);
        let h = panel_height(n, bandwidth, c0, w);
        let mut panel = Vec::new();
        panel.try_reserve_exact(h * w).ok()?;
        panel.resize(h * w, T::zero());
        for c in 0..w {
            let j = c0 + c;
            let x = a(j, j);
            total += x * x;
            panel[c + c * h] = cast(x);
            for r in c + 1..h {
                let i = c0 + r;
                let (lower, upper) = (a(i, j), a(j, i));
                total += lower * lower + upper * upper;
                asym += 2.0 * (lower - upper) * (lower - upper);
                panel[r + c * h] = cast(0.5 * (lower + upper));
            }
        }
        panels.push(panel);
    }
    (asym <= tolerance * tolerance * total).then_some(panels)
}

/// Factorizes the panels in place (right-looking, module doc); None unless positive
/// definite (a pivot ≤ 0, or not finite).
fn factorize<T: RealField + Copy>(n: usize, bandwidth: usize, panels: &mut [Vec<T>]) -> Option<()> {
    for p in 0..panels.len() {
        let c0 = p * BLOCK;
        let w = BLOCK.min(n - c0);
        let h = panel_height(n, bandwidth, c0, w);
        // the panel itself, column by column over all its rows
        let panel = &mut panels[p];
        for c in 0..w {
            let d = panel[c + c * h];
            // !(d > 0): rejects NaN too
            if !(d > T::zero()) || !d.is_finite() {
                return None;
            }
            let d = d.sqrt();
            panel[c + c * h] = d;
            let inv = T::one() / d;
            for v in &mut panel[c + 1 + c * h..(c + 1) * h] {
                *v *= inv;
            }
            let (left, right) = panel.split_at_mut((c + 1) * h);
            let lc = &left[c * h..];
            for c2 in c + 1..w {
                let x = lc[c2];
                for (v, l) in right[(c2 - c - 1) * h + c2..(c2 - c) * h].iter_mut().zip(&lc[c2..h])
                {
                    *v -= *l * x;
                }
            }
        }
        // the later panels this one reaches: rows c0 + o.. of L₂₁ times its rows o..o + k
        let (done, rest) = panels.split_at_mut(p + 1);
        let lp = &done[p];
        for (offset, panel) in rest.iter_mut().enumerate() {
            let q0 = c0 + (offset + 1) * BLOCK;
            if q0 >= c0 + h {
                break;
            }
            let wq = BLOCK.min(n - q0);
            let hq = panel_height(n, bandwidth, q0, wq);
            let o = q0 - c0;
            let m = h - o;
            let k = wq.min(m);
            let a = DMatrixView::from_slice_with_strides(&lp[o..], m, w, 1, h);
            let b = DMatrixView::from_slice_with_strides(&lp[o..], k, w, 1, h);
            let mut cv = DMatrixViewMut::from_slice_with_strides_mut(&mut panel[..], m, k, 1, hq);
            cv.gemm(-T::one(), &a, &b.transpose(), T::one());
        }
    }
    Some(())
}

/// A substitution on the factorized panels: (n, bandwidth, panels, b, first row of b that
/// may be nonzero).
type Substitution<T> = fn(usize, usize, &[Vec<T>], &mut [T], usize);

/// L y = b, then Lᵀ x = y in place, on the factorized panels.
fn solves<T: RealField + Copy>(
    n: usize,
    bandwidth: usize,
    panels: &[Vec<T>],
    b: &mut [T],
    _first: usize,
) {
    forward_from(n, bandwidth, panels, b, 0);
    back_substitution(n, bandwidth, panels, b, 0);
}

/// L y = b in place for a b whose rows above `first` are zero (so are y's): from the panel
/// of row `first` on.
fn forward_from<T: RealField + Copy>(
    n: usize,
    bandwidth: usize,
    panels: &[Vec<T>],
    b: &mut [T],
    first: usize,
) {
    for (p, panel) in panels.iter().enumerate().skip(first / BLOCK) {
        let c0 = p * BLOCK;
        let w = BLOCK.min(n - c0);
        let h = panel_height(n, bandwidth, c0, w);
        for c in 0..w {
            let y = b[c0 + c] / panel[c + c * h];
            b[c0 + c] = y;
            for (bi, l) in b[c0 + c + 1..c0 + h].iter_mut().zip(&panel[c + 1 + c * h..(c + 1) * h])
            {
                *bi -= *l * y;
            }
        }
    }
}

/// Lᵀ x = y in place.
fn back_substitution<T: RealField + Copy>(
    n: usize,
    bandwidth: usize,
    panels: &[Vec<T>],
    b: &mut [T],
    _first: usize,
) {
    for (p, panel) in panels.iter().enumerate().rev() {
        let c0 = p * BLOCK;
        let w = BLOCK.min(n - c0);
        let h = panel_height(n, bandwidth, c0, w);
        for c in (0..w).rev() {
            let s = dot(&b[c0 + c + 1..c0 + h], &panel[c + 1 + c * h..(c + 1) * h]);
            b[c0 + c] = (b[c0 + c] - s) / panel[c + c * h];
        }
    }
}

/// Σ x_i y_i over equal-length slices, in `LANES` interleaved partial sums (independent
/// accumulators the compiler keeps in SIMD registers; a single running sum would serialize).
fn dot<T: RealField + Copy>(x: &[T], y: &[T]) -> T {
    const LANES: usize = 8;
    let mut acc = [T::zero(); LANES];
    let (xc, yc) = (x.chunks_exact(LANES), y.chunks_exact(LANES));
    let tail: T =
        xc.remainder().iter().zip(yc.remainder()).fold(T::zero(), |s, (a, b)| s + *a * *b);
    for (a, b) in xc.zip(yc) {
        for k in 0..LANES {
            acc[k] += a[k] * b[k];
        }
    }
    acc.iter().fold(tail, |s, a| s + *a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::DenseCholesky;

    /// A symmetric positive definite matrix of half-bandwidth `b`.
    fn banded_spd(n: usize, b: usize) -> DMatrix<f64> {
        let mut a = DMatrix::from_fn(n, n, |i, j| {
            if i.abs_diff(j) <= b {
                ((i * 7 + j * 7 + i * j) as f64 * 0.37).sin()
            } else {
                0.0
            }
        });
        for i in 0..n {
            a[(i, i)] = 2.0 * b as f64 + 2.0;
        }
        a
    }

    fn solve_error(f: impl Fn(&mut [f64]), a: &DMatrix<f64>) -> f64 {
        let n = a.nrows();
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos()).collect();
        let mut rhs = (a * nalgebra::DVector::from_column_slice(&x)).as_slice().to_vec();
        f(&mut rhs);
        rhs.iter().zip(&x).map(|(s, t)| (s - t).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn bandwidth_is_the_farthest_nonzero_on_either_side() {
        let mut a = banded_spd(40, 3);
        assert_eq!(bandwidth(&a), 3);
        a[(2, 30)] = 1e-300;
        assert_eq!(bandwidth(&a), 28);
        a[(39, 0)] = -1.0;
        assert_eq!(bandwidth(&a), 39);
        assert_eq!(bandwidth(&DMatrix::<f64>::identity(5, 5)), 0);
    }

    #[test]
    fn agrees_with_the_dense_factor_around_the_block_size() {
        for (n, b) in [(1, 0), (5, 2), (31, 4), (32, 31), (33, 7), (64, 40), (97, 33), (200, 70)] {
            let a = banded_spd(n, b);
            let band = BandCholesky::of_symmetric_part(&a, bandwidth(&a), 1e-2, false)
                .expect("positive definite");
            let dense = DenseCholesky::new(a.clone()).expect("positive definite");
            let eb = solve_error(|x| band.solve_in_place(x), &a);
            let ed = solve_error(|x| dense.solve_in_place(x), &a);
            assert!(eb < 1e-12 && ed < 1e-12, "n {n} b {b}: band {eb:e}, dense {ed:e}");
            let single = BandCholesky::of_symmetric_part(&a, bandwidth(&a), 1e-2, true)
                .expect("positive definite");
            let es = solve_error(|x| single.solve_in_place(x), &a);
            assert!(es < 1e-4, "n {n} b {b}: single precision {es:e}");
        }
    }

    #[test]
    fn agrees_with_the_dense_factor_on_assembled_iteration_matrices() {
        use crate::config::{MeshParameters, SimulationConfig};
        use crate::element::iteration::IterationTerms;
        use crate::model::Model;
        use crate::tank::motion::TankKinematics;
        for [nx, ny, nz] in [[1, 1, 1], [1, 3, 2], [3, 2, 2], [2, 2, 3], [4, 1, 1]] {
            let config =
                SimulationConfig { mesh: MeshParameters { nx, ny, nz }, ..Default::default() };
            let model = Model::new(&config).expect("model");
            let x = model.reference_state();
            let v =
                DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| 0.01 * ((i + 3 * j) as f64).sin());
            let zero = DMatrix::zeros(x.nrows(), x.ncols());
            let tank = TankKinematics::at_rest(&[0.0; 6]);
            // the implicit step's matrix (damping: slightly asymmetric) and the static solve's
            let matrices = [
                model.iteration_matrix(&x, &v, &tank, 0.9, 2.7e-5, 5.4e-3, IterationTerms::PENALTY),
                model.iteration_matrix(&x, &zero, &tank, 1.0, 1.0, 0.0, IterationTerms::AT_REST),
            ];
            for a in matrices {
                let b = bandwidth(&a);
                // the mesh's node numbering: neighbours within (ny+1)(nz+1) + (nz+1) + 1 nodes,
                // 12 DOFs per node
                let reach = (ny + 1) * (nz + 1) + (nz + 1) + 1;
                assert!(b <= 12 * reach + 11, "{nx}x{ny}x{nz}: bandwidth {b}");
                let band = BandCholesky::of_symmetric_part(&a, b, 1e-2, false).expect("definite");
                let dense = DenseCholesky::of_symmetric_part(&a, 1e-2, false).expect("definite");
                let n = a.nrows();
                let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
                let (mut xb, mut xd) = (rhs.clone(), rhs);
                band.solve_in_place(&mut xb);
                dense.solve_in_place(&mut xd);
                let scale = xd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let d = xb.iter().zip(&xd).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
                assert!(d <= 1e-10 * scale, "{nx}x{ny}x{nz}: band and dense differ by {d:e}");
            }
        }
    }

    #[test]
    fn band_assembly_equals_the_dense_matrix_and_solves_alike() {
        use crate::config::{MeshParameters, SimulationConfig};
        use crate::element::iteration::IterationTerms;
        use crate::linalg::{Factorization, NewtonMatrix};
        use crate::model::Model;
        use crate::tank::motion::TankKinematics;
        use std::sync::Arc;
        for [nx, ny, nz] in [[1, 1, 1], [1, 3, 2], [3, 2, 2], [2, 4, 1]] {
            let mesh = MeshParameters { nx, ny, nz };
            let config = SimulationConfig { mesh: mesh.clone(), ..Default::default() };
            let mut model = Model::new(&config).expect("model");
            model.newton_layout = Some(Arc::new(Model::band_layout(&mesh)));
            let x = model.reference_state();
            let v =
                DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| 0.01 * ((i + 3 * j) as f64).sin());
            let zero = DMatrix::zeros(x.nrows(), x.ncols());
            let tank = TankKinematics::at_rest(&[0.0; 6]);
            let cases = [
                (&v, 0.9, 2.7e-5, 5.4e-3, IterationTerms::PENALTY, true),
                (&zero, 400.0, 1.0, 0.0, IterationTerms::AT_REST, false),
            ];
            for (vel, c_m, c_k, c_c, terms, single) in cases {
                let dense = model.iteration_matrix(&x, vel, &tank, c_m, c_k, c_c, terms);
                let band =
                    model.newton_matrix(&x, vel, &tank, c_m, c_k, c_c, terms).expect("memory");
                assert!(matches!(band, NewtonMatrix::Band(_)));
                // the same additions in the same order: the same numbers
                assert_eq!(band.to_dense(), dense, "{nx}x{ny}x{nz}");
                let fb = Factorization::new(band, single).expect("regular");
                let fd = Factorization::new(dense, single).expect("regular");
                assert!(fb.is_cholesky() && fd.is_cholesky());
                let n = x.len();
                let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
                let (mut xb, mut xd) = (rhs.clone(), rhs);
                fb.solve_in_place(&mut xb);
                fd.solve_in_place(&mut xd);
                let scale = xd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let d = xb.iter().zip(&xd).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
                let tol = if single { 1e-4 } else { 1e-9 };
                assert!(d <= tol * scale, "{nx}x{ny}x{nz}: band and dense differ by {d:e}");
            }
        }
    }

    #[test]
    fn rejects_asymmetric_indefinite_and_non_finite_matrices() {
        let a = banded_spd(50, 5);
        let b = bandwidth(&a);
        let mut asym = a.clone();
        asym[(10, 12)] += 20.0;
        assert!(BandCholesky::of_symmetric_part(&asym, b, 1e-2, false).is_none());
        let mut indefinite = a.clone();
        indefinite[(40, 40)] = -1.0;
        assert!(BandCholesky::of_symmetric_part(&indefinite, b, 1e-2, false).is_none());
        let mut nan = a.clone();
        nan[(3, 3)] = f64::NAN;
        assert!(BandCholesky::of_symmetric_part(&nan, b, 1e-2, false).is_none());
    }
}
