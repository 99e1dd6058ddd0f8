//! The 96-coordinate ANCF brick ("3843": 3D, 8 nodes, 4 vectors per node) for a fluid.
//!
//! Literature: Shi, Wang & Wu 2018 (the paper, eq. 1, 12–18); Olshevskiy, Dmitrochenko & Kim,
//! J. Comput. Nonlinear Dyn. 9(2) 021001, 2014 (the element); Wei, Wang & Shabana 2016 (the
//! total-Lagrangian ANCF fluid).
//!
//! ```text
//!        ζ (z)
//!        |
//!        5 -------- 8          node k: corner (ξk, ηk, ζk)
//!       /|         /|          1 (0,0,0)  2 (1,0,0)  3 (1,1,0)  4 (0,1,0)
//!      6 -------- 7 |          5 (0,0,1)  6 (1,0,1)  7 (1,1,1)  8 (0,1,1)
//!      | 1 -------|- 4 -- η (y)
//!      |/         |/           coordinates of node k (node-major):
//!      2 -------- 3            e^k = [r, r_x, r_y, r_z], 12 numbers
//!     /
//!    ξ (x)
//! ```
//! (Node numbers in the drawing are 1-based as in the paper; the code is 0-based.)
//!
//! Compact storage: S = s ⊗ I3 is never formed. An element's coordinates are a 3×32 matrix
//! ē (column 4k+m is vector m of node k), so r = ē s and F = ē ∇_X s.

pub mod batched_mesh;
pub mod batched_moments;
pub mod brick;
pub mod fluid;
pub mod iteration;
pub mod quadrature;
pub mod reference;
pub mod shape;

/// Nodes per element.
pub const NODES: usize = 8;
/// Scalar shape functions: 8 nodes × (position + three gradients).
pub const SHAPE_FUNCTIONS: usize = 32;
/// Generalized coordinates per element: 32 shape functions × 3 components.
pub const ELEMENT_DOFS: usize = 96;

/// Natural coordinates (ξk, ηk, ζk) of the nodes, in the numbering of the drawing above.
pub const NODE_CORNERS: [[u8; 3]; NODES] =
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]];

/// 3×32 element coordinates ē.
pub type ElementCoordinates = nalgebra::SMatrix<f64, 3, SHAPE_FUNCTIONS>;
/// 96×96 element matrix, DOF index 3a + i (shape function a, component i).
pub type ElementMatrix = nalgebra::SMatrix<f64, ELEMENT_DOFS, ELEMENT_DOFS>;

pub use brick::{BrickElement, QuadraturePoint};
#[cfg(test)]
mod tests;
