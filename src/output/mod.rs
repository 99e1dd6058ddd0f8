//! Snapshots of the liquid for visualization: VTK files that ParaView (or meshio, pyvista, …)
//! reads directly.
//!
//! - [`sample`]: evaluates the ANCF field of every element on a lattice of n points per
//!   element edge (the curved element shape and the free surface show), with the point data
//!   velocity, J = det F and the penalty pressure p = −k(J − 1);
//! - [`vtk`]: writes the sampled liquid as a VTK XML UnstructuredGrid (`.vtu`, ASCII, plain
//!   `VTK_HEXAHEDRON` cells), the tank's inner surface, and the `.pvd` time collection;
//! - [`surface`]: the largest penetration of the whole liquid boundary into the wall, on the
//!   boundary of such a lattice (the FMU's `contact.maxPenetration`);
//! - [`series`]: a snapshot series in one directory (what the FMU writes when
//!   `vtk.directory` is set): `tank.vtu` once, `liquid_NNNNNN.vtu` at the start time and
//!   every `vtk.interval`, and `liquid.pvd` rewritten after every snapshot.
//!
//! # Frames
//!
//! The tank moves with the pose input, so a tank surface written once only encloses the liquid
//! if both are given in the **tank frame** (origin at the tank centre on its axis, x along the
//! axis, z up in the tank). That is what the files hold: `tank.vtu` and the points of every
//! `liquid_*.vtu` are tank-frame coordinates, the view of the paper's figures 3–5. The world
//! position of every point is the point array `worldPosition` (ParaView: *Calculator* with
//! *Coordinate Results* and the expression `worldPosition` moves the points to the world
//! frame), and the tank pose of the snapshot is the field data `tankPosition` (world, m) and
//! `tankRotation` (the 3×3 matrix A, tank → world, row-major).
//!
//! Nothing of the VTK output is touched when it is off: the FMU builds a
//! [`series::SnapshotSeries`] only when `vtk.directory` is not empty. The [`surface`] sampler
//! runs in every simulation.

pub mod sample;
pub mod series;
pub mod surface;
pub mod vtk;

pub use sample::{LiquidSampler, SampledLiquid};
pub use series::{OutputSettings, SnapshotSeries};
pub use surface::{SurfaceSampler, SURFACE_POINTS_PER_EDGE};
