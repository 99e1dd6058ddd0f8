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
use crate::element::batched_mesh::KernelPath;
use crate::element::SHAPE_FUNCTIONS;
use crate::model::{column3, global_scalar, Model};
use crate::tank::motion::TankKinematics;
use crate::tank::TankShape;
use nalgebra::{DMatrix, SVector, Vector3};

/// Samples per element edge of the surface lattice: h = 1/8, so a bulge of height A spanning an
/// element is seen to within about 4 % of A (see the module doc). The description of the output
/// `contact.maxPenetration` (`fmi::variables::table`) names this number.
pub const SURFACE_POINTS_PER_EDGE: usize = 9;

/// The padding of a group's points: a multiple of the points [`scan`] forms together (4 on the
/// portable path, 8 with AVX2).
const CHUNK: usize = 8;

/// Surface points of one element that share the shape functions not vanishing on them.
#[derive(Clone, Debug)]
struct PointGroup {
    element: usize,
    /// The shape functions that do not vanish at any of the points (16 on a face).
    support: Vec<usize>,
    /// Points in the group, m.
    points: usize,
    /// Their values S (m × support, the positions of all the points are one matrix product
    /// S ēᵀ), support-major with the points padded by zero rows to a multiple of [`CHUNK`]:
    /// `shapes[k m̄ + p]` = s_{support k}(ξ_p), m̄ the padded count. A zero row is the tank
    /// origin, inside the tank: it never raises the largest depth.
    shapes: Vec<f64>,
}

impl PointGroup {
    /// The support's coordinates of state `x` in the tank frame, into `out` (one row per
    /// support function): Aᵀ(e_a − R) for positions and Aᵀ e_a for gradients (the position
    /// functions sum to 1, so Σ s_a of the rows is u = Aᵀ(r − R)).
    fn tank_frame_coordinates<'a>(
        &self,
        model: &Model,
        x: &DMatrix<f64>,
        tank: &TankKinematics,
        out: &'a mut [[f64; 3]; SHAPE_FUNCTIONS],
    ) -> &'a [[f64; 3]] {
        let (brick, at) = (&model.elements[self.element], tank.rotation.transpose());
        for (row, &a) in self.support.iter().enumerate() {
            let mut e = column3(x, global_scalar(brick, a));
            if a % 4 == 0 {
                e -= tank.position;
            }
            let u = at * e;
            out[row] = [u[0], u[1], u[2]];
        }
        &out[..self.support.len()]
    }

    /// The padded point count m̄.
    fn stride(&self) -> usize {
        self.points.div_ceil(CHUNK) * CHUNK
    }
}

/// The sampled liquid boundary of a model's mesh (built once per simulation).
#[derive(Clone, Debug)]
pub struct SurfaceSampler {
    points_per_edge: usize,
    groups: Vec<PointGroup>,
    /// The compilation of the positions' loop that runs (AVX2 where the mesh kernel runs it).
    path: KernelPath,
}

impl SurfaceSampler {
    /// The boundary of the lattice of `points_per_edge` ≥ 2 samples per element edge.
    pub fn new(model: &Model, points_per_edge: usize) -> Self {
        let mut groups = Vec::new();
        for (element, points) in LiquidSampler::boundary_lattice(model, points_per_edge) {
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
                let stride = members.len().div_ceil(CHUNK) * CHUNK;
                let mut shapes = vec![0.0; stride * support.len()];
                for (k, &a) in support.iter().enumerate() {
                    for (p, member) in members.iter().enumerate() {
                        shapes[k * stride + p] = member[a];
                    }
                }
                groups.push(PointGroup { element, support, points: members.len(), shapes });
            }
        }
        SurfaceSampler { points_per_edge, groups, path: KernelPath::detected() }
    }

    /// The same sampler on `path` (the AVX2 paths only where the CPU has AVX2 and FMA, else
    /// the portable one); every path gives the same numbers.
    pub fn with_path(mut self, path: KernelPath) -> Self {
        self.path = path.on_this_cpu();
        self
    }

    /// Samples per element edge.
    pub fn points_per_edge(&self) -> usize {
        self.points_per_edge
    }

    /// Number of surface points.
    pub fn point_count(&self) -> usize {
        self.groups.iter().map(|g| g.points).sum()
    }

    /// The largest penetration D over the surface points of state `x` (3×n, see [`Model`]) in
    /// the tank at `tank` \[m\] (0 when every point is inside). Each group's positions are
    /// its product S ēᵀ, formed four points at a time in registers (eight with AVX2), the sum
    /// over the support in its order, as nalgebra's product forms it (the test reference).
    /// Along the cylinder D = max(ρ − R, 0) with ρ² = u_y² + u_z² (and, with flat ends,
    /// max(|u_x| − L/2, ·)) is monotone in ρ², so its largest value over those points is
    /// √(max ρ²) − R: one root per call instead of one per point, the same number (a rounded
    /// root and the subtraction are monotone). Points beyond the cylinder of a tank with heads
    /// take the head's closest-point search ([`TankShape::largest_depth`]).
    pub fn lattice_penetration(
        &self,
        model: &Model,
        x: &DMatrix<f64>,
        tank: &TankKinematics,
    ) -> f64 {
        let shape = &model.shape;
        let heads = shape.head_depth > 0.0;
        let mut extrema = Extrema::default();
        let mut coordinates = [[0.0; 3]; SHAPE_FUNCTIONS];
        for group in &self.groups {
            let coordinates = group.tank_frame_coordinates(model, x, tank, &mut coordinates);
            match self.path {
                #[cfg(target_arch = "x86_64")]
                KernelPath::Avx2 | KernelPath::Avx2Fma => {
                    // SAFETY: scan_avx2 only needs AVX2, which the CPU has (`KernelPath`'s
                    // AVX2 paths are chosen only where it has AVX2 and FMA).
                    unsafe { scan_avx2(group, coordinates, shape, &mut extrema) }
                }
                _ => scan::<4>(group, coordinates, shape, &mut extrema),
            }
        }
        let Extrema { rho2: rho2_max, beyond: beyond_max, head: head_max } = extrema;
        let cylinder = (rho2_max.sqrt() - shape.radius).max(0.0);
        let ends = if heads { head_max } else { beyond_max };
        cylinder.max(ends)
    }

    /// [`SurfaceSampler::lattice_penetration`] by nalgebra's matrix product, group by group:
    /// the reference it is tested against.
    #[cfg(test)]
    fn lattice_penetration_by_product(
        &self,
        model: &Model,
        x: &DMatrix<f64>,
        tank: &TankKinematics,
    ) -> f64 {
        let mut deepest: f64 = 0.0;
        let mut rows = [[0.0; 3]; SHAPE_FUNCTIONS];
        for group in &self.groups {
            let rows = group.tank_frame_coordinates(model, x, tank, &mut rows);
            let coordinates = DMatrix::from_fn(rows.len(), 3, |r, i| rows[r][i]);
            let (m, stride) = (group.points, group.stride());
            let shapes =
                DMatrix::from_fn(m, group.support.len(), |p, k| group.shapes[k * stride + p]);
            let positions = &shapes * &coordinates;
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

/// What [`SurfaceSampler::lattice_penetration`] keeps of the points scanned so far: the
/// largest ρ² and |u_x| − L/2 along the cylinder, the largest depth beyond it into a head.
#[derive(Clone, Copy, Debug, Default)]
struct Extrema {
    rho2: f64,
    beyond: f64,
    head: f64,
}

/// [`scan`] compiled with AVX2 (no fused multiply-adds: the portable path's numbers).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn scan_avx2(group: &PointGroup, coordinates: &[[f64; 3]], shape: &TankShape, ext: &mut Extrema) {
    scan::<8>(group, coordinates, shape, ext)
}

/// The positions of a group's points, `C` at a time (C divides [`CHUNK`]): u_p = Σ_k S_pk c_k
/// over the support in its order, then their share of the [`Extrema`].
#[inline(always)]
fn scan<const C: usize>(
    group: &PointGroup,
    coordinates: &[[f64; 3]],
    shape: &TankShape,
    ext: &mut Extrema,
) {
    let heads = shape.head_depth > 0.0;
    let stride = group.stride();
    for first in (0..stride).step_by(C) {
        let mut u = [[0.0; C]; 3];
        for (k, c) in coordinates.iter().enumerate() {
            let column: &[f64; C] =
                group.shapes[k * stride + first..][..C].try_into().expect("a chunk");
            for (i, ui) in u.iter_mut().enumerate() {
                for j in 0..C {
                    ui[j] += column[j] * c[i];
                }
            }
        }
        let [ux, uy, uz] = &u;
        for ((x, y), z) in ux.iter().zip(uy).zip(uz) {
            let beyond = x.abs() - shape.half_length;
            if heads && beyond > 0.0 {
                ext.head = ext.head.max(shape.largest_depth(&Vector3::new(*x, *y, *z)));
            } else {
                ext.rho2 = ext.rho2.max(y * y + z * z);
                ext.beyond = ext.beyond.max(beyond);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{MeshParameters, SimulationConfig};
    use crate::integrator::statics::hydrostatic_start;

    /// The direct boundary lattice is the sampler's boundary, point for point; the chunked
    /// evaluation gives the matrix product's largest depth to the bit, on states that
    /// penetrate the shell, the flat ends and the heads of a moved, rolled tank.
    #[test]
    fn the_fast_lattice_is_the_samplers_boundary_and_the_products_depth() {
        for (mesh, heads, n) in [((1, 3, 2), 0.0, 9), ((2, 2, 3), 0.5, 4), ((1, 1, 1), 0.0, 2)] {
            let mut config = SimulationConfig {
                mesh: MeshParameters { nx: mesh.0, ny: mesh.1, nz: mesh.2 },
                ..Default::default()
            };
            config.tank.head_depth = heads;
            let model = Model::new(&config).expect("model");
            let direct = LiquidSampler::boundary_lattice(&model, n);
            let full = LiquidSampler::with_points_per_edge(&model, n).boundary_points();
            assert_eq!(direct, full, "mesh {mesh:?}, n {n}");
            let sampler = SurfaceSampler::new(&model, n);
            let mut x = model.reference_state();
            hydrostatic_start(&model, &mut x);
            let tank = TankKinematics::at_rest(&[0.2, -0.1, 0.05, 0.04, -0.03, 0.02]);
            let turned = tank.rotation;
            for (step, stretch) in [1.0, 1.02, 1.07].into_iter().enumerate() {
                let mut y = x.clone();
                for a in 0..y.ncols() {
                    let mut r = column3(&y, a);
                    r.x *= stretch;
                    r.y += 0.01 * step as f64 * r.z;
                    let mut r = turned * r;
                    if a % 4 == 0 {
                        r += tank.position;
                    }
                    for i in 0..3 {
                        y[(i, a)] = r[i];
                    }
                }
                let reference = sampler.lattice_penetration_by_product(&model, &y, &tank);
                let fast = sampler.lattice_penetration(&model, &y, &tank);
                assert_eq!(fast, reference, "mesh {mesh:?}, stretch {stretch}");
                for path in [KernelPath::Portable, KernelPath::Avx2] {
                    let on_path = sampler.clone().with_path(path);
                    let got = on_path.lattice_penetration(&model, &y, &tank);
                    assert_eq!(got, reference, "mesh {mesh:?}, stretch {stretch}, {path:?}");
                }
                assert!(step == 0 || fast > 0.0, "stretch {stretch} penetrates");
            }
        }
    }
}
