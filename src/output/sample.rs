//! The liquid's ANCF field sampled on a lattice for visualization.
//!
//! The mesh is structured (nx × ny × nz bricks, [`crate::mesh`]), so the samples form one
//! global lattice of (nx(n−1)+1) × (ny(n−1)+1) × (nz(n−1)+1) points for n points per element
//! edge, at the natural coordinates ξ = a/(n−1), a = 0…n−1, of every element. A point on a
//! face shared by two elements is written once (the field is continuous there: neighbours
//! share the nodal positions and gradients), so the sampled liquid is one conforming mesh of
//! (n−1)³ trilinear hexahedra per element, and its outer faces are its boundary.
//!
//! At each point:
//! - position r = ē s(ξ) (world), written in the tank frame, u = Aᵀ(r − R);
//! - velocity ṙ = ē̇ s(ξ) (world) and the velocity relative to the tank's rigid motion,
//!   Aᵀ(ṙ − Ṙ − ω × (r − R)) (tank frame);
//! - J = det F = det(ē ∇ₓs) / det(ē₀ ∇ₓs) (F = J_e J_0⁻¹, [`crate::element::brick`]);
//! - the penalty pressure p = −k(J − 1) (the static part of the incompressibility penalty;
//!   the bulk-viscosity part c J̇ is not included).
//!
//! J is evaluated at ξ moved inside the element by [`JACOBIAN_INSET`]: the mesh map is singular
//! at the two lower corners of the cross-section (the boundary turns by 180° there, see
//! [`crate::mesh::map`]), where det J_0 = 0 and J would be 0/0. Elsewhere the shift changes J
//! by O(10⁻³) of its variation over an element.

use crate::element::shape::{shape_functions, ShapeGradients};
use crate::element::SHAPE_FUNCTIONS;
use crate::model::Model;
use crate::tank::motion::TankKinematics;
use nalgebra::{DMatrix, Matrix3, SVector, Vector3};

/// How far inside the element (in natural coordinates) J is evaluated at boundary samples.
pub const JACOBIAN_INSET: f64 = 1e-3;
/// Near the singular lines of the mesh map, J is evaluated at the first of these insets where
/// det J_0 reaches this fraction of its element mean.
pub const SINGULAR_FRACTION: f64 = 0.2;
const SINGULAR_INSETS: [f64; 5] = [0.02, 0.05, 0.1, 0.15, 0.2];
/// Allowed points per element edge.
pub const POINTS_PER_EDGE_RANGE: std::ops::RangeInclusive<usize> = 3..=16;

/// The sampled liquid at one instant (tank-frame points, see the module doc).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SampledLiquid {
    /// Time \[s\].
    pub time: f64,
    /// Tank origin R, world \[m\].
    pub tank_position: [f64; 3],
    /// Tank orientation A (tank → world), row-major.
    pub tank_rotation: [[f64; 3]; 3],
    /// Sample positions, tank frame \[m\].
    pub points: Vec<[f64; 3]>,
    /// Sample positions, world frame \[m\].
    pub world_positions: Vec<[f64; 3]>,
    /// Velocity, world frame [m/s].
    pub velocity: Vec<[f64; 3]>,
    /// Velocity relative to the tank's rigid motion, tank frame [m/s].
    pub relative_velocity: Vec<[f64; 3]>,
    /// J = det F \[1\].
    pub jacobian: Vec<f64>,
    /// Penalty pressure −k(J − 1) \[Pa\].
    pub pressure: Vec<f64>,
}

/// A lattice point: its number and the shape-function values there.
pub type LatticePoint = (usize, SVector<f64, SHAPE_FUNCTIONS>);

/// Precomputed sampling of a model's mesh (built once per simulation).
#[derive(Clone, Debug)]
pub struct LiquidSampler {
    points_per_edge: usize,
    /// Lattice points per direction.
    dims: [usize; 3],
    /// Elements per direction.
    counts: [usize; 3],
    /// Shape-function values at the n³ local points (all elements have the same size).
    local_values: Vec<SVector<f64, SHAPE_FUNCTIONS>>,
    /// Parameter-coordinate gradients at the local points moved inside by JACOBIAN_INSET
    /// (the first n³ entries), then at points moved further in, near the singular lines.
    local_gradients: Vec<ShapeGradients>,
    /// Per element: the lattice points it evaluates, as (point, local point, entry of
    /// `local_gradients` for J).
    by_element: Vec<Vec<(u32, u32, u32)>>,
    /// 1 / det J_0 per lattice point.
    inverse_det_j0: Vec<f64>,
    /// Element number of each cell.
    cell_elements: Vec<u32>,
}

/// The global lattice of n points per element edge over the structured mesh: its size and the
/// element that evaluates each point (a point on a face shared by two elements belongs to the
/// one with the larger index along that direction's count, the last element keeping its far
/// face).
struct LatticeOwners {
    n: usize,
    counts: [usize; 3],
    /// Lattice points per direction.
    dims: [usize; 3],
    /// Element number of each element index (i, j, k).
    element_at: Vec<usize>,
}

impl LatticeOwners {
    fn new(model: &Model, n: usize) -> Self {
        assert!(n >= 2, "at least the element corners");
        let counts = model.mesh.counts;
        let mut element_at = vec![usize::MAX; counts[0] * counts[1] * counts[2]];
        for (e, el) in model.mesh.elements.iter().enumerate() {
            let [i, j, k] = el.index;
            element_at[(i * counts[1] + j) * counts[2] + k] = e;
        }
        LatticeOwners { n, counts, dims: counts.map(|c| c * (n - 1) + 1), element_at }
    }

    /// The element with index (i, j, k).
    fn element(&self, [i, j, k]: [usize; 3]) -> usize {
        self.element_at[(i * self.counts[1] + j) * self.counts[2] + k]
    }

    /// The element that evaluates lattice point (pi, pj, pk), and the point's local indices
    /// (a, b, c) in it.
    fn owner(&self, point: [usize; 3]) -> (usize, [usize; 3]) {
        let mut index = [0; 3];
        let mut local = [0; 3];
        for d in 0..3 {
            index[d] = (point[d] / (self.n - 1)).min(self.counts[d] - 1);
            local[d] = point[d] - index[d] * (self.n - 1);
        }
        (self.element(index), local)
    }

    /// The number of lattice point (pi, pj, pk).
    fn number(&self, [pi, pj, pk]: [usize; 3]) -> usize {
        (pi * self.dims[1] + pj) * self.dims[2] + pk
    }
}

impl LiquidSampler {
    /// The sampler of a model's mesh with `points_per_edge` samples per element edge
    /// (clamped to [`POINTS_PER_EDGE_RANGE`]).
    pub fn new(model: &Model, points_per_edge: usize) -> Self {
        let n = points_per_edge.clamp(*POINTS_PER_EDGE_RANGE.start(), *POINTS_PER_EDGE_RANGE.end());
        Self::with_points_per_edge(model, n)
    }

    /// The sampler with exactly `n` ≥ 2 samples per element edge (no clamp: the finer lattices
    /// of convergence studies, [`crate::output::surface`]).
    pub fn with_points_per_edge(model: &Model, n: usize) -> Self {
        let lattice = LatticeOwners::new(model, n);
        let (counts, dims) = (lattice.counts, lattice.dims);
        let size = model.elements.first().map(|e| e.size).unwrap_or([1.0; 3]);
        let step = 1.0 / (n - 1) as f64;
        let mut local_values = Vec::with_capacity(n * n * n);
        let mut local_gradients = Vec::with_capacity(n * n * n);
        let mut values = [0.0; SHAPE_FUNCTIONS];
        let mut gradients = ShapeGradients::zeros();
        for a in 0..n {
            for b in 0..n {
                for c in 0..n {
                    let xi = [a as f64 * step, b as f64 * step, c as f64 * step];
                    shape_functions(xi, size, &mut values, &mut gradients);
                    local_values.push(SVector::from_column_slice(&values));
                    let inset = xi.map(|t| t.clamp(JACOBIAN_INSET, 1.0 - JACOBIAN_INSET));
                    shape_functions(inset, size, &mut values, &mut gradients);
                    local_gradients.push(gradients);
                }
            }
        }
        let local = |[a, b, c]: [usize; 3]| (a * n + b) * n + c;
        let references: Vec<_> =
            (0..model.mesh.elements.len()).map(|e| model.mesh.element_reference(e)).collect();
        let point_count = dims[0] * dims[1] * dims[2];
        let mut by_element = vec![Vec::new(); model.mesh.elements.len()];
        let mut inverse_det_j0 = vec![0.0; point_count];
        let box_volume = size[0] * size[1] * size[2];
        for pi in 0..dims[0] {
            for pj in 0..dims[1] {
                for pk in 0..dims[2] {
                    let point = [pi, pj, pk];
                    let (e, abc) = lattice.owner(point);
                    let p = lattice.number(point);
                    let l = local(abc);
                    let mut gradient = l;
                    let mut det = (references[e] * local_gradients[l]).determinant();
                    // near the singular lines of the mesh map det J_0 → 0 and J = det J_e / det J_0
                    // is meaningless: move further inside until det J_0 is a fair fraction of its mean
                    let mean = model.elements[e].volume / box_volume;
                    if det < SINGULAR_FRACTION * mean {
                        let xi = abc.map(|t| t as f64 * step);
                        for inset in SINGULAR_INSETS {
                            let moved = xi.map(|t| t.clamp(inset, 1.0 - inset));
                            shape_functions(moved, size, &mut values, &mut gradients);
                            let d = (references[e] * gradients).determinant();
                            if d > det {
                                det = d;
                                gradient = local_gradients.len();
                                local_gradients.push(gradients);
                                if d >= SINGULAR_FRACTION * mean {
                                    break;
                                }
                                // keep the best so far; the table grows by a few entries
                            }
                        }
                    }
                    inverse_det_j0[p] = 1.0 / det;
                    by_element[e].push((p as u32, l as u32, gradient as u32));
                }
            }
        }
        let mut sampler = LiquidSampler {
            points_per_edge: n,
            dims,
            counts,
            local_values,
            local_gradients,
            by_element,
            inverse_det_j0,
            cell_elements: Vec::new(),
        };
        sampler.cell_elements = (0..sampler.cell_count())
            .map(|cell| {
                let [ci, cj, ck] = sampler.cell_index(cell);
                lattice.element([ci / (n - 1), cj / (n - 1), ck / (n - 1)]) as u32
            })
            .collect();
        sampler
    }

    /// Samples per element edge.
    pub fn points_per_edge(&self) -> usize {
        self.points_per_edge
    }

    /// Lattice points per direction (along, across, vertical).
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Number of sample points.
    pub fn point_count(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Number of hexahedral cells, (n−1)³ per element.
    pub fn cell_count(&self) -> usize {
        (self.dims[0] - 1) * (self.dims[1] - 1) * (self.dims[2] - 1)
    }

    /// Lattice index (i, j, k) of a cell's first corner.
    fn cell_index(&self, cell: usize) -> [usize; 3] {
        let [_, ny, nz] = self.dims.map(|d| d - 1);
        [cell / (ny * nz), (cell / nz) % ny, cell % nz]
    }

    /// The 8 point numbers of a cell in VTK_HEXAHEDRON order: the face at w = wₖ
    /// counter-clockwise about +w ((0,0,0), (1,0,0), (1,1,0), (0,1,0) in (u, v, w) offsets),
    /// then the face above it. The map (u, v, w) → (x, y, z) is right-handed (det J_0 > 0), so
    /// every cell has a positive volume.
    pub fn cell(&self, cell: usize) -> [usize; 8] {
        let [i, j, k] = self.cell_index(cell);
        let p = |di: usize, dj: usize, dk: usize| {
            ((i + di) * self.dims[1] + (j + dj)) * self.dims[2] + (k + dk)
        };
        [
            p(0, 0, 0),
            p(1, 0, 0),
            p(1, 1, 0),
            p(0, 1, 0),
            p(0, 0, 1),
            p(1, 0, 1),
            p(1, 1, 1),
            p(0, 1, 1),
        ]
    }

    /// The lattice points on the boundary of the parameter box (the liquid's boundary: every
    /// outer face of the structured mesh is a wall or the free surface, [`crate::mesh`]),
    /// grouped by the element that evaluates them: (element, [(point, shape-function values)]).
    /// The values are those [`LiquidSampler::sample_into`] evaluates the written `points` with.
    pub fn boundary_points(&self) -> Vec<(usize, Vec<LatticePoint>)> {
        let [di, dj, dk] = self.dims;
        let on_boundary = |p: usize| {
            let (i, j, k) = (p / (dj * dk), (p / dk) % dj, p % dk);
            i == 0 || j == 0 || k == 0 || i + 1 == di || j + 1 == dj || k + 1 == dk
        };
        self.by_element
            .iter()
            .enumerate()
            .map(|(e, points)| {
                let on: Vec<_> = points
                    .iter()
                    .filter(|&&(p, _, _)| on_boundary(p as usize))
                    .map(|&(p, l, _)| (p as usize, self.local_values[l as usize]))
                    .collect();
                (e, on)
            })
            .filter(|(_, on)| !on.is_empty())
            .collect()
    }

    /// [`LiquidSampler::boundary_points`] of the lattice of `n` ≥ 2 points per element edge,
    /// computed directly: the same points, owners and order, without building the sampler
    /// (whose det J_0 at every point of the volume the boundary does not need).
    pub fn boundary_lattice(model: &Model, n: usize) -> Vec<(usize, Vec<LatticePoint>)> {
        let lattice = LatticeOwners::new(model, n);
        let dims = lattice.dims;
        let size = model.elements.first().map(|e| e.size).unwrap_or([1.0; 3]);
        let step = 1.0 / (n - 1) as f64;
        let mut values = [0.0; SHAPE_FUNCTIONS];
        let mut gradients = ShapeGradients::zeros();
        let mut local_values: Vec<Option<SVector<f64, SHAPE_FUNCTIONS>>> = vec![None; n * n * n];
        let mut by_element = vec![Vec::new(); model.mesh.elements.len()];
        for pi in 0..dims[0] {
            let outer_i = pi == 0 || pi + 1 == dims[0];
            for pj in 0..dims[1] {
                let outer_j = outer_i || pj == 0 || pj + 1 == dims[1];
                for pk in 0..dims[2] {
                    if !(outer_j || pk == 0 || pk + 1 == dims[2]) {
                        continue;
                    }
                    let point = [pi, pj, pk];
                    let (e, [a, b, c]) = lattice.owner(point);
                    let value = local_values[(a * n + b) * n + c].get_or_insert_with(|| {
                        let xi = [a as f64 * step, b as f64 * step, c as f64 * step];
                        shape_functions(xi, size, &mut values, &mut gradients);
                        SVector::from_column_slice(&values)
                    });
                    by_element[e].push((lattice.number(point), *value));
                }
            }
        }
        by_element.into_iter().enumerate().filter(|(_, on)| !on.is_empty()).collect()
    }

    /// The element a cell lies in.
    pub fn cell_element(&self, cell: usize) -> usize {
        self.cell_elements[cell] as usize
    }

    /// Elements per direction of the sampled mesh.
    pub fn element_counts(&self) -> [usize; 3] {
        self.counts
    }

    /// Samples state (x, v) (3×n each, see [`Model`]) with the tank at `tank`, into `out`
    /// (its buffers are reused).
    // Eight arguments: the state (x, v), the tank and the time it is sampled at, the model
    // and bulk modulus it is read with, and the output buffer; a struct bundling them would
    // exist for this one call.
    #[allow(clippy::too_many_arguments)]
    pub fn sample_into(
        &self,
        model: &Model,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
        bulk_modulus: f64,
        time: f64,
        out: &mut SampledLiquid,
    ) {
        let count = self.point_count();
        for buffer in [
            &mut out.points,
            &mut out.world_positions,
            &mut out.velocity,
            &mut out.relative_velocity,
        ] {
            buffer.clear();
            buffer.resize(count, [0.0; 3]);
        }
        out.jacobian.clear();
        out.jacobian.resize(count, 0.0);
        out.pressure.clear();
        out.pressure.resize(count, 0.0);
        out.time = time;
        let at = tank.rotation.transpose();
        out.tank_position = [tank.position.x, tank.position.y, tank.position.z];
        for (r, row) in out.tank_rotation.iter_mut().enumerate() {
            for (c, value) in row.iter_mut().enumerate() {
                *value = tank.rotation[(r, c)];
            }
        }
        let arr = |u: Vector3<f64>| [u.x, u.y, u.z];
        for (e, points) in self.by_element.iter().enumerate() {
            let ex = model.gather(e, x);
            let ev = model.gather(e, v);
            for &(p, l, g) in points {
                let (p, l, g) = (p as usize, l as usize, g as usize);
                let s = &self.local_values[l];
                let r: Vector3<f64> = ex * s;
                let rdot: Vector3<f64> = ev * s;
                let je: Matrix3<f64> = ex * self.local_gradients[g];
                let jac = je.determinant() * self.inverse_det_j0[p];
                let offset = r - tank.position;
                let relative = at * (rdot - tank.velocity - tank.angular_velocity.cross(&offset));
                out.points[p] = arr(at * offset);
                out.world_positions[p] = arr(r);
                out.velocity[p] = arr(rdot);
                out.relative_velocity[p] = arr(relative);
                out.jacobian[p] = jac;
                out.pressure[p] = -bulk_modulus * (jac - 1.0);
            }
        }
    }

    /// Samples a state into a new [`SampledLiquid`].
    pub fn sample(
        &self,
        model: &Model,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
        bulk_modulus: f64,
        time: f64,
    ) -> SampledLiquid {
        let mut out = SampledLiquid::default();
        self.sample_into(model, x, v, tank, bulk_modulus, time, &mut out);
        out
    }
}

/// Volume of a trilinear hexahedron (VTK_HEXAHEDRON corner order) \[m³\]: the 2×2×2 Gauss rule
/// integrates its Jacobian determinant (degree ≤ 2 per direction) exactly.
pub fn hexahedron_volume(corners: &[[f64; 3]; 8]) -> f64 {
    // (u, v, w) offsets of the VTK corners
    const OFFSETS: [[f64; 3]; 8] = [
        [0., 0., 0.],
        [1., 0., 0.],
        [1., 1., 0.],
        [0., 1., 0.],
        [0., 0., 1.],
        [1., 0., 1.],
        [1., 1., 1.],
        [0., 1., 1.],
    ];
    let g = 0.5 / 3f64.sqrt();
    let mut volume = 0.0;
    for gu in [0.5 - g, 0.5 + g] {
        for gv in [0.5 - g, 0.5 + g] {
            for gw in [0.5 - g, 0.5 + g] {
                let mut jac = Matrix3::<f64>::zeros();
                for (corner, o) in corners.iter().zip(OFFSETS.iter()) {
                    let f = |t: f64, c: f64| if c > 0.5 { t } else { 1.0 - t };
                    let df = |c: f64| if c > 0.5 { 1.0 } else { -1.0 };
                    let (fu, fv, fw) = (f(gu, o[0]), f(gv, o[1]), f(gw, o[2]));
                    let d = [df(o[0]) * fv * fw, fu * df(o[1]) * fw, fu * fv * df(o[2])];
                    for i in 0..3 {
                        for j in 0..3 {
                            jac[(i, j)] += corner[i] * d[j];
                        }
                    }
                }
                volume += 0.125 * jac.determinant();
            }
        }
    }
    volume
}

impl SampledLiquid {
    /// Volume of the sampled liquid: the sum of its hexahedra \[m³\].
    pub fn volume(&self, sampler: &LiquidSampler) -> f64 {
        (0..sampler.cell_count())
            .map(|c| {
                let ids = sampler.cell(c);
                hexahedron_volume(&ids.map(|i| self.points[i]))
            })
            .sum()
    }
}
