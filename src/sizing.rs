//! Sizing: what a mesh will cost before it is built, and the refusal of a mesh that does not
//! fit.
//!
//! The Newton iterations (the static solve at initialization and the implicit integrator)
//! use 3n × 3n iteration matrices (n = 4 · nodes coordinate vectors), stored as the model
//! does (`Model::newton_layout`): dense on small meshes, else in band storage of half-bandwidth
//! b ([`crate::linalg::BandLayout::for_grid`]: set by the two smaller node counts). The static
//! solve holds the most at once: two matrices (the iteration matrix and the frozen shear
//! stiffness) and the Cholesky factor, n (b + 32) numbers in band form, a third n² in dense
//! form. [`MEMORY_LIMIT_BYTES`] bounds that; the memory is probed once, fallibly, before the
//! model is built ([`reserve`]), and every band buffer is itself reserved fallibly, so that a
//! failed allocation becomes an error, not an abort of the host process.
//!
//! Time: the initialization is [`STATIC_ITERATIONS`] iterations of one assembly (∝ the element
//! count N) and one factorization (∝ n b² in band form, n³/3 dense), the step a share of the
//! same plus force evaluations ∝ N. The constants are calibrated from `scripts/scaling.py`'s
//! measurements (docs/performance.md, "Scaling with the mesh", which prints the estimate beside
//! the measurement); [`INITIALIZATION_WARNING_S`] is the estimate above which the FMU warns.

use crate::config::MeshParameters;
use crate::linalg::{prefers_band_layout, BandLayout};
use std::fmt;

/// Largest memory the Newton matrices of a mesh may take \[bytes\]: 2 GiB.
pub const MEMORY_LIMIT_BYTES: u64 = 2 << 30;
/// Estimated initialization above which fmi2ExitInitializationMode warns \[s\].
pub const INITIALIZATION_WARNING_S: f64 = 10.0;
/// Static-solve iterations of a typical initialization at the default mesh (the paper's
/// tank, half full, at every bulk modulus: 7–11; fuller tanks take more, see
/// docs/decisions.md).
pub const STATIC_ITERATIONS: f64 = 10.0;
/// Growth of the static-solve iterations with the element count N: STATIC_ITERATIONS
/// (N / 6)^this, at least STATIC_ITERATIONS (the soft vortical modes the solve relaxes grow
/// in number with the mesh; fitted to scripts/scaling.py's initializations from 1×3×2 to
/// 6×6×6, within a factor 2 of each).
pub const ITERATION_GROWTH: f64 = 0.6;
/// Assembly of one element's share of a static Newton matrix \[s\] (element kernel and
/// scatter, examples/band_newton.rs: 0.3–0.6 ms).
pub const ASSEMBLY_S_PER_ELEMENT: f64 = 4.0e-4;
/// Multiply-adds per second of the factorizations (examples/band_newton.rs: band and dense
/// Cholesky in f64 at 1e3–4e3 unknowns).
pub const FACTORIZATION_RATE: f64 = 8.0e9;
/// Cost of one 10 ms communication step per element \[s\] (the force evaluations of ~3
/// Newton iterations).
pub const STEP_S_PER_ELEMENT: f64 = 3.0e-5;
/// Share of a Jacobian refresh (assembly and f32 factorization) in one 10 ms communication
/// step: about one refresh every thirty steps.
pub const REFRESH_SHARE: f64 = 0.03;

/// The estimated cost of a mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Scalar unknowns 3n.
    pub unknowns: u64,
    /// Half-bandwidth b of the band layout (used when `band`).
    pub bandwidth: u64,
    /// Whether the Newton matrices are band matrices (else dense).
    pub band: bool,
    /// Memory of the Newton matrices at their peak (the static solve) \[bytes\].
    pub bytes: u64,
    /// Multiply-adds of one factorization (band n b (b + 32), dense n³/3).
    pub factorization_flops: f64,
    /// Estimated initialization (the static solve) \[s\].
    pub initialization_s: f64,
    /// Estimated cost of one 10 ms communication step \[s\].
    pub step_s: f64,
}

impl fmt::Display for Estimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let storage = if self.band {
            format!("band Newton matrices (half-bandwidth {})", self.bandwidth)
        } else {
            "dense Newton matrices".to_string()
        };
        write!(
            f,
            "{} unknowns, {:.3} GB of {storage}, {:.3e} flops per factorization, \
             initialization about {:.2} s, about {:.2} ms per 10 ms step",
            self.unknowns,
            self.bytes as f64 / 1e9,
            self.factorization_flops,
            self.initialization_s,
            self.step_s * 1e3
        )
    }
}

/// The cost estimate of a mesh (see the module doc).
pub fn estimate(mesh: &MeshParameters) -> Estimate {
    let layout = BandLayout::for_grid([mesh.nx + 1, mesh.ny + 1, mesh.nz + 1], 12);
    let n = layout.order as u64;
    let b = layout.bandwidth as u64;
    let band = prefers_band_layout(layout.order, layout.bandwidth);
    let elements = (mesh.nx * mesh.ny * mesh.nz) as f64;
    let (numbers, flops) = if band {
        // two band matrices of 2b + 1 diagonals and the factor's panels of b + 32 rows
        let numbers = n.saturating_mul((2 * (2 * b + 1)).saturating_add(b + 32));
        (numbers, n as f64 * b as f64 * (b + 32) as f64)
    } else {
        (3u64.saturating_mul(n.saturating_mul(n)), (n as f64).powi(3) / 3.0)
    };
    let assembly = ASSEMBLY_S_PER_ELEMENT * elements;
    let factorization = flops / FACTORIZATION_RATE;
    Estimate {
        unknowns: n,
        bandwidth: b,
        band,
        bytes: numbers.saturating_mul(8),
        factorization_flops: flops,
        initialization_s: iterations(elements) * (assembly + factorization),
        // the steps' factorizations run in f32, about twice the rate
        step_s: STEP_S_PER_ELEMENT * elements + REFRESH_SHARE * (assembly + 0.5 * factorization),
    }
}

/// Estimated static-solve iterations of a mesh of N elements ([`ITERATION_GROWTH`]).
pub fn iterations(elements: f64) -> f64 {
    STATIC_ITERATIONS * (elements / 6.0).powf(ITERATION_GROWTH).max(1.0)
}

/// Whether a mesh fits [`MEMORY_LIMIT_BYTES`].
pub fn fits(mesh: &MeshParameters) -> bool {
    estimate(mesh).bytes <= MEMORY_LIMIT_BYTES
}

/// The mesh closest to `mesh` that fits: the largest count reduced one at a time.
pub fn largest_fitting(mesh: &MeshParameters) -> MeshParameters {
    let mut m = mesh.clone();
    while !fits(&m) {
        let largest = m.nx.max(m.ny).max(m.nz);
        if m.nx == largest {
            m.nx -= 1;
        } else if m.ny == largest {
            m.ny -= 1;
        } else {
            m.nz -= 1;
        }
    }
    m
}

/// Tries to allocate the Newton matrices' memory of a mesh at their peak (and frees it):
/// `Err` with the bytes that could not be had.
pub fn reserve(estimate: &Estimate) -> Result<(), u64> {
    let mut buffer: Vec<f64> = Vec::new();
    buffer.try_reserve_exact((estimate.bytes / 8) as usize).map_err(|_| estimate.bytes)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh(nx: usize, ny: usize, nz: usize) -> MeshParameters {
        MeshParameters { nx, ny, nz }
    }

    #[test]
    fn the_issue_mesh_is_measured_and_refused() {
        let e = estimate(&mesh(16, 16, 16));
        assert_eq!(e.unknowns, 58_956);
        assert!(e.band);
        // 17 × 17 nodes across: b = 12 (17·17 + 17 + 2) − 1
        assert_eq!(e.bandwidth, 3695);
        assert_eq!(e.bytes, 8 * 58_956 * (2 * (2 * 3695 + 1) + 3695 + 32));
        assert!(!fits(&mesh(16, 16, 16)));
        let m = largest_fitting(&mesh(16, 16, 16));
        assert!(fits(&m) && !fits(&mesh(m.nx + 1, m.ny, m.nz)));
        assert!(fits(&mesh(1, 3, 2)) && fits(&mesh(8, 8, 8)));
    }

    #[test]
    fn the_estimate_follows_the_storage_the_model_uses() {
        use crate::config::SimulationConfig;
        use crate::model::Model;
        for m in [mesh(1, 3, 2), mesh(2, 3, 2), mesh(2, 6, 4), mesh(1, 1, 1)] {
            let e = estimate(&m);
            let model = Model::new(&SimulationConfig { mesh: m.clone(), ..Default::default() })
                .expect("model");
            assert_eq!(e.unknowns as usize, 3 * model.scalar_dofs());
            assert_eq!(e.band, model.newton_layout.is_some(), "{m:?}");
            if let Some(layout) = &model.newton_layout {
                assert_eq!(e.bandwidth as usize, layout.bandwidth);
                // two matrices and a factor of at most b + 32 rows a column
                assert!(e.bytes as usize >= 2 * layout.matrix_bytes());
            }
        }
        // the default mesh keeps the dense path; twice as fine is banded
        assert!(!estimate(&mesh(1, 3, 2)).band && estimate(&mesh(2, 6, 4)).band);
    }
}
