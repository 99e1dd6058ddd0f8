//! The liquid of a partially filled tank as a structured mesh of nx × ny × nz ANCF bricks.
//!
//! The parameter box \[0,1\]³ (u along the tank, v across, w vertical) is cut into
//! nx × ny × nz equal boxes; node (i, j, k) sits at (i/nx, j/ny, k/nz), and its reference
//! coordinates are the position and the three parameter-gradients of the smooth map
//! [`map::LiquidMap`]. Neighbouring elements share nodes — positions and gradients — so the
//! field is C¹ across faces (docs/method.md §1). Node numbering n = k + (nz+1)(j + (ny+1) i) keeps
//! the bandwidth of the assembled matrices at about 12 (ny+1)(nz+1).
//!
//! DOF numbering: scalar DOF 4n + m (node n, vector m: 0 position, 1–3 gradients); the
//! three components of each share the scalar mass matrix, M = M̄ ⊗ I3 (docs/method.md §2).

pub mod map;

use crate::config::{MeshParameters, TankParameters};
use crate::element::{ElementCoordinates, NODES, NODE_CORNERS};
use map::LiquidMap;
use nalgebra::{Matrix3, Vector3};

/// Exact volume of the liquid at rest: circular segment × L plus the liquid in both
/// semi-ellipsoidal heads (a/R times the spherical cap of height h) \[m³\].
pub fn exact_liquid_volume(tank: &TankParameters, fill_height: f64) -> f64 {
    let r = tank.radius;
    let alpha = ((r - fill_height) / r).clamp(-1.0, 1.0).acos();
    let area = r * r * (alpha - alpha.sin() * alpha.cos());
    let cap = std::f64::consts::PI * fill_height * fill_height * (r - fill_height / 3.0);
    area * tank.cylinder_length + tank.head_depth / r * cap
}

/// One element of the mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshElement {
    /// Global node numbers in the order of [`NODE_CORNERS`].
    pub nodes: [usize; NODES],
    /// Element position (i, j, k) in the box.
    pub index: [usize; 3],
    /// Parameter edge lengths (1/nx, 1/ny, 1/nz).
    pub size: [f64; 3],
}

/// A side of the parameter box.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// u = 0: the rear end (flat end or head at x < 0).
    UMin,
    /// u = 1: the front end.
    UMax,
    /// v = 0: the wall at y < 0.
    VMin,
    /// v = 1: the wall at y > 0.
    VMax,
    /// w = 0: the bottom of the tank.
    WMin,
    /// w = 1: the free surface.
    WMax,
}

impl Side {
    /// The side's normal parameter axis and its value (0 or 1) on the element.
    pub fn axis_and_value(self) -> (usize, f64) {
        match self {
            Side::UMin => (0, 0.0),
            Side::UMax => (0, 1.0),
            Side::VMin => (1, 0.0),
            Side::VMax => (1, 1.0),
            Side::WMin => (2, 0.0),
            Side::WMax => (2, 1.0),
        }
    }
}

/// An element face on the boundary of the liquid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryFace {
    pub element: usize,
    pub side: Side,
}

/// The mesh of the liquid at rest, in the tank frame.
#[derive(Clone, Debug)]
pub struct LiquidMesh {
    /// (nx, ny, nz).
    pub counts: [usize; 3],
    /// Reference coordinates of each node: position, r_u, r_v, r_w (tank frame) \[m\].
    pub nodes: Vec<[Vector3<f64>; 4]>,
    pub elements: Vec<MeshElement>,
    /// Free-surface height in the tank frame, h − R \[m\].
    pub free_surface: f64,
}

impl LiquidMesh {
    /// Meshes the liquid of fill height h (0 < h < 2R) with nx × ny × nz elements.
    ///
    /// With heads (a > 0) the scale of the head profile is calibrated so that the volume of
    /// the interpolated field is the exact liquid volume: the volume is affine in the scale
    /// (x enters det F linearly), so two meshes fix it; a third pass checks it.
    pub fn new(tank: &TankParameters, fill_height: f64, counts: &MeshParameters) -> Self {
        let map = LiquidMap::new(tank.radius, tank.cylinder_length, tank.head_depth, fill_height);
        if tank.head_depth <= 0.0 {
            return Self::from_map(&map, counts);
        }
        let exact = exact_liquid_volume(tank, fill_height);
        let mut s0 = 0.0;
        let mut v0 = Self::from_map(&map.with_head_scale(s0), counts).reference_volume();
        let mut s1 = map.head_scale();
        let mut mesh = Self::from_map(&map.with_head_scale(s1), counts);
        for _ in 0..4 {
            let v1 = mesh.reference_volume();
            if ((v1 - exact) / exact).abs() < 1e-12 || v1 == v0 {
                break;
            }
            let s2 = s1 + (exact - v1) * (s1 - s0) / (v1 - v0);
            (s0, v0, s1) = (s1, v1, s2);
            mesh = Self::from_map(&map.with_head_scale(s1), counts);
        }
        mesh
    }

    /// Reference volume of the interpolated field ∫dV0 (exact 4×4×4 quadrature) \[m³\].
    pub fn reference_volume(&self) -> f64 {
        (0..self.elements.len())
            .map(|e| {
                let (_, first) = crate::element::brick::mass_integrals(
                    &self.element_reference(e),
                    self.elements[e].size,
                    1.0,
                );
                (0..NODES).map(|k| first[4 * k]).sum::<f64>()
            })
            .sum()
    }

    fn from_map(map: &LiquidMap, counts: &MeshParameters) -> Self {
        let [nx, ny, nz] = [counts.nx, counts.ny, counts.nz];
        let mut nodes = Vec::with_capacity((nx + 1) * (ny + 1) * (nz + 1));
        for i in 0..=nx {
            for j in 0..=ny {
                for k in 0..=nz {
                    let (p, d): (Vector3<f64>, Matrix3<f64>) =
                        map.point(i as f64 / nx as f64, j as f64 / ny as f64, k as f64 / nz as f64);
                    nodes.push([
                        p,
                        d.column(0).into_owned(),
                        d.column(1).into_owned(),
                        d.column(2).into_owned(),
                    ]);
                }
            }
        }
        let node = |i: usize, j: usize, k: usize| k + (nz + 1) * (j + (ny + 1) * i);
        let size = [1.0 / nx as f64, 1.0 / ny as f64, 1.0 / nz as f64];
        let mut elements = Vec::with_capacity(nx * ny * nz);
        for i in 0..nx {
            for j in 0..ny {
                for k in 0..nz {
                    let nodes = NODE_CORNERS
                        .map(|c| node(i + c[0] as usize, j + c[1] as usize, k + c[2] as usize));
                    elements.push(MeshElement { nodes, index: [i, j, k], size });
                }
            }
        }
        LiquidMesh { counts: [nx, ny, nz], nodes, elements, free_surface: map.free_surface() }
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Reference coordinates ē0 (3×32) of element `e`.
    pub fn element_reference(&self, e: usize) -> ElementCoordinates {
        let mut out = ElementCoordinates::zeros();
        for (k, &n) in self.elements[e].nodes.iter().enumerate() {
            for m in 0..4 {
                out.set_column(4 * k + m, &self.nodes[n][m]);
            }
        }
        out
    }

    /// Every element face on the boundary of the parameter box (walls, ends, free surface).
    pub fn boundary_faces(&self) -> Vec<BoundaryFace> {
        let [nx, ny, nz] = self.counts;
        let mut faces = Vec::new();
        for (e, el) in self.elements.iter().enumerate() {
            let [i, j, k] = el.index;
            let sides = [
                (i == 0, Side::UMin),
                (i + 1 == nx, Side::UMax),
                (j == 0, Side::VMin),
                (j + 1 == ny, Side::VMax),
                (k == 0, Side::WMin),
                (k + 1 == nz, Side::WMax),
            ];
            for (on_boundary, side) in sides {
                if on_boundary {
                    faces.push(BoundaryFace { element: e, side });
                }
            }
        }
        faces
    }
}

#[cfg(test)]
mod tests;
