//! The plain, obviously correct reference kernel: the paper's formulas written literally,
//! with the 3×96 matrices S_X, S_Y, S_Z formed explicitly. Slow; it is the oracle of the fast
//! kernel in `fluid.rs` (tests compare them), and its energies are the oracle of both forces
//! (tests take finite differences).
//!
//! - eq. 14 (corrected): ∂J/∂e = S_Xᵀ(r_Y × r_Z) + S_Yᵀ(r_Z × r_X) + S_Zᵀ(r_X × r_Y);
//!   Q_IC = k(J−1) ∂J/∂e;
//! - eq. 15: Q_TD = c J̇ ∂J/∂e with J̇ = (∂J/∂e)·ė;
//! - eq. 17 (corrected): Q_v = ∫ S_v : ∂E/∂e dV0, S_v = 2μ J C⁻¹ Ė C⁻¹,
//!   ∂E/∂e_k = sym(Fᵀ ∂F/∂e_k);
//! - shear stabilization: Q_s = ∫ 2G dev E : ∂E/∂e dV0;
//! - dilatation moments: m_i = ∫φ_i (J − 1) dV0, Q_d = k_d Σ_i m_i ∂m_i/∂e.

use super::brick::{BrickElement, QuadraturePoint, PRESSURE_FUNCTIONS};
use super::fluid::FluidMaterial;
use super::{ElementCoordinates, ELEMENT_DOFS, SHAPE_FUNCTIONS};
use crate::config::VolumetricRule;
use nalgebra::{DVector, Matrix3, SMatrix, Vector3};

type ShapeMatrix = SMatrix<f64, 3, ELEMENT_DOFS>;

/// The element coordinates as the 96-vector e (DOF 3a + i).
pub fn flatten(e: &ElementCoordinates) -> DVector<f64> {
    DVector::from_iterator(ELEMENT_DOFS, e.iter().copied())
}

/// S_X, S_Y, S_Z (3×96 each): ∂r/∂X_j = S_j e.
fn shape_matrices(p: &QuadraturePoint) -> [ShapeMatrix; 3] {
    let mut s = [ShapeMatrix::zeros(), ShapeMatrix::zeros(), ShapeMatrix::zeros()];
    for (j, sj) in s.iter_mut().enumerate() {
        for a in 0..SHAPE_FUNCTIONS {
            for i in 0..3 {
                sj[(i, 3 * a + i)] = p.gradient[(a, j)];
            }
        }
    }
    s
}

/// J and ∂J/∂e at a point, by eq. 14 (corrected).
fn jacobian_and_derivative(p: &QuadraturePoint, e: &DVector<f64>) -> (f64, DVector<f64>) {
    let [sx, sy, sz] = shape_matrices(p);
    let rx: Vector3<f64> = sx * e;
    let ry: Vector3<f64> = sy * e;
    let rz: Vector3<f64> = sz * e;
    let j = rx.dot(&ry.cross(&rz));
    let dj = sx.transpose() * ry.cross(&rz)
        + sy.transpose() * rz.cross(&rx)
        + sz.transpose() * rx.cross(&ry);
    (j, DVector::from_iterator(ELEMENT_DOFS, dj.iter().copied()))
}

/// The linear-pressure rule's moments m_i = ∫φ_i (J − 1) dV0 and their gradients ∂m_i/∂e.
fn pressure_moments(
    el: &BrickElement,
    e: &DVector<f64>,
) -> ([f64; PRESSURE_FUNCTIONS], [DVector<f64>; PRESSURE_FUNCTIONS]) {
    let mut m = [0.0; PRESSURE_FUNCTIONS];
    let mut dm: [DVector<f64>; PRESSURE_FUNCTIONS] =
        std::array::from_fn(|_| DVector::zeros(ELEMENT_DOFS));
    for (p, phi) in el.points.iter().zip(&el.pressure_basis) {
        let (j, dj) = jacobian_and_derivative(p, e);
        for i in 0..PRESSURE_FUNCTIONS {
            m[i] += p.weight * phi[i] * (j - 1.0);
            dm[i] += p.weight * phi[i] * &dj;
        }
    }
    (m, dm)
}

fn penalty_points(el: &BrickElement, rule: VolumetricRule) -> &[QuadraturePoint] {
    match rule {
        VolumetricRule::Reduced => &el.reduced_points,
        _ => &el.points,
    }
}

/// Stored energy: penalty ½k∫(J−1)² per the rule, plus the shear stabilization G∫|dev E|² \[J\].
pub fn penalty_energy(el: &BrickElement, mat: &FluidMaterial, e: &ElementCoordinates) -> f64 {
    let ev = flatten(e);
    let shear: f64 = el
        .points
        .iter()
        .map(|p| {
            let f: Matrix3<f64> = e * p.gradient;
            let strain = 0.5 * (f.transpose() * f - Matrix3::identity());
            let dev = strain - Matrix3::identity() * (strain.trace() / 3.0);
            mat.shear_modulus * (dev.component_mul(&dev)).sum() * p.weight
        })
        .sum();
    let (m, _) = pressure_moments(el, &ev);
    let dilatation = 0.5 * mat.dilatation_modulus * m.iter().map(|x| x * x).sum::<f64>();
    shear
        + dilatation
        + match mat.rule {
            VolumetricRule::MeanDilatation => {
                let v: f64 =
                    el.points.iter().map(|p| p.weight * jacobian_and_derivative(p, &ev).0).sum();
                0.5 * mat.bulk_modulus * el.volume * (v / el.volume - 1.0).powi(2)
            }
            rule => penalty_points(el, rule)
                .iter()
                .map(|p| {
                    0.5 * mat.bulk_modulus
                        * (jacobian_and_derivative(p, &ev).0 - 1.0).powi(2)
                        * p.weight
                })
                .sum(),
        }
}

/// Dissipation function of the bulk viscosity ½c∫J̇² (its ė-gradient is Q_TD) \[W\].
pub fn bulk_dissipation(
    el: &BrickElement,
    mat: &FluidMaterial,
    e: &ElementCoordinates,
    edot: &ElementCoordinates,
) -> f64 {
    let (ev, vv) = (flatten(e), flatten(edot));
    match mat.rule {
        VolumetricRule::MeanDilatation => {
            let vdot: f64 = el
                .points
                .iter()
                .map(|p| p.weight * jacobian_and_derivative(p, &ev).1.dot(&vv))
                .sum();
            0.5 * mat.bulk_viscosity * el.volume * (vdot / el.volume).powi(2)
        }
        rule => penalty_points(el, rule)
            .iter()
            .map(|p| {
                0.5 * mat.bulk_viscosity
                    * jacobian_and_derivative(p, &ev).1.dot(&vv).powi(2)
                    * p.weight
            })
            .sum(),
    }
}

/// Viscous dissipation function μ∫J d:d dV0 (its ė-gradient is Q_v) \[W\].
pub fn viscous_dissipation(
    el: &BrickElement,
    mat: &FluidMaterial,
    e: &ElementCoordinates,
    edot: &ElementCoordinates,
) -> f64 {
    el.points
        .iter()
        .map(|p| {
            let f: Matrix3<f64> = e * p.gradient;
            let fd: Matrix3<f64> = edot * p.gradient;
            let l = fd * f.try_inverse().expect("invertible F");
            let d = 0.5 * (l + l.transpose());
            mat.viscosity * f.determinant() * (d.component_mul(&d)).sum() * p.weight
        })
        .sum()
}

/// δE of the Green strain for a unit change of coordinate (a, i): with ∂F/∂e_(a,i) = e_i ĝ_aᵀ,
/// δE = ½(Fᵀ δF + δFᵀ F).
fn strain_variation(f: &Matrix3<f64>, p: &QuadraturePoint, a: usize, i: usize) -> Matrix3<f64> {
    let mut df = Matrix3::zeros();
    for jj in 0..3 {
        df[(i, jj)] = p.gradient[(a, jj)];
    }
    0.5 * (f.transpose() * df + df.transpose() * f)
}

/// The internal generalized force (96-vector) by the literal formulas.
pub fn reference_forces(
    el: &BrickElement,
    mat: &FluidMaterial,
    e: &ElementCoordinates,
    edot: &ElementCoordinates,
) -> DVector<f64> {
    let (ev, vv) = (flatten(e), flatten(edot));
    let mut q = DVector::zeros(ELEMENT_DOFS);
    let (k, c) = (mat.bulk_modulus, mat.bulk_viscosity);
    match mat.rule {
        VolumetricRule::MeanDilatation => {
            let mut v = 0.0;
            let mut dv = DVector::zeros(ELEMENT_DOFS);
            for p in &el.points {
                let (j, dj) = jacobian_and_derivative(p, &ev);
                v += p.weight * j;
                dv += p.weight * dj;
            }
            let jbar = v / el.volume;
            let jbar_dot = dv.dot(&vv) / el.volume;
            q += (k * (jbar - 1.0) + c * jbar_dot) * dv;
        }
        rule => {
            for p in penalty_points(el, rule) {
                let (j, dj) = jacobian_and_derivative(p, &ev);
                let jdot = dj.dot(&vv);
                q += p.weight * (k * (j - 1.0) + c * jdot) * dj;
            }
        }
    }
    let (m, dm) = pressure_moments(el, &ev);
    for (mi, dmi) in m.iter().zip(&dm) {
        q += mat.dilatation_modulus * mi * dmi;
    }
    if mat.shear_modulus > 0.0 {
        for p in &el.points {
            let f: Matrix3<f64> = e * p.gradient;
            let strain = 0.5 * (f.transpose() * f - Matrix3::identity());
            let s =
                2.0 * mat.shear_modulus * (strain - Matrix3::identity() * (strain.trace() / 3.0));
            for a in 0..SHAPE_FUNCTIONS {
                for i in 0..3 {
                    q[3 * a + i] +=
                        p.weight * s.component_mul(&strain_variation(&f, p, a, i)).sum();
                }
            }
        }
    }
    if mat.include_viscous {
        for p in &el.points {
            let f: Matrix3<f64> = e * p.gradient;
            let fd: Matrix3<f64> = edot * p.gradient;
            let cinv = (f.transpose() * f).try_inverse().expect("invertible C");
            let edot_strain = 0.5 * (fd.transpose() * f + f.transpose() * fd);
            let s_v = 2.0 * mat.viscosity * f.determinant() * cinv * edot_strain * cinv;
            for a in 0..SHAPE_FUNCTIONS {
                for i in 0..3 {
                    q[3 * a + i] +=
                        p.weight * s_v.component_mul(&strain_variation(&f, p, a, i)).sum();
                }
            }
        }
    }
    q
}
