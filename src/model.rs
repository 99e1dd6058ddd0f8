//! The assembled liquid–tank system: global forces, tangents and measured quantities.
//!
//! Coordinates are stored as a 3×n matrix X (n = 4 × nodes scalar DOFs, column 4·node + m),
//! whose column-major memory is the DOF vector with index 3a + i. The equation of motion is
//! (paper eq. 18, assembled)
//!
//! ```text
//! M̄ Ẍᵀ = Q(X, Ẋ, t)ᵀ,   Q = Q_gravity + Q_contact − Q_internal,
//! ```
//!
//! with the constant scalar mass matrix M̄ (M = M̄ ⊗ I3, docs/method.md §2), factorized once.

use crate::config::{SimulationConfig, VolumetricRule};
use crate::element::batched_mesh::MeshForceKernel;
use crate::element::brick::{mass_integrals, BrickElement, PRESSURE_FUNCTIONS};
use crate::element::fluid::{internal_forces, internal_tangent, DilatationMoments, FluidMaterial};
use crate::element::iteration::{
    iteration_matrix as element_iteration_matrix, IterationTerms, IterationWorkspace,
};
use crate::element::quadrature::gauss_legendre_01;
use crate::element::{ElementCoordinates, ElementMatrix, ELEMENT_DOFS, SHAPE_FUNCTIONS};
use crate::linalg::{
    prefers_band_layout, BandLayout, BandMatrix, NewtonMatrix, OutOfMemory, SymmetricBandedCholesky,
};
use crate::mesh::{LiquidMesh, Side};
use crate::tank::contact::{ContactLaw, PointContact, WallFrame};
use crate::tank::motion::TankKinematics;
use crate::tank::{Penetration, TankShape};
use nalgebra::{DMatrix, Matrix3, Vector3};
use std::sync::Arc;
use std::time::Instant;

/// A contact sample point on the liquid's boundary.
#[derive(Clone, Debug)]
pub struct ContactSample {
    pub element: usize,
    /// Shape-function values at the point.
    pub shape: [f64; SHAPE_FUNCTIONS],
    /// The shape functions that do not vanish at the point (on a face, about half).
    pub support: Vec<u8>,
    /// Tributary reference area \[m²\].
    pub area: f64,
}

/// Everything one force evaluation yields.
#[derive(Clone, Debug)]
pub struct ForceEvaluation {
    /// Q = Q_gravity + Q_contact − Q_internal (3×n).
    pub total: DMatrix<f64>,
    /// Force of the liquid on the tank, world \[N\].
    pub force_on_tank: Vector3<f64>,
    /// Its moment about the tank origin, world [N·m].
    pub moment_on_tank: Vector3<f64>,
    /// Penalty energy \[J\].
    pub penalty_energy: f64,
    /// Contact energy \[J\].
    pub contact_energy: f64,
    /// ∫J dV0 \[m³\].
    pub volume: f64,
    /// min J over the quadrature points.
    pub min_jacobian: f64,
    /// Largest penetration \[m\].
    pub max_penetration: f64,
}

/// Wall time of the two parts of a force evaluation \[s\] (for the performance report).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ForceTimes {
    /// Element internal forces \[s\].
    pub element_forces: f64,
    /// Contact search and forces \[s\].
    pub contact: f64,
}

/// The assembled model.
pub struct Model {
    pub mesh: LiquidMesh,
    pub elements: Vec<BrickElement>,
    pub material: FluidMaterial,
    /// The all-elements force kernel of the Full rule (`element::batched_mesh`); None for the
    /// other rules, whose forces come element by element from `fluid::internal_forces`.
    pub force_kernel: Option<MeshForceKernel>,
    /// Contact sample points, grouped by element.
    pub samples: Vec<ContactSample>,
    /// The range of `samples` on each element.
    pub element_samples: Vec<std::ops::Range<usize>>,
    pub shape: TankShape,
    pub law: ContactLaw,
    /// Factorized scalar mass matrix M̄ (n×n).
    pub mass: SymmetricBandedCholesky,
    /// m_a = ∫ρ s_a dV0 per scalar DOF (gravity m ⊗ g; centroid Σ m_a X_a / m).
    pub first_moment: Vec<f64>,
    /// Liquid mass \[kg\].
    pub total_mass: f64,
    /// Reference volume \[m³\].
    pub reference_volume: f64,
    /// Gravity vector, world [m/s²].
    pub gravity: Vector3<f64>,
    /// The band layout of the Newton matrices ([`Model::newton_matrix`]): Some when the band
    /// factorization is the faster ([`Model::band_layout`], [`prefers_band_layout`]), None for
    /// the dense matrices of small meshes.
    pub newton_layout: Option<Arc<BandLayout>>,
}

/// Why a model cannot be built.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError(pub String);

impl Model {
    /// Meshes the liquid and precomputes every constant of the model.
    pub fn new(config: &SimulationConfig) -> Result<Self, ModelError> {
        let mesh = LiquidMesh::new(&config.tank, config.fill_height, &config.mesh);
        let rho = config.liquid.density;
        let n = 4 * mesh.node_count();
        let mut elements = Vec::with_capacity(mesh.elements.len());
        let mut first_moment = vec![0.0; n];
        let with_reduced = config.solver.volumetric_rule == VolumetricRule::Reduced;
        let mut mass_entries = Vec::new();
        for (e, el) in mesh.elements.iter().enumerate() {
            let reference = mesh.element_reference(e);
            let brick = BrickElement::new(
                el.nodes,
                el.size,
                &reference,
                config.solver.quadrature,
                with_reduced,
            )
            .map_err(|d| {
                ModelError(format!(
                    "element {e} has det J0 = {} at {:?}",
                    d.det_j0, d.natural_coordinates
                ))
            })?;
            let (m_el, first) = mass_integrals(&reference, el.size, rho);
            for a in 0..SHAPE_FUNCTIONS {
                let ga = global_scalar(&brick, a);
                first_moment[ga] += first[a];
                for b in 0..SHAPE_FUNCTIONS {
                    mass_entries.push((ga, global_scalar(&brick, b), m_el[(a, b)]));
                }
            }
            elements.push(brick);
        }
        let mass = SymmetricBandedCholesky::from_entries(n, &mass_entries)
            .ok_or_else(|| ModelError("the mass matrix is not positive definite".into()))?;
        let total_mass: f64 = (0..mesh.node_count()).map(|k| first_moment[4 * k]).sum();
        let reference_volume = total_mass / rho;
        let samples = contact_samples(&mesh, config.contact.points_per_edge);
        let element_samples = (0..elements.len())
            .map(|e| {
                let first = samples.partition_point(|s| s.element < e);
                first..samples.partition_point(|s| s.element <= e)
            })
            .collect();
        let material = FluidMaterial {
            viscosity: config.liquid.viscosity,
            bulk_modulus: config.liquid.bulk_modulus,
            bulk_viscosity: config.liquid.bulk_viscosity,
            rule: config.solver.volumetric_rule,
            shear_modulus: config.liquid.shear_stabilization,
            dilatation_modulus: config.liquid.dilatation_modulus,
            // skipped when negligible (config::VISCOUS_DAMPING_THRESHOLD)
            include_viscous: config.liquid.viscosity > 0.0
                && config.viscous_damping_estimate() >= config.solver.viscous_threshold,
        };
        let force_kernel = (material.rule == VolumetricRule::Full)
            .then(|| MeshForceKernel::new(&elements, config.solver.quadrature));
        let layout = Self::band_layout(&config.mesh);
        let newton_layout =
            prefers_band_layout(layout.order, layout.bandwidth).then(|| Arc::new(layout));
        Ok(Model {
            mesh,
            elements,
            material,
            force_kernel,
            samples,
            element_samples,
            shape: TankShape {
                radius: config.tank.radius,
                half_length: 0.5 * config.tank.cylinder_length,
                head_depth: config.tank.head_depth,
            },
            law: ContactLaw {
                stiffness: config.contact.stiffness,
                damping: config.contact.damping,
                hunt_crossley: config.contact.hunt_crossley,
                friction: config.contact.friction,
                slip_speed: config.contact.friction_slip_speed,
            },
            mass,
            first_moment,
            total_mass,
            reference_volume,
            gravity: Vector3::new(0.0, 0.0, -config.gravity),
            newton_layout,
        })
    }

    /// The band layout of a mesh's 3n × 3n Newton matrices: the mesh's (nx+1)(ny+1)(nz+1)
    /// node grid with its 12 degrees of freedom a node (4 coordinate vectors × 3 components,
    /// DOF 3(4 node + m) + i), the axis with most nodes slowest ([`BandLayout::for_grid`]).
    /// Every element, contact point and mass entry couples only the nodes of one element, so
    /// the band holds them all.
    pub fn band_layout(mesh: &crate::config::MeshParameters) -> BandLayout {
        BandLayout::for_grid([mesh.nx + 1, mesh.ny + 1, mesh.nz + 1], 12)
    }

    /// Scale of the pressure's geometric stiffness per unit mass, g·depth / L² [1/s²], with
    /// the liquid's depth 2R (at most) and L the shortest element edge: the hydrostatic
    /// pressure ρ g depth over an element's size. An implicit step's Newton matrix leaves the
    /// geometric stiffness out while c_K times this stays below 1 % of c_M
    /// (`integrator::liquid`).
    pub fn geometric_stiffness_scale(&self) -> f64 {
        let shortest = self.elements.iter().flat_map(|el| el.size).fold(f64::INFINITY, f64::min);
        self.gravity.norm() * 2.0 * self.shape.radius / (shortest * shortest)
    }

    /// The gradients of every element's dilatation moments, ∂m_i/∂X = Γ_i (`element::fluid`),
    /// as the columns of a 3n × 4·elements matrix in the DOF order 3a + i (element e's
    /// moment i in column 4e + i): the stiffness k_d Σ Γ_i Γ_iᵀ of the moments' energy is
    /// k_d times this matrix times its transpose. None without dilatation moments.
    pub fn dilatation_gradients(&self, x: &DMatrix<f64>) -> Option<DMatrix<f64>> {
        if self.material.dilatation_modulus <= 0.0 {
            return None;
        }
        let mut g =
            DMatrix::zeros(3 * self.scalar_dofs(), PRESSURE_FUNCTIONS * self.elements.len());
        let coords: Vec<_> = (0..self.elements.len()).map(|e| self.gather(e, x)).collect();
        let gradients = match &self.force_kernel {
            Some(kernel) => kernel.dilatation_gradients(&self.elements, &coords),
            None => self
                .elements
                .iter()
                .zip(&coords)
                .map(|(brick, ex)| DilatationMoments::at(brick, ex).gamma)
                .collect(),
        };
        for (e, (brick, gammas)) in self.elements.iter().zip(&gradients).enumerate() {
            for (i, gamma) in gammas.iter().enumerate() {
                let mut column = g.column_mut(PRESSURE_FUNCTIONS * e + i);
                for a in 0..SHAPE_FUNCTIONS {
                    let ga = global_scalar(brick, a);
                    for c in 0..3 {
                        column[3 * ga + c] += gamma[(c, a)];
                    }
                }
            }
        }
        Some(g)
    }

    /// Number of scalar DOFs n (4 per node); the state has 3n numbers.
    pub fn scalar_dofs(&self) -> usize {
        self.first_moment.len()
    }

    /// Reference coordinates (tank frame) as a 3×n state.
    pub fn reference_state(&self) -> DMatrix<f64> {
        let mut x = DMatrix::zeros(3, self.scalar_dofs());
        for (k, node) in self.mesh.nodes.iter().enumerate() {
            for (m, vector) in node.iter().enumerate() {
                set_column3(&mut x, 4 * k + m, vector);
            }
        }
        x
    }

    /// Gathers the element coordinates ē (3×32) of element e from a global state.
    pub fn gather(&self, e: usize, x: &DMatrix<f64>) -> ElementCoordinates {
        let mut out = ElementCoordinates::zeros();
        for a in 0..SHAPE_FUNCTIONS {
            out.set_column(a, &column3(x, global_scalar(&self.elements[e], a)));
        }
        out
    }

    /// Liquid centroid Σ m_a X_a / m (world) \[m\].
    pub fn centroid(&self, x: &DMatrix<f64>) -> Vector3<f64> {
        let mut c = Vector3::zeros();
        for (a, m) in self.first_moment.iter().enumerate() {
            if *m != 0.0 {
                c += *m * column3(x, a);
            }
        }
        c / self.total_mass
    }

    /// Momentum P = ∫ρ ṙ dV0 = Σ_a m_a V_a [kg·m/s].
    pub fn momentum(&self, v: &DMatrix<f64>) -> Vector3<f64> {
        let mut p = Vector3::zeros();
        for (a, m) in self.first_moment.iter().enumerate() {
            if *m != 0.0 {
                p += *m * column3(v, a);
            }
        }
        p
    }

    /// Kinetic energy ½ Σ_i v_iᵀ M̄ v_i \[J\].
    pub fn kinetic_energy(&self, v: &DMatrix<f64>) -> f64 {
        0.5 * v.component_mul(&self.mass.multiply_components(v)).sum()
    }

    /// Solves M̄ Aᵀ = Qᵀ: the accelerations of a force (3×n).
    pub fn accelerations(&self, q: &DMatrix<f64>) -> DMatrix<f64> {
        let mut rhs = q.transpose();
        self.mass.solve_in_place(&mut rhs);
        rhs.transpose()
    }

    /// Evaluates every force at state (X, Ẋ) with the tank at `tank`.
    pub fn forces(
        &self,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
    ) -> ForceEvaluation {
        self.forces_timed(x, v, tank).0
    }

    /// [`Model::forces`] and the wall time of its element and contact parts.
    pub fn forces_timed(
        &self,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
    ) -> (ForceEvaluation, ForceTimes) {
        let mut time = ForceTimes::default();
        let n = self.scalar_dofs();
        let mut total = DMatrix::zeros(3, n);
        for (a, m) in self.first_moment.iter().enumerate() {
            for i in 0..3 {
                total[(i, a)] = m * self.gravity[i];
            }
        }
        let mut eval = ForceEvaluation {
            total,
            force_on_tank: Vector3::zeros(),
            moment_on_tank: Vector3::zeros(),
            penalty_energy: 0.0,
            contact_energy: 0.0,
            volume: 0.0,
            min_jacobian: f64::INFINITY,
            max_penetration: 0.0,
        };
        let frame = WallFrame::new(tank);
        let start = Instant::now();
        let ex: Vec<ElementCoordinates> =
            (0..self.elements.len()).map(|e| self.gather(e, x)).collect();
        let ev: Vec<ElementCoordinates> =
            (0..self.elements.len()).map(|e| self.gather(e, v)).collect();
        let internal = match &self.force_kernel {
            Some(kernel) => kernel.internal_forces(&self.elements, &self.material, &ex, &ev),
            None => (0..self.elements.len())
                .map(|e| internal_forces(&self.elements[e], &self.material, &ex[e], &ev[e]))
                .collect(),
        };
        time.element_forces = start.elapsed().as_secs_f64();
        for f in &internal {
            eval.penalty_energy += f.energy;
            eval.volume += f.volume;
            eval.min_jacobian = eval.min_jacobian.min(f.min_jacobian);
        }
        let start = Instant::now();
        for (e, f) in internal.into_iter().enumerate() {
            // the element's share of Q: −internal + Σ over its contact samples of f sᵀ,
            // scattered once
            let mut q_el = -f.force;
            for s in &self.samples[self.element_samples[e].clone()] {
                let r = sample_position(&ex[e], s);
                let rdot = || sample_position(&ev[e], s);
                let contacts = self.law.point_forces(&self.shape, &frame, s.area, &r, rdot);
                for c in contacts.as_slice() {
                    eval.max_penetration = eval.max_penetration.max(c.depth);
                    eval.contact_energy += c.energy;
                    eval.force_on_tank -= c.force;
                    eval.moment_on_tank -= (c.wall_point - tank.position).cross(&c.force);
                    for &a in &s.support {
                        let mut col = q_el.fixed_view_mut::<3, 1>(0, a as usize);
                        col += s.shape[a as usize] * c.force;
                    }
                }
            }
            self.scatter_add(e, &q_el, &mut eval.total);
        }
        time.contact = start.elapsed().as_secs_f64();
        (eval, time)
    }

    /// Adds an element's 3×32 generalized force to the global one.
    fn scatter_add(&self, e: usize, q_el: &ElementCoordinates, total: &mut DMatrix<f64>) {
        let brick = &self.elements[e];
        for a in 0..SHAPE_FUNCTIONS {
            let g = global_scalar(brick, a);
            for i in 0..3 {
                total[(i, g)] += q_el[(i, a)];
            }
        }
    }

    /// Calls `f` for every wall contact of every sample point, with its tangents.
    fn for_each_contact(
        &self,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
        mut f: impl FnMut(&BrickElement, &ContactSample, &PointContact),
    ) {
        let frame = WallFrame::new(tank);
        let mut scratch = ContactScratch::default();
        for (e, brick) in self.elements.iter().enumerate() {
            let (ex, ev) = (self.gather(e, x), self.gather(e, v));
            self.element_contacts(e, &ex, &ev, &frame, &mut scratch, |s, c| f(brick, s, c));
        }
    }

    /// Calls `f` for every wall contact of element e's sample points (coordinates `ex`,
    /// velocities `ev`), with its tangents.
    fn element_contacts(
        &self,
        e: usize,
        ex: &ElementCoordinates,
        ev: &ElementCoordinates,
        frame: &WallFrame,
        scratch: &mut ContactScratch,
        mut f: impl FnMut(&ContactSample, &PointContact),
    ) {
        for s in &self.samples[self.element_samples[e].clone()] {
            let r = sample_position(ex, s);
            let rdot = || sample_position(ev, s);
            let ContactScratch { walls, contacts } = scratch;
            self.law.point_contacts(&self.shape, frame, s.area, &r, rdot, true, walls, contacts);
            for c in contacts.iter() {
                f(s, c);
            }
        }
    }

    /// The tangent of −Q: stiffness K = −∂Q/∂X and damping C = −∂Q/∂Ẋ, dense 3n×3n in the
    /// DOF order 3a + i.
    pub fn tangent(
        &self,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        self.tangent_with(&self.material, x, v, tank)
    }

    /// The tangent the Newton iterations use: the exact one without the two terms that are
    /// negligible against the penalty (the shear stabilization G ≈ 10⁻⁵ k and the water
    /// viscosity μ ≈ 10⁻⁷ c) but cost most of its assembly (96 directional derivatives per
    /// point each). Newton then converges as fast to the same solution (the residual is exact).
    pub fn iteration_tangent(
        &self,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let lean = FluidMaterial { shear_modulus: 0.0, include_viscous: false, ..self.material };
        self.tangent_with(&lean, x, v, tank)
    }

    /// The implicit integrator's iteration matrix c_M M + c_K K + c_C C with the lean tangent
    /// of [`Model::iteration_tangent`] (K = −∂Q/∂X, C = −∂Q/∂Ẋ, dense 3n×3n): the element
    /// shares come from the matrix-product kernel `element::iteration`, and everything is
    /// scattered once into one matrix (instead of assembling K and C and combining them).
    /// `terms` chooses the shear stabilization's stiffness and the geometric stiffness
    /// ([`IterationTerms`]): with [`IterationTerms::AT_REST`] at rest (Ẋ = 0) K is the exact
    /// tangent of [`Model::tangent`] (the viscous stiffness vanishes with the strain rate).
    #[allow(clippy::too_many_arguments)]
    pub fn iteration_matrix(
        &self,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
        c_m: f64,
        c_k: f64,
        c_c: f64,
        terms: IterationTerms,
    ) -> DMatrix<f64> {
        let dofs = 3 * self.scalar_dofs();
        let mut jac = DMatrix::zeros(dofs, dofs);
        self.assemble_iteration(&mut jac, x, v, tank, c_m, c_k, c_c, terms);
        jac
    }

    /// [`Model::iteration_matrix`] in the storage the Newton iterations use: scattered into
    /// band storage directly when the model has a band layout ([`Model::newton_layout`]),
    /// else dense. The band's memory is allocated fallibly (`sizing::reserve` has probed it
    /// before the model was built): an allocation that fails all the same is an error.
    #[allow(clippy::too_many_arguments)]
    pub fn newton_matrix(
        &self,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
        c_m: f64,
        c_k: f64,
        c_c: f64,
        terms: IterationTerms,
    ) -> Result<NewtonMatrix, OutOfMemory> {
        match &self.newton_layout {
            Some(layout) => {
                let mut jac = BandMatrix::zeros(layout.clone())?;
                self.assemble_iteration(&mut jac, x, v, tank, c_m, c_k, c_c, terms);
                Ok(NewtonMatrix::Band(jac))
            }
            None => {
                Ok(NewtonMatrix::Dense(self.iteration_matrix(x, v, tank, c_m, c_k, c_c, terms)))
            }
        }
    }

    /// Adds c_M M (M = M̄ ⊗ I3) to a Newton matrix of this model.
    pub fn add_mass(&self, jac: &mut NewtonMatrix, c_m: f64) {
        match jac {
            NewtonMatrix::Dense(a) => self.add_mass_to(a, c_m),
            NewtonMatrix::Band(a) => self.add_mass_to(a, c_m),
        }
    }

    fn add_mass_to(&self, jac: &mut impl Assembly, c_m: f64) {
        for (a, b, m) in self.mass.nonzeros() {
            for i in 0..3 {
                jac.add(3 * a + i, 3 * b + i, c_m * m);
            }
        }
    }

    /// Adds c_M M + c_K K + c_C C ([`Model::iteration_matrix`]) to `jac`.
    #[allow(clippy::too_many_arguments)]
    fn assemble_iteration(
        &self,
        jac: &mut impl Assembly,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
        c_m: f64,
        c_k: f64,
        c_c: f64,
        terms: IterationTerms,
    ) {
        let mut el_matrix = Box::new(ElementMatrix::zeros());
        let mut work = IterationWorkspace::default();
        let frame = WallFrame::new(tank);
        let mut scratch = ContactScratch::default();
        for (e, brick) in self.elements.iter().enumerate() {
            let ex = self.gather(e, x);
            let ev = self.gather(e, v);
            element_iteration_matrix(
                brick,
                &self.material,
                &ex,
                &ev,
                c_k,
                c_c,
                terms,
                &mut el_matrix,
                &mut work,
            );
            // the element's contact points into its own matrix, scattered once with it
            self.element_contacts(e, &ex, &ev, &frame, &mut scratch, |s, c| {
                add_point_tangent_to_element(
                    &mut el_matrix,
                    s,
                    &(c_k * c.stiffness + c_c * c.damping),
                );
            });
            add_element_matrix(jac, brick, &el_matrix);
        }
        self.add_mass_to(jac, c_m);
    }

    fn tangent_with(
        &self,
        material: &FluidMaterial,
        x: &DMatrix<f64>,
        v: &DMatrix<f64>,
        tank: &TankKinematics,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let dofs = 3 * self.scalar_dofs();
        let mut k_global = DMatrix::zeros(dofs, dofs);
        let mut c_global = DMatrix::zeros(dofs, dofs);
        let mut k_el = Box::new(ElementMatrix::zeros());
        let mut c_el = Box::new(ElementMatrix::zeros());
        for (e, brick) in self.elements.iter().enumerate() {
            let ex = self.gather(e, x);
            let ev = self.gather(e, v);
            internal_tangent(brick, material, &ex, &ev, &mut k_el, &mut c_el);
            add_element_matrix(&mut k_global, brick, &k_el);
            add_element_matrix(&mut c_global, brick, &c_el);
        }
        self.for_each_contact(x, v, tank, |brick, s, c| {
            add_point_tangent(&mut k_global, brick, &s.shape, &c.stiffness);
            add_point_tangent(&mut c_global, brick, &s.shape, &c.damping);
        });
        (k_global, c_global)
    }
}

/// Σ_a s_a e_a over a sample point's support (the shape functions that do not vanish
/// there): its position from the element's positions, its velocity from its velocities.
fn sample_position(e: &ElementCoordinates, s: &ContactSample) -> Vector3<f64> {
    let mut r = Vector3::zeros();
    for &a in &s.support {
        r += s.shape[a as usize] * e.fixed_view::<3, 1>(0, a as usize);
    }
    r
}

/// Where the entries of an assembled matrix go: a dense matrix or band storage.
trait Assembly {
    /// a_ij += v.
    fn add(&mut self, i: usize, j: usize, v: f64);
    /// a_(i0+i, j0+j) += block(i, j) for the 3×3 block of two coordinate vectors (i0, j0
    /// multiples of 3).
    fn add_block3(&mut self, i0: usize, j0: usize, block: impl Fn(usize, usize) -> f64);
}

impl Assembly for DMatrix<f64> {
    #[inline]
    fn add(&mut self, i: usize, j: usize, v: f64) {
        self[(i, j)] += v;
    }

    #[inline]
    fn add_block3(&mut self, i0: usize, j0: usize, block: impl Fn(usize, usize) -> f64) {
        for j in 0..3 {
            for i in 0..3 {
                self[(i0 + i, j0 + j)] += block(i, j);
            }
        }
    }
}

impl Assembly for BandMatrix {
    #[inline]
    fn add(&mut self, i: usize, j: usize, v: f64) {
        BandMatrix::add(self, i, j, v);
    }

    #[inline]
    fn add_block3(&mut self, i0: usize, j0: usize, block: impl Fn(usize, usize) -> f64) {
        BandMatrix::add_block3(self, i0, j0, block);
    }
}

/// Adds an element's 96×96 matrix (DOF order 3a + i) to a global one.
fn add_element_matrix(m: &mut impl Assembly, brick: &BrickElement, el: &ElementMatrix) {
    for b in 0..SHAPE_FUNCTIONS {
        let gb = global_scalar(brick, b);
        for a in 0..SHAPE_FUNCTIONS {
            let ga = global_scalar(brick, a);
            m.add_block3(3 * ga, 3 * gb, |i, j| el[(3 * a + i, 3 * b + j)]);
        }
    }
}

/// Adds −s sᵀ ⊗ T of a point force's derivative T to a tangent of −Q.
fn add_point_tangent(
    m: &mut impl Assembly,
    brick: &BrickElement,
    shape: &[f64; SHAPE_FUNCTIONS],
    t: &Matrix3<f64>,
) {
    for a in 0..SHAPE_FUNCTIONS {
        if shape[a] == 0.0 {
            continue;
        }
        let ga = global_scalar(brick, a);
        for b in 0..SHAPE_FUNCTIONS {
            if shape[b] == 0.0 {
                continue;
            }
            let gb = global_scalar(brick, b);
            let w = shape[a] * shape[b];
            m.add_block3(3 * ga, 3 * gb, |i, j| -(w * t[(i, j)]));
        }
    }
}

/// Adds −s sᵀ ⊗ T of a point force's derivative T to an element's matrix (over the point's
/// support only).
fn add_point_tangent_to_element(m: &mut ElementMatrix, s: &ContactSample, t: &Matrix3<f64>) {
    let n = ELEMENT_DOFS;
    let entries = m.as_mut_slice();
    for &b in &s.support {
        let b = b as usize;
        for &a in &s.support {
            let a = a as usize;
            let w = s.shape[a] * s.shape[b];
            for j in 0..3 {
                let column = &mut entries[(3 * b + j) * n + 3 * a..(3 * b + j) * n + 3 * a + 3];
                for (i, entry) in column.iter_mut().enumerate() {
                    *entry -= w * t[(i, j)];
                }
            }
        }
    }
}

/// Scratch space of the contact search of one sample point.
#[derive(Default)]
struct ContactScratch {
    walls: Vec<Penetration>,
    contacts: Vec<PointContact>,
}

/// Column a of a 3×n state as a vector.
#[inline]
pub fn column3(x: &DMatrix<f64>, a: usize) -> Vector3<f64> {
    Vector3::new(x[(0, a)], x[(1, a)], x[(2, a)])
}

/// Sets column a of a 3×n state.
#[inline]
pub fn set_column3(x: &mut DMatrix<f64>, a: usize, v: &Vector3<f64>) {
    for i in 0..3 {
        x[(i, a)] = v[i];
    }
}

/// Global scalar DOF of shape function a of an element: 4·node + m.
#[inline]
pub fn global_scalar(brick: &BrickElement, a: usize) -> usize {
    4 * brick.nodes[a / 4] + a % 4
}

/// n×n Gauss points on every boundary face, with their tributary reference areas.
fn contact_samples(mesh: &LiquidMesh, per_edge: usize) -> Vec<ContactSample> {
    let (pts, wts) = gauss_legendre_01(per_edge);
    let mut samples = Vec::new();
    for face in mesh.boundary_faces() {
        let el = &mesh.elements[face.element];
        let reference = mesh.element_reference(face.element);
        let (axis, value) = face.side.axis_and_value();
        let (s_axis, t_axis) = match face.side {
            Side::UMin | Side::UMax => (1, 2),
            Side::VMin | Side::VMax => (0, 2),
            Side::WMin | Side::WMax => (0, 1),
        };
        for (ps, ws) in pts.iter().zip(&wts) {
            for (pt, wt) in pts.iter().zip(&wts) {
                let mut xi = [0.0; 3];
                xi[axis] = value;
                xi[s_axis] = *ps;
                xi[t_axis] = *pt;
                // ∂r0/∂ξ_j = size_j ∂r0/∂x_j
                let mut vals = [0.0; SHAPE_FUNCTIONS];
                let mut grads = crate::element::shape::ShapeGradients::zeros();
                crate::element::shape::shape_functions(xi, el.size, &mut vals, &mut grads);
                let j0 = reference * grads;
                let ts: Vector3<f64> = j0.column(s_axis) * el.size[s_axis];
                let tt: Vector3<f64> = j0.column(t_axis) * el.size[t_axis];
                let area = ts.cross(&tt).norm() * ws * wt;
                let support =
                    (0..SHAPE_FUNCTIONS as u8).filter(|&a| vals[a as usize] != 0.0).collect();
                samples.push(ContactSample { element: face.element, shape: vals, support, area });
            }
        }
    }
    // grouped by element (stable: a face's points stay in order), see `Model::forces`
    samples.sort_by_key(|s| s.element);
    samples
}
