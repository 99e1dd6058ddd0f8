//! Exact-algebra checks of the brick: fast kernel against the reference kernel, forces
//! against finite differences of their energies, tangents against finite differences of the
//! forces, rigid motions free of force.

use super::brick::{straight_box, BrickElement};
use super::fluid::{internal_forces, internal_tangent, FluidMaterial};
use super::reference::{
    bulk_dissipation, flatten, penalty_energy, reference_forces, viscous_dissipation,
};
use super::{ElementCoordinates, ElementMatrix, ELEMENT_DOFS};
use crate::config::VolumetricRule;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Deterministic pseudo-random numbers in [−1, 1].
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn matrix(&mut self, scale: f64) -> ElementCoordinates {
        ElementCoordinates::from_fn(|_, _| scale * self.next())
    }
}

const SIZE: [f64; 3] = [1.2, 0.8, 0.6];

/// A curved reference element: a box with perturbed nodes and gradients.
fn curved_element(quadrature: usize) -> (BrickElement, ElementCoordinates) {
    let mut rng = Lcg(7);
    let e0 = straight_box(SIZE) + rng.matrix(0.04);
    (
        BrickElement::new([0, 1, 2, 3, 4, 5, 6, 7], SIZE, &e0, quadrature, true)
            .expect("valid element"),
        e0,
    )
}

fn material(rule: VolumetricRule, mu: f64, k: f64, c: f64) -> FluidMaterial {
    FluidMaterial {
        viscosity: mu,
        bulk_modulus: k,
        bulk_viscosity: c,
        rule,
        shear_modulus: 0.0,
        dilatation_modulus: 0.0,
        include_viscous: mu > 0.0,
    }
}

/// The same with the dilatation-moment stiffness k_d.
fn with_dilatation(mut m: FluidMaterial, kd: f64) -> FluidMaterial {
    m.dilatation_modulus = kd;
    m
}

/// Every rule, without and with the dilatation moments (k_d three times the penalty k of
/// the tests, so that a wrong term shows).
fn variants() -> Vec<(VolumetricRule, f64)> {
    RULES.iter().flat_map(|&r| [(r, 0.0), (r, 3e6)]).collect()
}

/// The same with the shear stabilization on.
fn with_shear(mut m: FluidMaterial, g: f64) -> FluidMaterial {
    m.shear_modulus = g;
    m
}

const RULES: [VolumetricRule; 3] =
    [VolumetricRule::Full, VolumetricRule::Reduced, VolumetricRule::MeanDilatation];

fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    let den: f64 = a.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
    num / den
}

#[test]
fn rigid_translation_and_rotation_give_no_force() {
    let (el, e0) = curved_element(3);
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.7)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), -0.4);
    let omega = Vector3::new(0.3, -1.1, 0.5);
    let shift = Vector3::new(3.0, -2.0, 1.0);
    let mut e = ElementCoordinates::zeros();
    let mut edot = ElementCoordinates::zeros();
    for a in 0..32 {
        let v: Vector3<f64> = e0.column(a).into_owned();
        let rv = rot * v;
        let is_position = a % 4 == 0;
        e.set_column(a, &(rv + if is_position { shift } else { Vector3::zeros() }));
        // velocity field ṙ = V + ω × (r − R): positions get V + ω×(Rv), gradients ω×(R g)
        edot.set_column(
            a,
            &(omega.cross(&rv)
                + if is_position { Vector3::new(1.0, 2.0, 3.0) } else { Vector3::zeros() }),
        );
    }
    for (rule, kd) in variants() {
        let mat = with_dilatation(with_shear(material(rule, 0.5, 1e6, 1e4), 1e3), kd);
        let f = internal_forces(&el, &mat, &e, &edot);
        assert!(f.force.norm() < 1e-8, "{rule:?} kd {kd}: |Q| = {}", f.force.norm());
    }
}

#[test]
fn fast_kernel_matches_reference_kernel() {
    for n in 2..=4 {
        let (el, e0) = curved_element(n);
        let mut rng = Lcg(11);
        let e = e0 + rng.matrix(0.05);
        let edot = rng.matrix(0.3);
        for (rule, kd) in variants() {
            let mat = with_dilatation(with_shear(material(rule, 2.0e3, 1e6, 1e4), 3.0e4), kd);
            let fast = internal_forces(&el, &mat, &e, &edot);
            let slow = reference_forces(&el, &mat, &e, &edot);
            let d = rel_diff(flatten(&fast.force).as_slice(), slow.as_slice());
            assert!(d < 1e-12, "n {n} {rule:?} kd {kd}: relative difference {d}");
            assert!(
                (fast.energy - penalty_energy(&el, &mat, &e)).abs()
                    <= 1e-12 * fast.energy.abs().max(1.0)
            );
        }
    }
}

/// Central differences of a scalar function of the 96 coordinates.
fn gradient_fd(f: impl Fn(&ElementCoordinates) -> f64, x: &ElementCoordinates, h: f64) -> Vec<f64> {
    (0..ELEMENT_DOFS)
        .map(|i| {
            let mut p = *x;
            let mut m = *x;
            p[i] += h;
            m[i] -= h;
            (f(&p) - f(&m)) / (2.0 * h)
        })
        .collect()
}

#[test]
fn penalty_force_is_gradient_of_its_energy() {
    let (el, e0) = curved_element(3);
    let mut rng = Lcg(5);
    let e = e0 + rng.matrix(0.05);
    let zero = ElementCoordinates::zeros();
    for (rule, kd) in variants() {
        let mat = with_dilatation(with_shear(material(rule, 0.0, 1e6, 0.0), 2.0e5), kd);
        let q = internal_forces(&el, &mat, &e, &zero).force;
        let fd = gradient_fd(|x| penalty_energy(&el, &mat, x), &e, 1e-6);
        let d = rel_diff(q.as_slice(), &fd);
        assert!(d < 1e-6, "{rule:?} kd {kd}: {d}");
    }
}

#[test]
fn damping_forces_are_gradients_of_their_dissipation_functions() {
    let (el, e0) = curved_element(3);
    let mut rng = Lcg(9);
    let e = e0 + rng.matrix(0.05);
    let edot = rng.matrix(0.2);
    for rule in RULES {
        // bulk viscosity alone; the configuration must be undeformed in volume for the k term
        // to vanish, so compare c-forces as differences with and without c.
        let with_c = material(rule, 0.0, 1e6, 1e4);
        let without_c = material(rule, 0.0, 1e6, 0.0);
        let q = internal_forces(&el, &with_c, &e, &edot).force
            - internal_forces(&el, &without_c, &e, &edot).force;
        let fd = gradient_fd(|v| bulk_dissipation(&el, &with_c, &e, v), &edot, 1e-6);
        let d = rel_diff(q.as_slice(), &fd);
        assert!(d < 1e-6, "{rule:?} bulk viscosity: {d}");
    }
    let visc = material(VolumetricRule::Full, 3.0, 1e6, 0.0);
    let no_visc = material(VolumetricRule::Full, 0.0, 1e6, 0.0);
    let q = internal_forces(&el, &visc, &e, &edot).force
        - internal_forces(&el, &no_visc, &e, &edot).force;
    let fd = gradient_fd(|v| viscous_dissipation(&el, &visc, &e, v), &edot, 1e-6);
    let d = rel_diff(q.as_slice(), &fd);
    assert!(d < 1e-6, "viscous: {d}");
}

fn matrix_fd(
    f: impl Fn(&ElementCoordinates) -> ElementCoordinates,
    x: &ElementCoordinates,
    h: f64,
) -> ElementMatrix {
    let mut m = ElementMatrix::zeros();
    for j in 0..ELEMENT_DOFS {
        let mut p = *x;
        let mut q = *x;
        p[j] += h;
        q[j] -= h;
        let col = (f(&p) - f(&q)) / (2.0 * h);
        for i in 0..ELEMENT_DOFS {
            m[(i, j)] = col[i];
        }
    }
    m
}

#[test]
fn tangents_match_finite_differences_of_the_force() {
    let (el, e0) = curved_element(3);
    let mut rng = Lcg(21);
    let e = e0 + rng.matrix(0.05);
    let edot = rng.matrix(0.3);
    for (rule, kd) in variants() {
        for mu in [0.0, 50.0] {
            let mat = with_dilatation(with_shear(material(rule, mu, 1e6, 1e4), 5.0e4), kd);
            let mut k = ElementMatrix::zeros();
            let mut c = ElementMatrix::zeros();
            internal_tangent(&el, &mat, &e, &edot, &mut k, &mut c);
            let k_fd = matrix_fd(|x| internal_forces(&el, &mat, x, &edot).force, &e, 1e-6);
            let c_fd = matrix_fd(|v| internal_forces(&el, &mat, &e, v).force, &edot, 1e-4);
            let dk = (k - k_fd).norm() / k_fd.norm();
            let dc = (c - c_fd).norm() / c_fd.norm();
            assert!(dk < 1e-6, "{rule:?} kd {kd} mu {mu}: stiffness {dk}");
            assert!(dc < 1e-6, "{rule:?} kd {kd} mu {mu}: damping {dc}");
        }
    }
}

/// The hydrostatic prestress state: J = 1 − ρg(H − Z)/k is reproduced exactly by a field
/// z = Z − ρg(HZ − Z²/2)/k, quadratic in Z (docs/method.md §3).
#[test]
fn hydrostatic_compression_is_representable() {
    let size = [1.0, 1.0, 1.0];
    let el = BrickElement::new([0; 8], size, &straight_box(size), 4, false).unwrap();
    let beta = 0.01; // ρg/k
    let height = 1.0;
    let mut e = straight_box(size);
    for (k, corner) in super::NODE_CORNERS.iter().enumerate() {
        let z = corner[2] as f64;
        e[(2, 4 * k)] = z - beta * (height * z - 0.5 * z * z);
        e[(2, 4 * k + 3)] = 1.0 - beta * (height - z);
    }
    let zero = ElementCoordinates::zeros();
    for p in &el.points {
        let f: Matrix3<f64> = e * p.gradient;
        let _ = (f, &zero);
    }
    let mat = material(VolumetricRule::Full, 0.0, 1.0, 0.0);
    let forces = internal_forces(&el, &mat, &e, &zero);
    // volume = ∫(1 − β(H − Z)) = 1 − β/2
    assert!((forces.volume - (1.0 - 0.5 * beta)).abs() < 1e-14);
    assert!((forces.min_jacobian - (1.0 - beta * (1.0 - 0.0694318442029737))).abs() < 1e-9);
}

#[test]
fn iteration_matrix_products_equal_the_loop_kernel() {
    use super::iteration::{iteration_matrix, IterationTerms, IterationWorkspace};
    let mut work = IterationWorkspace::default();
    for (rule, kd) in variants() {
        for q in [3, 4] {
            let (el, e0) = curved_element(q);
            let mut rng = Lcg(11 + q as u64);
            let e = e0 + rng.matrix(0.05);
            let edot = rng.matrix(0.3);
            let mat = with_dilatation(with_shear(material(rule, 1e-3, 2e6, 3e4), 10.0), kd);
            for with_shear in [false, true] {
                let g = if with_shear { mat.shear_modulus } else { 0.0 };
                let lean = FluidMaterial { shear_modulus: g, include_viscous: false, ..mat };
                let (mut k, mut c) =
                    (Box::new(ElementMatrix::zeros()), Box::new(ElementMatrix::zeros()));
                internal_tangent(&el, &lean, &e, &edot, &mut k, &mut c);
                let (ck, cc) = (3.1e-5, 6.2e-3);
                let expected = ck * *k + cc * *c;
                let mut got = Box::new(ElementMatrix::zeros());
                iteration_matrix(
                    &el,
                    &mat,
                    &e,
                    &edot,
                    ck,
                    cc,
                    IterationTerms { shear: with_shear, ..IterationTerms::PENALTY },
                    &mut got,
                    &mut work,
                );
                let d = rel_diff(got.as_slice(), expected.as_slice());
                assert!(
                    d < 1e-12,
                    "rule {rule:?} q {q} shear {with_shear}: relative difference {d:e}"
                );
            }
            // the shear term is not negligible in this check: G large enough to show
            let strong = with_shear(mat, 1e5);
            let (mut k, mut c) =
                (Box::new(ElementMatrix::zeros()), Box::new(ElementMatrix::zeros()));
            internal_tangent(
                &el,
                &FluidMaterial { include_viscous: false, ..strong },
                &e,
                &edot,
                &mut k,
                &mut c,
            );
            let mut got = Box::new(ElementMatrix::zeros());
            iteration_matrix(
                &el,
                &strong,
                &e,
                &edot,
                1.0,
                0.0,
                IterationTerms::AT_REST,
                &mut got,
                &mut work,
            );
            let mut without = Box::new(ElementMatrix::zeros());
            iteration_matrix(
                &el,
                &strong,
                &e,
                &edot,
                1.0,
                0.0,
                IterationTerms::PENALTY,
                &mut without,
                &mut work,
            );
            assert!(
                rel_diff(got.as_slice(), k.as_slice()) < 1e-12,
                "rule {rule:?} q {q}: strong shear"
            );
            assert!(
                rel_diff(without.as_slice(), k.as_slice()) > 1e-3,
                "rule {rule:?} q {q}: shear term too small to test"
            );
        }
    }
}

/// Without the geometric part the matrix is the material part alone: the same where the
/// pressure vanishes (p = k(J − 1) + cJ̇ = 0 in the reference state at rest), different
/// under pressure by the geometric stiffness, which is symmetric.
#[test]
fn iteration_matrix_without_geometric_part_differs_by_the_pressure_term() {
    use super::iteration::{iteration_matrix, IterationTerms, IterationWorkspace};
    let mut work = IterationWorkspace::default();
    let (el, e0) = curved_element(4);
    let mat = material(VolumetricRule::Full, 0.0, 2e6, 3e4);
    let zero = ElementCoordinates::zeros();
    let run = |e: &ElementCoordinates,
               edot: &ElementCoordinates,
               terms,
               work: &mut IterationWorkspace| {
        let mut m = Box::new(ElementMatrix::zeros());
        iteration_matrix(&el, &mat, e, edot, 3.1e-5, 6.2e-3, terms, &mut m, work);
        m
    };
    let (full, material_only) = (
        run(&e0, &zero, IterationTerms::PENALTY, &mut work),
        run(&e0, &zero, IterationTerms::MATERIAL, &mut work),
    );
    assert!(
        rel_diff(full.as_slice(), material_only.as_slice()) < 1e-14,
        "no pressure, no geometric stiffness"
    );
    let mut rng = Lcg(3);
    let (e, edot) = (e0 * 0.98 + rng.matrix(0.01), rng.matrix(0.2));
    let (full, material_only) = (
        run(&e, &edot, IterationTerms::PENALTY, &mut work),
        run(&e, &edot, IterationTerms::MATERIAL, &mut work),
    );
    let geometric = *full - *material_only;
    assert!(geometric.norm() > 1e-6 * full.norm(), "compressed: a geometric stiffness");
    assert!((geometric - geometric.transpose()).norm() < 1e-12 * geometric.norm(), "symmetric");
}

#[test]
fn mesh_kernel_forgets_a_non_finite_evaluation() {
    // the kernel keeps its buffers between calls: a NaN state (a diverging Newton iterate,
    // rejected by the integrator) must not leak into the next evaluation
    use super::batched_mesh::MeshForceKernel;
    let mut rng = Lcg(5);
    let sizes = [[1.2, 0.8, 0.6], [0.5, 1.7, 0.9]];
    let refs: Vec<ElementCoordinates> =
        sizes.iter().map(|&sz| straight_box(sz) + rng.matrix(0.04)).collect();
    let elements: Vec<BrickElement> = sizes
        .iter()
        .zip(&refs)
        .map(|(&sz, e0)| BrickElement::new([0; 8], sz, e0, 4, false).expect("valid"))
        .collect();
    let e: Vec<ElementCoordinates> = refs.iter().map(|e0| e0 + rng.matrix(0.05)).collect();
    let edot: Vec<ElementCoordinates> = refs.iter().map(|_| rng.matrix(0.3)).collect();
    let mat = with_shear(material(VolumetricRule::Full, 0.0, 1e6, 1e4), 1e3);
    for n in [1, 2] {
        let fresh = MeshForceKernel::new(&elements, 4).internal_forces(
            &elements[..n],
            &mat,
            &e[..n],
            &edot[..n],
        );
        let kernel = MeshForceKernel::new(&elements, 4);
        let mut poisoned = e.clone();
        poisoned[0][(1, 3)] = f64::NAN;
        let bad = kernel.internal_forces(&elements[..n], &mat, &poisoned[..n], &edot[..n]);
        assert!(bad[0].force.iter().any(|x| x.is_nan()), "the NaN shows in its own evaluation");
        let again = kernel.internal_forces(&elements[..n], &mat, &e[..n], &edot[..n]);
        for (a, b) in again.iter().zip(&fresh) {
            assert_eq!(a.force, b.force, "n {n}");
            assert_eq!((a.energy, a.volume, a.min_jacobian), (b.energy, b.volume, b.min_jacobian));
        }
    }
}

#[test]
fn mesh_kernel_equals_the_point_loop_for_every_element() {
    use super::batched_mesh::MeshForceKernel;
    for q in [2, 3, 4] {
        // elements of different sizes and curved references, each with its own state
        let mut rng = Lcg(11 + q as u64);
        let sizes = [[1.2, 0.8, 0.6], [0.5, 1.7, 0.9], [2.0, 0.4, 1.1]];
        let refs: Vec<ElementCoordinates> =
            sizes.iter().map(|&sz| straight_box(sz) + rng.matrix(0.04)).collect();
        let elements: Vec<BrickElement> = sizes
            .iter()
            .zip(&refs)
            .map(|(&sz, e0)| BrickElement::new([0; 8], sz, e0, q, false).expect("valid"))
            .collect();
        let e: Vec<ElementCoordinates> = refs.iter().map(|e0| e0 + rng.matrix(0.05)).collect();
        let edot: Vec<ElementCoordinates> = refs.iter().map(|_| rng.matrix(0.3)).collect();
        let kernel = MeshForceKernel::new(&elements, q);
        for mat in [
            material(VolumetricRule::Full, 1e-3, 2e6, 3e4),
            with_shear(material(VolumetricRule::Full, 0.0, 1e6, 1e4), 1e3),
        ] {
            // one element alone (the padded product) and all three together
            for n in [1, 3] {
                let fast = kernel.internal_forces(&elements[..n], &mat, &e[..n], &edot[..n]);
                for k in 0..n {
                    let slow = internal_forces(&elements[k], &mat, &e[k], &edot[k]);
                    let d = rel_diff(fast[k].force.as_slice(), slow.force.as_slice());
                    assert!(d < 1e-12, "q {q} element {k} of {n}: force differs by {d:e}");
                    assert!((fast[k].energy - slow.energy).abs() <= 1e-12 * slow.energy.abs());
                    assert!((fast[k].volume - slow.volume).abs() <= 1e-12 * slow.volume);
                    assert!((fast[k].min_jacobian - slow.min_jacobian).abs() <= 1e-12);
                }
            }
        }
    }
}

/// The dilatation moments' gradients Γ_i of the reference loop (`DilatationMoments::at`)
/// are the finite differences of the moments m_i.
#[test]
fn dilatation_gradients_are_the_moments_differences() {
    use super::fluid::DilatationMoments;
    for q in [3, 4] {
        let (el, e0) = curved_element(q);
        let mut rng = Lcg(23 + q as u64);
        let e = e0 + rng.matrix(0.05);
        let reference = DilatationMoments::at(&el, &e);
        for i in 0..reference.gamma.len() {
            let fd = gradient_fd(|x| DilatationMoments::at(&el, x).m[i], &e, 1e-6);
            let d = rel_diff(reference.gamma[i].as_slice(), &fd);
            assert!(d < 1e-7, "q {q} moment {i}: finite differences {d:e}");
        }
    }
}

/// Without the dilatation moments' rank-one terms the iteration matrix lacks exactly
/// c_K k_d Σ_i Γ_i Γ_iᵀ, for the product kernel and the loop-kernel fallback alike.
#[test]
fn iteration_matrix_without_the_dilatation_outer_terms_lacks_exactly_them() {
    use super::fluid::DilatationMoments;
    use super::iteration::{iteration_matrix, IterationTerms, IterationWorkspace};
    let mut work = IterationWorkspace::default();
    for (rule, kd) in variants().into_iter().filter(|v| v.1 > 0.0) {
        let (el, e0) = curved_element(4);
        let mut rng = Lcg(31);
        let e = e0 + rng.matrix(0.05);
        let edot = rng.matrix(0.3);
        let mat = with_dilatation(material(rule, 0.0, 2e6, 3e4), kd);
        let (ck, cc) = (3.1e-5, 6.2e-3);
        let mut whole = Box::new(ElementMatrix::zeros());
        let mut without = Box::new(ElementMatrix::zeros());
        for (terms, out) in [
            (IterationTerms::PENALTY, &mut whole),
            (IterationTerms { dilatation_outer: false, ..IterationTerms::PENALTY }, &mut without),
        ] {
            iteration_matrix(&el, &mat, &e, &edot, ck, cc, terms, out, &mut work);
        }
        let mut outer = ElementMatrix::zeros();
        for gamma in &DilatationMoments::at(&el, &e).gamma {
            let g = nalgebra::DVector::from_column_slice(gamma.as_slice());
            for (o, v) in outer.iter_mut().zip((ck * kd * &g * g.transpose()).iter()) {
                *o += v;
            }
        }
        let d = rel_diff((*without + outer).as_slice(), whole.as_slice());
        assert!(d < 1e-12, "rule {rule:?}: relative difference {d:e}");
        assert!(rel_diff(without.as_slice(), whole.as_slice()) > 1e-2, "rule {rule:?}: too small");
    }
}
