//! The largest penetration of the whole liquid boundary into the tank wall.
//!
//! The contact force acts at a few Gauss points of every boundary face
//! (`contact.pointsPerEdge`² per face, [`crate::model`]), and the largest penetration at those
//! points is what the contact law sees. The liquid's boundary is the whole surface
//! r(ξ) = ē s(ξ) of the outer faces of the parameter box (the walls and the free surface,
//! [`crate::mesh`]), and between the Gauss points, above all along the edges and corners of the
//! faces, which no Gauss point reaches (the outermost lies 0.07 of an element edge inside,
//! 0.8 m on a 12 m element), it can lie much further outside the wall. This module measures
//! that surface.
//!
//! # What is evaluated
//!
//! The penetration D(u) of a tank-frame point u = Aᵀ(r − R) is the largest depth over the
//! walls it lies beyond ([`crate::tank::TankShape::penetrations`]; 0 inside the tank). The
//! surface is sampled on the lattice of [`SURFACE_POINTS_PER_EDGE`] points per element edge at
//! ξ = a/(n − 1) — the boundary points of the lattice of the VTK output
//! ([`LiquidSampler::boundary_points`]), so the VTK files written with `vtk.pointsPerEdge` = n
//! show exactly the points evaluated here — and the result is the largest D over those points
//! and over the contact sample points (so it is never below the contact law's value).
//!
//! # What sampling misses: a bound between samples
//!
//! D is convex and 1-Lipschitz: the tank is a convex body; for a cylinder with ellipsoidal
//! heads D is the distance to it outside and 0 inside; with flat ends it is
//! max(ρ − R, |x| − L/2, 0), a maximum of convex 1-Lipschitz functions. Take a cell
//! [s₀, s₀ + h] × [t₀, t₀ + h] of a face (s, t the face's natural coordinates, h = 1/(n − 1))
//! and r̃ the bilinear interpolant of r at its four corners. Every r̃(s, t) is a convex
//! combination of the corners (the bilinear weights are ≥ 0 and sum to 1), so by convexity
//! D(r̃) ≤ max over the corners of D, and by the Lipschitz bound
//!
//! ```text
//! D(r(s, t)) ≤ D(r̃(s, t)) + |r − r̃| ≤ max_corners D + h²/8 (max |∂²r/∂s²| + max |∂²r/∂t²|)
//! ```
//!
//! (the error of tensor-product linear interpolation: |f − I f| ≤ h²/8 max |f''| along each
//! direction in turn). The shape functions are cubic along each edge (paper eq. 12), so
//! ∂²r/∂s² = ē ∂²s/∂s² is bounded by the bending of the surface across an element: a bulge
//! of height A over an element, r ≈ A sin(πs), has |∂²r/∂s²| ≤ π²A, and n = 9 points per edge
//! (h = 1/8) bound the missed penetration by π²/(8 · 64) A ≈ 0.019 A per direction. The
//! contact points alone bound nothing: a face's edges and corners lie outside their cells.

use super::sample::LiquidSampler;
use crate::element::SHAPE_FUNCTIONS;
use crate::model::{column3, global_scalar, Model};
use crate::tank::motion::TankKinematics;
use nalgebra::{DMatrix, SVector, Vector3};

/// Samples per element edge of the surface lattice: h = 1/8, so a bulge of height A spanning an
/// element is seen to within about 4 % of A (see the module doc). The description of the output
/// `contact.maxPenetration` (`fmi::variables::table`) names this number.
pub const SURFACE_POINTS_PER_EDGE: usize = 9;

/// Surface points of one element that share the shape functions not vanishing on them.
#[derive(Clone, Debug)]
struct PointGroup {
    element: usize,
    /// The shape functions that do not vanish at any of the points (16 on a face).
    support: Vec<usize>,
    /// Their values, one row per point (m × support): the positions of all the points are one
    /// matrix product S ēᵀ, independent multiply-adds instead of a chain of 32 per point.
    shapes: DMatrix<f64>,
}

/// The sampled liquid boundary of a model's mesh (built once per simulation).
#[derive(Clone, Debug)]
pub struct SurfaceSampler {
    points_per_edge: usize,
    groups: Vec<PointGroup>,
}

impl SurfaceSampler {
    /// The boundary of the lattice of `points_per_edge` ≥ 2 samples per element edge.
    pub fn new(model: &Model, points_per_edge: usize) -> Self {
        let lattice = LiquidSampler::with_points_per_edge(model, points_per_edge);
        let mut groups = Vec::new();
        for (element, points) in lattice.boundary_points() {
            // the points of each face share its 16 non-vanishing shape functions; those on an
            // edge or a corner need a subset of them and join a face's group
            let support_of = |s: &SVector<f64, SHAPE_FUNCTIONS>| -> Vec<usize> {
                (0..SHAPE_FUNCTIONS).filter(|&a| s[a] != 0.0).collect()
            };
            let mut sets: Vec<(Vec<usize>, Vec<SVector<f64, SHAPE_FUNCTIONS>>)> = Vec::new();
            for (_, s) in &points {
                let support = support_of(s);
                match sets.iter_mut().find(|(set, _)| *set == support) {
                    Some((_, members)) => members.push(*s),
                    None => sets.push((support, vec![*s])),
                }
            }
            sets.sort_by_key(|(set, members)| std::cmp::Reverse((set.len(), members.len())));
            let mut merged: Vec<(Vec<usize>, Vec<SVector<f64, SHAPE_FUNCTIONS>>)> = Vec::new();
            for (set, members) in sets {
                match merged.iter_mut().find(|(big, _)| set.iter().all(|a| big.contains(a))) {
                    Some((_, into)) => into.extend(members),
                    None => merged.push((set, members)),
                }
            }
            for (support, members) in merged {
                let shapes =
                    DMatrix::from_fn(members.len(), support.len(), |p, a| members[p][support[a]]);
                groups.push(PointGroup { element, support, shapes });
            }
        }
        SurfaceSampler { points_per_edge, groups }
    }

    /// Samples per element edge.
    pub fn points_per_edge(&self) -> usize {
        self.points_per_edge
    }

    /// Number of surface points.
    pub fn point_count(&self) -> usize {
        self.groups.iter().map(|g| g.shapes.nrows()).sum()
    }

    /// The largest penetration D over the surface points of state `x` (3×n, see [`Model`]) in
    /// the tank at `tank` \[m\] (0 when every point is inside).
    pub fn lattice_penetration(
        &self,
        model: &Model,
        x: &DMatrix<f64>,
        tank: &TankKinematics,
    ) -> f64 {
        let at = tank.rotation.transpose();
        let mut deepest: f64 = 0.0;
        let mut coordinates = DMatrix::zeros(SHAPE_FUNCTIONS, 3);
        for group in &self.groups {
            let brick = &model.elements[group.element];
            // the coordinates in the tank frame, Aᵀ(e_a − R) for positions and Aᵀ e_a for
            // gradients: the position functions sum to 1, so Σ s_a of them is u = Aᵀ(r − R)
            coordinates.resize_mut(group.support.len(), 3, 0.0);
            for (row, &a) in group.support.iter().enumerate() {
                let mut e = column3(x, global_scalar(brick, a));
                if a % 4 == 0 {
                    e -= tank.position;
                }
                let u = at * e;
                for i in 0..3 {
                    coordinates[(row, i)] = u[i];
                }
            }
            let positions = &group.shapes * &coordinates;
            for u in positions.row_iter() {
                deepest = deepest.max(model.shape.largest_depth(&Vector3::new(u[0], u[1], u[2])));
            }
        }
        deepest
    }

    /// The largest penetration of the liquid boundary \[m\]: over the surface lattice and the
    /// contact points, whose largest penetration is `at_contact_points` (the force
    /// evaluation's, at the same state).
    pub fn max_penetration(
        &self,
        model: &Model,
        x: &DMatrix<f64>,
        tank: &TankKinematics,
        at_contact_points: f64,
    ) -> f64 {
        self.lattice_penetration(model, x, tank).max(at_contact_points)
    }
}
