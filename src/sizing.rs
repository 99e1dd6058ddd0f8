//! Sizing: what a mesh will cost before it is built, and the refusal of a mesh that does not
//! fit.
//!
//! The Newton iterations (the static solve at initialization and the implicit integrator) use
//! dense iteration matrices of 3n × 3n numbers (n = 4 · nodes coordinate vectors): the static
//! solve holds three of them at once. Memory and the cost of one factorization therefore grow
//! with the square and the cube of the node count. [`MEMORY_LIMIT_BYTES`] is the bound a mesh
//! must fit in; the allocation of the dense matrices is tried once, fallibly, before the model
//! is built ([`reserve`]), so that a failed allocation becomes an error, not an abort of the
//! host process.

use crate::config::MeshParameters;
use std::fmt;

/// Largest memory the dense matrices of a mesh may take \[bytes\]: 2 GiB.
pub const MEMORY_LIMIT_BYTES: u64 = 2 << 30;
/// Dense 3n × 3n matrices alive at once (the static solve's two tangents and their difference).
pub const DENSE_MATRICES: u64 = 3;

/// The estimated cost of a mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Scalar unknowns 3n.
    pub unknowns: u64,
    /// Memory of the dense matrices \[bytes\].
    pub bytes: u64,
    /// Floating-point operations of one dense factorization (≈ (3n)³/3).
    pub factorization_flops: f64,
}

impl fmt::Display for Estimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} unknowns, {:.3} GB of dense Newton matrices, {:.3e} flops per factorization",
            self.unknowns,
            self.bytes as f64 / 1e9,
            self.factorization_flops
        )
    }
}

/// The cost estimate of a mesh.
pub fn estimate(mesh: &MeshParameters) -> Estimate {
    let nodes = ((mesh.nx + 1) * (mesh.ny + 1) * (mesh.nz + 1)) as u64;
    let unknowns = 3 * 4 * nodes;
    let bytes = DENSE_MATRICES.saturating_mul(unknowns.saturating_mul(unknowns)).saturating_mul(8);
    Estimate { unknowns, bytes, factorization_flops: (unknowns as f64).powi(3) / 3.0 }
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

/// Tries to allocate the dense matrices of a mesh (and frees them): `Err` with the bytes
/// that could not be had.
pub fn reserve(estimate: &Estimate) -> Result<(), u64> {
    let per_matrix = (estimate.unknowns * estimate.unknowns) as usize;
    let mut held: Vec<Vec<f64>> = Vec::new();
    for _ in 0..DENSE_MATRICES {
        let mut buffer: Vec<f64> = Vec::new();
        buffer.try_reserve_exact(per_matrix).map_err(|_| estimate.bytes)?;
        held.push(buffer);
    }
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
        // one matrix of 58 956² numbers is the 27.8 GB allocation that aborted the host
        assert_eq!(e.unknowns, 58_956);
        assert_eq!(e.bytes / DENSE_MATRICES, 27_806_479_488);
        assert!(!fits(&mesh(16, 16, 16)));
        let m = largest_fitting(&mesh(16, 16, 16));
        assert!(fits(&m) && !fits(&mesh(m.nx + 1, m.ny, m.nz)));
        assert!(fits(&mesh(1, 3, 2)));
    }
}
