//! Linear algebra the solver needs beyond nalgebra:
//! - [`SymmetricBandedCholesky`]: the scalar mass matrix M̄, factorized once;
//! - [`DenseLu`]: the implicit integrator's iteration matrix, a blocked LU whose trailing
//!   updates are matrix products (matrixmultiply's SIMD kernels, chosen at run time);
//! - [`gemm_a_bt`]: C = βC + α A Bᵀ on column-major slices, the product the element
//!   iteration matrices use.

mod banded;
mod lu;

pub use banded::SymmetricBandedCholesky;
pub use lu::DenseLu;

use nalgebra::{DMatrixView, DMatrixViewMut};

/// C (m×n) = β C + α A Bᵀ for column-major A (m×k), B (n×k), C (m×n), all contiguous.
/// Bᵀ is a strided view of B (no copy); nalgebra hands views of dynamic size to
/// matrixmultiply, whose AVX2/FMA kernels it picks at run time (measured on this project's
/// machine: 56 GFLOP/s for 96×64×96 against 9 GFLOP/s for nalgebra's own `gemm_tr`).
#[allow(clippy::too_many_arguments)]
pub fn gemm_a_bt(m: usize, k: usize, n: usize, alpha: f64, a: &[f64], b: &[f64], beta: f64, c: &mut [f64]) {
    let av = DMatrixView::from_slice(&a[..m * k], m, k);
    let bt = DMatrixView::from_slice_with_strides(&b[..n * k], k, n, n, 1);
    let mut cv = DMatrixViewMut::from_slice(&mut c[..m * n], m, n);
    cv.gemm(alpha, &av, &bt, beta);
}
