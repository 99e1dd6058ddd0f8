//! The Newton iteration matrix's factorization on meshes of growing size: the dense Cholesky
//! against the band Cholesky (`linalg::BandCholesky`), on the matrices `Model::iteration_matrix`
//! assembles (the implicit step's, factorized in single precision, and the static solve's, in
//! double precision), with the assembly's own time beside them. Prints one JSON object per
//! mesh and matrix (scripts/kernel_report.py reads them).
//!
//! Run: `cargo bench --bench factorization -- [NXxNYxNZ ...] [--dense-max N]`; the dense
//! factorization is skipped above order N (default 5000: its n² memory and n³ time).

use nalgebra::DMatrix;
use std::time::Instant;
use tankslosh::config::{MeshParameters, SimulationConfig};
use tankslosh::element::iteration::IterationTerms;
use tankslosh::linalg::{bandwidth, prefers_band, BandCholesky, DenseCholesky, SYMMETRY_TOLERANCE};
use tankslosh::model::Model;
use tankslosh::tank::motion::TankKinematics;

/// Minimum wall time of `f` over `repeats` calls after one warm-up call \[s\].
fn min_time<T>(repeats: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut out = f();
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let t = Instant::now();
        out = f();
        best = best.min(t.elapsed().as_secs_f64());
    }
    (best, out)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let mut dense_max = 5000;
    let mut meshes = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "--dense-max" {
            dense_max = it.next().and_then(|s| s.parse().ok()).expect("--dense-max N");
        } else if let [nx, ny, nz] =
            a.split('x').filter_map(|s| s.parse().ok()).collect::<Vec<usize>>()[..]
        {
            meshes.push([nx, ny, nz]);
        }
    }
    if meshes.is_empty() {
        meshes = vec![[1, 3, 2], [2, 3, 2], [3, 3, 3], [4, 4, 4], [8, 4, 4], [2, 6, 4], [6, 6, 6]];
    }
    for [nx, ny, nz] in meshes {
        let config = SimulationConfig { mesh: MeshParameters { nx, ny, nz }, ..Default::default() };
        let model = Model::new(&config).expect("model");
        let x = model.reference_state();
        let v = DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| 0.01 * ((i + 3 * j) as f64).sin());
        let zero = DMatrix::zeros(x.nrows(), x.ncols());
        let tank = TankKinematics::at_rest(&[0.0; 6]);
        let n = 3 * model.scalar_dofs();
        let repeats = if n < 1000 {
            10
        } else if n < 4000 {
            3
        } else {
            1
        };
        // (label, c_M, c_K, c_C, terms, velocity, single precision)
        let cases = [
            ("implicit", 0.9, 2.7e-5, 5.4e-3, IterationTerms::PENALTY, &v, true),
            ("static", 1.0, 1.0, 0.0, IterationTerms::AT_REST, &zero, false),
        ];
        for (label, c_m, c_k, c_c, terms, vel, single) in cases {
            let (assembly, a) =
                min_time(repeats, || model.iteration_matrix(&x, vel, &tank, c_m, c_k, c_c, terms));
            let (scan, b) = min_time(repeats, || bandwidth(&a));
            let (band_time, band) = min_time(repeats, || {
                BandCholesky::of_symmetric_part(&a, b, SYMMETRY_TOLERANCE, single)
                    .expect("positive definite")
            });
            let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let (band_solve, xb) = min_time(repeats, || {
                let mut s = rhs.clone();
                band.solve_in_place(&mut s);
                s
            });
            let mut dense_fields = String::new();
            if n <= dense_max {
                let (dense_time, dense) = min_time(repeats, || {
                    DenseCholesky::of_symmetric_part(&a, SYMMETRY_TOLERANCE, single)
                        .expect("positive definite")
                });
                let (dense_solve, xd) = min_time(repeats, || {
                    let mut s = rhs.clone();
                    dense.solve_in_place(&mut s);
                    s
                });
                let bytes = n * n * if single { 4 } else { 8 };
                dense_fields = format!(
                    ", \"dense_s\": {dense_time:.6e}, \"dense_solve_s\": {dense_solve:.6e}, \
                     \"dense_bytes\": {bytes}, \"band_vs_dense\": {:.3e}",
                    max_diff(&xb, &xd)
                );
            }
            println!(
                "{{\"mesh\": \"{nx}x{ny}x{nz}\", \"elements\": {}, \"matrix\": \"{label}\", \
                 \"single\": {single}, \"n\": {n}, \"bandwidth\": {b}, \"band_chosen\": {}, \
                 \"assembly_s\": {assembly:.6e}, \"matrix_bytes\": {}, \"scan_s\": {scan:.6e}, \
                 \"band_s\": {band_time:.6e}, \"band_solve_s\": {band_solve:.6e}, \
                 \"band_bytes\": {}{dense_fields}}}",
                nx * ny * nz,
                prefers_band(n, b),
                n * n * 8,
                band.bytes()
            );
        }
    }
}
