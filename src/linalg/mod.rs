//! Linear algebra the solver needs beyond nalgebra:
//! - [`SymmetricBandedCholesky`]: the scalar mass matrix M̄, factorized once;
//! - [`DenseCholesky`]: the symmetric iteration matrices (implicit steps, static solve), a
//!   blocked Cholesky with the trailing updates as matrix products;
//! - [`BandCholesky`]: the same for the iteration matrices of larger meshes, whose nonzeros
//!   lie in a band much narrower than the matrix (work n b², memory n b);
//! - [`BandMatrix`] with its [`BandLayout`]: the Newton matrices of larger meshes, assembled
//!   in band storage directly (memory n (2b + 1)), factorized by [`BandCholesky`] or, when
//!   that fails, by the band LU [`BandLu`];
//! - [`DenseLu`]: the implicit integrator's iteration matrix, a blocked LU whose trailing
//!   updates are matrix products (matrixmultiply's SIMD kernels, chosen at run time);
//! - [`gemm_a_bt`]: C = βC + α A Bᵀ on column-major slices, the product the element
//!   iteration matrices use.

mod band_cholesky;
mod band_matrix;
mod banded;
mod cholesky;
mod lu;

pub use band_cholesky::{bandwidth, BandCholesky};
pub use band_matrix::{BandLayout, BandLu, BandMatrix};
pub use banded::SymmetricBandedCholesky;
pub use cholesky::DenseCholesky;
pub use lu::DenseLu;

use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut};
use std::sync::Arc;

/// Largest relative asymmetry ‖A − Aᵀ‖_F / ‖A‖_F for which [`Factorization`] factorizes the
/// symmetric part instead of A. The implicit iteration matrix is symmetric but for the
/// penalty damping's c_K c G Ġᵀ term (and contact damping or friction, off by default):
/// 1.2e-3 in the lateral scene at t = 2.5 s; the static solve's matrix is symmetric.
pub const SYMMETRY_TOLERANCE: f64 = 1e-2;

/// Largest ratio of the half-bandwidth b (plus one panel) to the order n for which
/// [`Factorization`] takes the band Cholesky instead of the dense one: the band factor
/// does n b (b + 32) multiply-adds against the dense n³/3 at a similar rate; below this
/// ratio its factorization is faster and its solves about as fast (measured crossover:
/// docs/performance.md; the default 1×3×2 mesh, at 0.82, stays dense).
pub const BAND_FRACTION: f64 = 0.7;

/// Largest ratio of (b + 32) to n for which the model assembles its Newton matrices in band
/// storage (`Model::newton_layout`) rather than dense. Below [`BAND_FRACTION`] the band
/// factor is already faster, but at the default 1×3×2 mesh (0.52) the gain is within the
/// noise (examples/band_newton.rs: 0.36 against 0.50 ms in f64, 0.28 against 0.33 ms in f32,
/// assembly alike), and the dense path keeps that mesh's results bit-identical; twice as fine
/// in every direction (2×6×4, 0.22) the band factor is 6× faster in f64 and 4× in f32.
pub const BAND_LAYOUT_FRACTION: f64 = 0.5;

/// Whether the Newton matrices of order n and half-bandwidth b (in the model's band layout)
/// are assembled and factorized in band storage ([`BAND_LAYOUT_FRACTION`]).
pub fn prefers_band_layout(n: usize, bandwidth: usize) -> bool {
    ((bandwidth + 32) as f64) < BAND_LAYOUT_FRACTION * n as f64
}

/// Whether a matrix of order n and half-bandwidth b is factorized as a band matrix.
pub fn prefers_band(n: usize, bandwidth: usize) -> bool {
    ((bandwidth + 32) as f64) < BAND_FRACTION * n as f64
}

/// The memory of a Newton matrix could not be had: its size \[bytes\].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OutOfMemory {
    pub bytes: u64,
}

/// A Newton matrix as assembled: dense (small meshes, where the dense factorization is as
/// fast) or in band storage ([`BandMatrix`], `Model::newton_matrix` chooses).
#[derive(Clone, Debug, PartialEq)]
pub enum NewtonMatrix {
    Dense(DMatrix<f64>),
    Band(BandMatrix),
}

impl From<DMatrix<f64>> for NewtonMatrix {
    fn from(a: DMatrix<f64>) -> Self {
        NewtonMatrix::Dense(a)
    }
}

impl NewtonMatrix {
    /// Order n.
    pub fn order(&self) -> usize {
        match self {
            NewtonMatrix::Dense(a) => a.nrows(),
            NewtonMatrix::Band(a) => a.order(),
        }
    }

    /// self += α other; both of the same storage (and layout).
    pub fn add_scaled(&mut self, alpha: f64, other: &NewtonMatrix) {
        match (self, other) {
            (NewtonMatrix::Dense(a), NewtonMatrix::Dense(b)) => {
                if alpha == 1.0 {
                    *a += b;
                } else if alpha == -1.0 {
                    *a -= b;
                } else {
                    *a += b * alpha;
                }
            }
            (NewtonMatrix::Band(a), NewtonMatrix::Band(b)) => a.add_scaled(alpha, b),
            _ => panic!("NewtonMatrix::add_scaled: dense and band matrices mixed"),
        }
    }

    /// The dense matrix (original numbering).
    pub fn to_dense(&self) -> DMatrix<f64> {
        match self {
            NewtonMatrix::Dense(a) => a.clone(),
            NewtonMatrix::Band(a) => a.to_dense(),
        }
    }
}

/// A factorized iteration matrix for the Newton iterations: the Cholesky factor of the
/// symmetric part ½(A + Aᵀ) when A is symmetric to within [`SYMMETRY_TOLERANCE`] and that
/// part is positive definite (half the work of an LU, `cholesky`), else the LU of A.
/// A dense A: the Cholesky factor is a band one ([`BandCholesky`]) when the nonzeros lie in a
/// band narrow enough for it to be faster ([`prefers_band`]), else a dense one; the LU is
/// dense. A [`BandMatrix`]: the band Cholesky of its storage, else the band LU
/// ([`BandLu`]); nothing dense. A Newton matrix only has to be close to the Jacobian: the
/// symmetric part of a nearly symmetric one contracts as well (4 s lateral scene: see
/// examples/timing.rs), and the secant updates of `integrator::implicit` correct for the rest.
#[derive(Clone, Debug)]
pub enum Factorization {
    Cholesky(DenseCholesky),
    Band(BandCholesky),
    Lu(DenseLu),
    /// The band Cholesky of a [`BandMatrix`], in its layout's numbering.
    LayoutCholesky(BandCholesky, Arc<BandLayout>),
    /// The band LU of a [`BandMatrix`], in its layout's numbering.
    LayoutLu(BandLu, Arc<BandLayout>),
}

impl Factorization {
    /// Factorizes A (see the type); None if A is singular. With `single_precision` a
    /// Cholesky factorization and its solves run in f32 (`DenseCholesky::of_symmetric_part`):
    /// for the implicit steps, whose matrix is well conditioned (c_M M dominates; about three
    /// times faster than f64, examples/timing.rs); the static solve's K is not.
    pub fn new(a: impl Into<NewtonMatrix>, single_precision: bool) -> Option<Self> {
        Self::with_band_lu(a, single_precision, true)
    }

    /// [`Factorization::new`], but a [`BandMatrix`] whose symmetric part is not positive
    /// definite (in f32 nor in f64) gets its band LU only with `band_lu`, else None. The band
    /// LU is unblocked and costs about 2 n b² flops at a fraction of the Cholesky's rate: on
    /// an 8×8×8 mesh (n = 8748, b = 1103) 40 s against 0.2 s, so the implicit integrator
    /// rather retries the step shorter, where c_M M makes the matrix definite, and takes the
    /// LU only at its shortest step.
    pub fn with_band_lu(
        a: impl Into<NewtonMatrix>,
        single_precision: bool,
        band_lu: bool,
    ) -> Option<Self> {
        let a = match a.into() {
            NewtonMatrix::Dense(a) => return Self::of_dense(a, single_precision),
            NewtonMatrix::Band(a) => a,
        };
        let layout = a.layout().clone();
        if let Some(c) = BandCholesky::of_band_matrix(&a, SYMMETRY_TOLERANCE, single_precision) {
            return Some(Factorization::LayoutCholesky(c, layout));
        }
        if single_precision {
            // a definite matrix whose f32 pivots lost their precision
            if let Some(c) = BandCholesky::of_band_matrix(&a, SYMMETRY_TOLERANCE, false) {
                return Some(Factorization::LayoutCholesky(c, layout));
            }
        }
        if !band_lu {
            return None;
        }
        BandLu::new(&a).map(|lu| Factorization::LayoutLu(lu, layout))
    }

    /// The Cholesky factor of A's symmetric part only (dense, or band for a [`BandMatrix`]):
    /// None unless A is nearly symmetric and that part is positive definite. For the static
    /// solve, whose Newton matrix must be definite to give a descent direction.
    pub fn definite(a: &NewtonMatrix) -> Option<Self> {
        match a {
            NewtonMatrix::Dense(a) => {
                DenseCholesky::of_symmetric_part(a, SYMMETRY_TOLERANCE, false)
                    .map(Factorization::Cholesky)
            }
            NewtonMatrix::Band(a) => BandCholesky::of_band_matrix(a, SYMMETRY_TOLERANCE, false)
                .map(|c| Factorization::LayoutCholesky(c, a.layout().clone())),
        }
    }

    fn of_dense(a: DMatrix<f64>, single_precision: bool) -> Option<Self> {
        assert_eq!(a.nrows(), a.ncols(), "Factorization: square matrix expected");
        let b = bandwidth(&a);
        if prefers_band(a.nrows(), b) {
            if let Some(c) =
                BandCholesky::of_symmetric_part(&a, b, SYMMETRY_TOLERANCE, single_precision)
            {
                return Some(Factorization::Band(c));
            }
        } else if let Some(c) =
            DenseCholesky::of_symmetric_part(&a, SYMMETRY_TOLERANCE, single_precision)
        {
            return Some(Factorization::Cholesky(c));
        }
        DenseLu::new(a).map(Factorization::Lu)
    }

    /// Solves A x = b in place (with the symmetric part for a Cholesky factor).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        match self {
            Factorization::Cholesky(c) => c.solve_in_place(b),
            Factorization::Band(c) => c.solve_in_place(b),
            Factorization::Lu(lu) => lu.solve_in_place(b),
            Factorization::LayoutCholesky(c, layout) => {
                permuted_solve(layout, b, |x| c.solve_in_place(x))
            }
            Factorization::LayoutLu(lu, layout) => {
                permuted_solve(layout, b, |x| lu.solve_in_place(x))
            }
        }
    }

    /// The two triangular halves of a Cholesky factorization (None for an LU): their
    /// separate solves serve the Woodbury solve of `integrator::low_rank`.
    pub fn cholesky_halves(&self) -> Option<CholeskyHalves<'_>> {
        match self {
            Factorization::Cholesky(c) => Some(CholeskyHalves::Dense(c)),
            Factorization::Band(c) => Some(CholeskyHalves::Band(c, None)),
            Factorization::LayoutCholesky(c, layout) => Some(CholeskyHalves::Band(c, Some(layout))),
            Factorization::Lu(_) | Factorization::LayoutLu(..) => None,
        }
    }

    /// Whether the symmetric part was factorized.
    pub fn is_cholesky(&self) -> bool {
        matches!(
            self,
            Factorization::Cholesky(_) | Factorization::Band(_) | Factorization::LayoutCholesky(..)
        )
    }
}

/// The factor L of A = Pᵀ L Lᵀ P (P the band layout's numbering, or none), for the solves
/// x = A⁻¹ b taken in two halves.
pub enum CholeskyHalves<'a> {
    Dense(&'a DenseCholesky),
    Band(&'a BandCholesky, Option<&'a BandLayout>),
}

impl CholeskyHalves<'_> {
    /// Y = L⁻¹ P G for the columns of G.
    pub fn forward_columns(&self, g: &DMatrix<f64>) -> DMatrix<f64> {
        match self {
            CholeskyHalves::Dense(c) => c.forward_columns(g),
            CholeskyHalves::Band(c, None) => c.forward_columns(g),
            CholeskyHalves::Band(c, Some(layout)) => {
                let mut pg = DMatrix::zeros(g.nrows(), g.ncols());
                for (i, &p) in layout.position.iter().enumerate() {
                    pg.row_mut(p).copy_from(&g.row(i));
                }
                c.forward_columns(&pg)
            }
        }
    }

    /// x = A⁻¹ b in place with `project` applied between the halves:
    /// x = Pᵀ L⁻ᵀ project(L⁻¹ P b).
    pub fn solve_projected(&self, b: &mut [f64], project: impl FnOnce(&mut [f64])) {
        let halves = |x: &mut [f64]| {
            match self {
                CholeskyHalves::Dense(c) => c.forward_in_place(x),
                CholeskyHalves::Band(c, _) => c.forward_in_place(x),
            }
            project(x);
            match self {
                CholeskyHalves::Dense(c) => c.backward_in_place(x),
                CholeskyHalves::Band(c, _) => c.backward_in_place(x),
            }
        };
        match self {
            CholeskyHalves::Band(_, Some(layout)) => permuted_solve(layout, b, halves),
            _ => halves(b),
        }
    }
}

/// Solves A x = b for A in band numbering: b into band order, `solve`, back.
fn permuted_solve(layout: &BandLayout, b: &mut [f64], solve: impl FnOnce(&mut [f64])) {
    let mut x = vec![0.0; b.len()];
    for (i, &p) in layout.position.iter().enumerate() {
        x[p] = b[i];
    }
    solve(&mut x);
    for (i, &p) in layout.position.iter().enumerate() {
        b[i] = x[p];
    }
}

/// C (m×n) = β C + α A Bᵀ for column-major A (m×k), B (n×k), C (m×n), all contiguous.
/// Bᵀ is a strided view of B (no copy); nalgebra hands views of dynamic size to
/// matrixmultiply, whose AVX2/FMA kernels it picks at run time (several times the rate of
/// nalgebra's own `gemm_tr`: docs/performance.md).
#[allow(clippy::too_many_arguments)]
pub fn gemm_a_bt(
    m: usize,
    k: usize,
    n: usize,
    alpha: f64,
    a: &[f64],
    b: &[f64],
    beta: f64,
    c: &mut [f64],
) {
    let av = DMatrixView::from_slice(&a[..m * k], m, k);
    let bt = DMatrixView::from_slice_with_strides(&b[..n * k], k, n, n, 1);
    let mut cv = DMatrixViewMut::from_slice(&mut c[..m * n], m, n);
    cv.gemm(alpha, &av, &bt, beta);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solves(f: &Factorization, a: &DMatrix<f64>) -> f64 {
        let n = a.nrows();
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin()).collect();
        let mut b = (a * nalgebra::DVector::from_column_slice(&x)).as_slice().to_vec();
        f.solve_in_place(&mut b);
        b.iter().zip(&x).map(|(s, t)| (s - t).abs()).fold(0.0, f64::max)
    }

    #[test]
    fn symmetric_definite_matrices_take_cholesky_others_lu() {
        let n = 50;
        let b = DMatrix::from_fn(n, n, |i, j| ((i * 5 + j * 11) as f64 * 0.23).cos());
        let spd = &b * b.transpose() + DMatrix::identity(n, n);
        let f = Factorization::new(spd.clone(), false).expect("regular");
        assert!(f.is_cholesky());
        assert!(solves(&f, &spd) < 1e-9);
        // clearly asymmetric: LU of the matrix itself, exact solves
        let asym = &spd + &b * 0.5;
        let f = Factorization::new(asym.clone(), false).expect("regular");
        assert!(!f.is_cholesky());
        assert!(solves(&f, &asym) < 1e-9);
        // symmetric but indefinite: the Cholesky fails, the LU takes over
        let mut indefinite = spd.clone();
        indefinite[(7, 7)] = -1e4;
        let f = Factorization::new(indefinite.clone(), false).expect("regular");
        assert!(!f.is_cholesky());
        assert!(solves(&f, &indefinite) < 1e-9);
        // nearly symmetric (below the tolerance): the symmetric part, an approximate solve
        let mut nearly = spd.clone();
        nearly[(3, 4)] *= 1.0 + 1e-4;
        let f = Factorization::new(nearly.clone(), false).expect("regular");
        assert!(f.is_cholesky());
        assert!(Factorization::new(DMatrix::zeros(4, 4), false).is_none(), "singular");
    }

    #[test]
    fn narrow_bands_take_the_band_cholesky() {
        let n = 200;
        let a = DMatrix::from_fn(n, n, |i, j| match i.abs_diff(j) {
            0 => 30.0,
            d if d <= 12 => ((i + j) as f64 * 0.31).sin(),
            _ => 0.0,
        });
        for single in [false, true] {
            let f = Factorization::new(a.clone(), single).expect("regular");
            assert!(matches!(f, Factorization::Band(_)) && f.is_cholesky());
            assert!(solves(&f, &a) < if single { 1e-5 } else { 1e-12 });
        }
        // the same matrix with one far entry pair: dense
        let mut wide = a.clone();
        wide[(0, n - 1)] = 0.5;
        wide[(n - 1, 0)] = 0.5;
        let f = Factorization::new(wide.clone(), false).expect("regular");
        assert!(matches!(f, Factorization::Cholesky(_)));
        assert!(solves(&f, &wide) < 1e-12);
    }
}
