//! Internal forces of the fluid brick and their tangents (the fast kernels).
//!
//! Energies and stresses (docs/method.md §3, with the paper's typos corrected):
//! - position-level incompressibility, paper eq. 14: U = ½k∫(J−1)² dV0, ∂J/∂F = cof F;
//! - velocity-level incompressibility, paper eq. 15: dissipation ½c∫J̇² dV0, J̇ = cof F : Ḟ;
//! - Newtonian viscous stress, paper eq. 16–17: S_v = 2μ J C⁻¹ Ė C⁻¹ (the paper's ε is the
//!   strain RATE Ė), i.e. the first Piola stress P_v = F S_v = J σ F⁻ᵀ = 2μ d cof F with
//!   d = sym(Ḟ F⁻¹).
//!
//! With p = k(J−1) + cJ̇ the penalty stress is P = p cof F, and every generalized force is
//! Q = Σ_q w_q P_q (∇_X s)_qᵀ (3×32), the INTERNAL force: M ë = Q_ext − Q.
//!
//! Tangents, with G_a = cof F ĝ_a = ∂J/∂ē_a and ĝ_a = ∇_X s_a:
//! - ∂²J/∂ē_a∂ē_b = −[F (ĝ_a × ĝ_b)]×, so the penalty stiffness is
//!   K_ab = Σ w [G_a (k G_b + c Ġ_b)ᵀ − p [F (ĝ_a × ĝ_b)]×], Ġ_b = (d/dt cof F) ĝ_b;
//!   its last term is the geometric stiffness of the hydrostatic prestress k(J−1) ∂²J/∂e²
//!   that restores gravity waves (docs/method.md §3);
//! - penalty damping C_ab = Σ w c G_a G_bᵀ;
//! - mean dilatation J̄ = V/V0, V = Σ w J: K_ab = Ḡ_a(kḠ_b + c Σ wĠ_b)ᵀ/V0 − p̄ Σ w[F(ĝ_a×ĝ_b)]×,
//!   Ḡ_a = Σ w G_a;
//! - dilatation moments (`FluidMaterial::dilatation_modulus` k_d, on top of any rule): with
//!   the element's L²-orthonormal linear functions φ_i (i = 1…4) and m_i = Σ w φ_i (J−1) —
//!   the L² projection of J − 1 on the linear functions — the energy ½k_d Σ_i m_i² stiffens
//!   the element's low-order compression (the one a rigid acceleration of the tank loads:
//!   the hydrostatic pressure is linear in depth) and leaves the higher-order dilatation to
//!   the penalty k. Its pressure is p = k_d Σ_i m_i φ_i, Q = k_d Σ_i m_i Γ_i with
//!   Γ_a,i = Σ w φ_i G_a, and K_ab = k_d Σ_i Γ_a,i Γ_b,iᵀ − Σ w p [F(ĝ_a×ĝ_b)]×. Alone
//!   (k = 0) it would be the mixed u–p element with a discontinuous linear pressure, whose
//!   unconstrained higher-order dilatations gravity makes unstable at the hydrostatic
//!   state; the penalty k holds them.
//! - viscous: directional derivatives of P_v = 2μ J d F⁻ᵀ:
//!   δP = 2μ[δJ d F⁻ᵀ + J sym(−L H F⁻¹) F⁻ᵀ − J d F⁻ᵀ Hᵀ F⁻ᵀ], L = Ḟ F⁻¹, δJ = J tr(F⁻¹H);
//!   ∂P/∂Ḟ\[H\] = 2μ J sym(H F⁻¹) F⁻ᵀ;
//! - shear stabilization (optional, see `config`): W = G|dev E|², S = 2G dev E, P = F S,
//!   δP = H S + F 2G dev(sym(FᵀH)).

use super::brick::{BrickElement, QuadraturePoint, PRESSURE_FUNCTIONS};
use super::{ElementCoordinates, ElementMatrix, SHAPE_FUNCTIONS};
use crate::config::VolumetricRule;
use nalgebra::{Matrix3, SMatrix, Vector3};

/// Material of the penalty fluid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FluidMaterial {
    /// μ [Pa·s].
    pub viscosity: f64,
    /// k \[Pa\].
    pub bulk_modulus: f64,
    /// c [Pa·s].
    pub bulk_viscosity: f64,
    /// Where (J − 1) is evaluated.
    pub rule: VolumetricRule,
    /// Shear stabilization modulus G \[Pa\] of the deviatoric energy G|dev E|² (0 = none;
    /// see `config::LiquidParameters::shear_stabilization`).
    pub shear_modulus: f64,
    /// k_d \[Pa\] of the energy ½k_d Σ_i m_i² of the element's linear dilatation moments
    /// (module doc; 0 = none).
    pub dilatation_modulus: f64,
    /// Whether the viscous stress is computed at all (see `Model`: it is skipped when
    /// negligible against the penalty terms).
    pub include_viscous: bool,
}

/// Results of one element's force evaluation.
#[derive(Clone, Debug)]
pub struct ElementForces {
    /// Internal generalized force Q (3×32).
    pub force: ElementCoordinates,
    /// Stored energy: penalty ½k∫(J−1)² (per the rule) plus the shear stabilization \[J\].
    pub energy: f64,
    /// Current volume ∫J dV0 \[m³\].
    pub volume: f64,
    /// Smallest J at the element's quadrature points.
    pub min_jacobian: f64,
}

/// Deformation gradient, its rate, cofactor and determinant at one point.
#[derive(Clone, Copy, Debug)]
pub struct PointKinematics {
    pub f: Matrix3<f64>,
    pub fdot: Matrix3<f64>,
    pub cof: Matrix3<f64>,
    pub j: f64,
    pub jdot: f64,
}

/// cof F = [f2×f3, f3×f1, f1×f2] (columns f_I of F).
#[inline]
pub fn cofactor(f: &Matrix3<f64>) -> Matrix3<f64> {
    let (f1, f2, f3) =
        (f.column(0).into_owned(), f.column(1).into_owned(), f.column(2).into_owned());
    Matrix3::from_columns(&[f2.cross(&f3), f3.cross(&f1), f1.cross(&f2)])
}

/// d/dt cof F for the rate Ḟ.
#[inline]
pub fn cofactor_rate(f: &Matrix3<f64>, fd: &Matrix3<f64>) -> Matrix3<f64> {
    let c = |m: &Matrix3<f64>, i: usize| -> Vector3<f64> { m.column(i).into_owned() };
    let (f1, f2, f3) = (c(f, 0), c(f, 1), c(f, 2));
    let (d1, d2, d3) = (c(fd, 0), c(fd, 1), c(fd, 2));
    Matrix3::from_columns(&[
        d2.cross(&f3) + f2.cross(&d3),
        d3.cross(&f1) + f3.cross(&d1),
        d1.cross(&f2) + f1.cross(&d2),
    ])
}

impl PointKinematics {
    #[inline]
    pub fn at(point: &QuadraturePoint, e: &ElementCoordinates, edot: &ElementCoordinates) -> Self {
        let f = e * point.gradient;
        let fdot = edot * point.gradient;
        let cof = cofactor(&f);
        let j = f.column(0).dot(&cof.column(0));
        let jdot = cof.component_mul(&fdot).sum();
        PointKinematics { f, fdot, cof, j, jdot }
    }
}

/// P_v = 2μ d cof F, d = sym(Ḟ F⁻¹) = sym(Ḟ cof Fᵀ)/J.
#[inline]
pub fn viscous_piola(mu: f64, k: &PointKinematics) -> Matrix3<f64> {
    let l = k.fdot * k.cof.transpose() / k.j;
    let d = 0.5 * (l + l.transpose());
    2.0 * mu * d * k.cof
}

/// Deviatoric stabilization W = G|dev E|², S = 2G dev E, P = F S; returns (P, W).
#[inline]
pub fn shear_piola(g: f64, f: &Matrix3<f64>) -> (Matrix3<f64>, f64) {
    let e = 0.5 * (f.transpose() * f - Matrix3::identity());
    let dev = e - Matrix3::identity() * (e.trace() / 3.0);
    (2.0 * g * f * dev, g * dev.component_mul(&dev).sum())
}

/// Adds the stiffness of the shear stabilization of one point: δP = H S + F 2G dev(sym(FᵀH)).
fn add_shear_tangent(stiffness: &mut ElementMatrix, p: &QuadraturePoint, f: &Matrix3<f64>, g: f64) {
    let e = 0.5 * (f.transpose() * f - Matrix3::identity());
    let s = 2.0 * g * (e - Matrix3::identity() * (e.trace() / 3.0));
    let grad = &p.gradient;
    let gt = grad.transpose();
    for b in 0..SHAPE_FUNCTIONS {
        let gb = Vector3::new(grad[(b, 0)], grad[(b, 1)], grad[(b, 2)]);
        for jc in 0..3 {
            let mut h = Matrix3::zeros();
            h.set_row(jc, &gb.transpose());
            let fth = f.transpose() * h;
            let de = 0.5 * (fth + fth.transpose());
            let ds = 2.0 * g * (de - Matrix3::identity() * (de.trace() / 3.0));
            let dp = h * s + f * ds;
            let q = p.weight * dp * gt;
            let col = 3 * b + jc;
            for a in 0..SHAPE_FUNCTIONS {
                for i in 0..3 {
                    stiffness[(3 * a + i, col)] += q[(i, a)];
                }
            }
        }
    }
}

fn penalty_points(el: &BrickElement, rule: VolumetricRule) -> &[QuadraturePoint] {
    match rule {
        VolumetricRule::Reduced => &el.reduced_points,
        _ => &el.points,
    }
}

/// The internal generalized force of one element, point by point (every rule; the mesh of a
/// `Model` with the Full rule uses `batched_mesh`, tested against this).
pub fn internal_forces(
    el: &BrickElement,
    mat: &FluidMaterial,
    e: &ElementCoordinates,
    edot: &ElementCoordinates,
) -> ElementForces {
    let mut force = ElementCoordinates::zeros();
    let mut energy = 0.0;
    let mut volume = 0.0;
    let mut min_j = f64::INFINITY;
    let (k, c) = (mat.bulk_modulus, mat.bulk_viscosity);
    let same_points = mat.rule == VolumetricRule::Full;
    // Main points: viscous stress, volume, and the penalty for the Full rule.
    let mut vol_rate = 0.0;
    let mut cof_sum = SMatrix::<f64, 3, SHAPE_FUNCTIONS>::zeros();
    for p in &el.points {
        let kin = PointKinematics::at(p, e, edot);
        volume += p.weight * kin.j;
        min_j = min_j.min(kin.j);
        let mut piola = Matrix3::zeros();
        if same_points {
            piola += (k * (kin.j - 1.0) + c * kin.jdot) * kin.cof;
            energy += 0.5 * k * (kin.j - 1.0).powi(2) * p.weight;
        }
        if mat.include_viscous {
            piola += viscous_piola(mat.viscosity, &kin);
        }
        if mat.shear_modulus > 0.0 {
            let (p_shear, w) = shear_piola(mat.shear_modulus, &kin.f);
            piola += p_shear;
            energy += w * p.weight;
        }
        if mat.rule == VolumetricRule::MeanDilatation {
            vol_rate += p.weight * kin.jdot;
            cof_sum += p.weight * kin.cof * p.gradient.transpose();
        }
        force += p.weight * piola * p.gradient.transpose();
    }
    match mat.rule {
        VolumetricRule::Full => {}
        VolumetricRule::Reduced => {
            for p in &el.reduced_points {
                let kin = PointKinematics::at(p, e, edot);
                let pressure = k * (kin.j - 1.0) + c * kin.jdot;
                energy += 0.5 * k * (kin.j - 1.0).powi(2) * p.weight;
                force += p.weight * pressure * kin.cof * p.gradient.transpose();
            }
        }
        VolumetricRule::MeanDilatation => {
            let jbar = volume / el.volume;
            let jbar_dot = vol_rate / el.volume;
            energy += 0.5 * k * el.volume * (jbar - 1.0).powi(2);
            force += (k * (jbar - 1.0) + c * jbar_dot) * cof_sum;
        }
    }
    if mat.dilatation_modulus > 0.0 {
        let (q, w) = dilatation_forces(el, mat.dilatation_modulus, e);
        force += q;
        energy += w;
    }
    ElementForces { force, energy, volume, min_jacobian: min_j }
}

/// The element integrals of the dilatation moments (module doc): m_i = Σ w φ_i (J − 1) and
/// Γ_i = Σ w φ_i cof F ĝᵀ = ∂m_i/∂ē.
#[derive(Clone, Debug, Default)]
pub struct DilatationMoments {
    pub m: [f64; PRESSURE_FUNCTIONS],
    pub gamma: [SMatrix<f64, 3, SHAPE_FUNCTIONS>; PRESSURE_FUNCTIONS],
}

impl DilatationMoments {
    /// The moments of the element at coordinates `e` (main quadrature points).
    pub fn at(el: &BrickElement, e: &ElementCoordinates) -> Self {
        let mut moments = DilatationMoments::default();
        for (p, phi) in el.points.iter().zip(&el.pressure_basis) {
            let f = e * p.gradient;
            let cof = cofactor(&f);
            let j = f.column(0).dot(&cof.column(0));
            let g = cof * p.gradient.transpose();
            for ((m, gamma), phi_i) in moments.m.iter_mut().zip(&mut moments.gamma).zip(phi) {
                let w = p.weight * phi_i;
                *m += w * (j - 1.0);
                *gamma += w * g;
            }
        }
        moments
    }

    /// The moments' pressure p = k_d Σ_i m_i φ_i at a point with the functions' values `phi`.
    #[inline]
    pub fn pressure(&self, kd: f64, phi: &[f64; PRESSURE_FUNCTIONS]) -> f64 {
        (0..PRESSURE_FUNCTIONS).map(|i| kd * self.m[i] * phi[i]).sum()
    }
}

/// The dilatation-moment energy ½k_d Σ_i m_i² of one element and its internal force
/// Q = k_d Σ_i m_i Γ_i (module doc).
pub fn dilatation_forces(
    el: &BrickElement,
    kd: f64,
    e: &ElementCoordinates,
) -> (ElementCoordinates, f64) {
    let moments = DilatationMoments::at(el, e);
    let mut force = ElementCoordinates::zeros();
    let mut energy = 0.0;
    for (m, gamma) in moments.m.iter().zip(&moments.gamma) {
        energy += 0.5 * kd * m * m;
        force += kd * m * gamma;
    }
    (force, energy)
}

/// Adds the stiffness of the dilatation-moment energy ½k_d Σ_i m_i² (module doc):
/// Σ_i k_d Γ_i Γ_iᵀ and the geometric term of its pressure p = k_d Σ_i m_i φ_i.
fn add_dilatation_tangent(
    el: &BrickElement,
    kd: f64,
    e: &ElementCoordinates,
    stiffness: &mut ElementMatrix,
) {
    let moments = DilatationMoments::at(el, e);
    for gamma in &moments.gamma {
        add_outer(stiffness, gamma, gamma, kd);
    }
    for (p, phi) in el.points.iter().zip(&el.pressure_basis) {
        let f = e * p.gradient;
        add_geometric(stiffness, p, &f, p.weight * moments.pressure(kd, phi));
    }
}

/// Adds `scale · [v]×` to the 3×3 block (a, b) of an element matrix.
#[inline]
fn add_skew(m: &mut ElementMatrix, a: usize, b: usize, v: &Vector3<f64>, scale: f64) {
    let (x, y, z) = (scale * v.x, scale * v.y, scale * v.z);
    let (r, s) = (3 * a, 3 * b);
    m[(r, s + 1)] -= z;
    m[(r, s + 2)] += y;
    m[(r + 1, s)] += z;
    m[(r + 1, s + 2)] -= x;
    m[(r + 2, s)] -= y;
    m[(r + 2, s + 1)] += x;
}

/// Adds Σ_a,b of the penalty geometric stiffness −p w [F(ĝ_a × ĝ_b)]× for one point.
#[inline]
fn add_geometric(m: &mut ElementMatrix, p: &QuadraturePoint, f: &Matrix3<f64>, scale: f64) {
    let g = &p.gradient;
    for a in 0..SHAPE_FUNCTIONS {
        let ga = Vector3::new(g[(a, 0)], g[(a, 1)], g[(a, 2)]);
        for b in (a + 1)..SHAPE_FUNCTIONS {
            let gb = Vector3::new(g[(b, 0)], g[(b, 1)], g[(b, 2)]);
            let v = f * ga.cross(&gb);
            // block (a,b) gets −scale[v]×; block (b,a) gets −scale[−v]× = +scale[v]×
            add_skew(m, a, b, &v, -scale);
            add_skew(m, b, a, &v, scale);
        }
    }
}

/// Adds Σ_ab u_a v_bᵀ for 3×32 matrices u, v (column a = u_a).
#[inline]
pub(crate) fn add_outer(
    m: &mut ElementMatrix,
    u: &SMatrix<f64, 3, SHAPE_FUNCTIONS>,
    v: &SMatrix<f64, 3, SHAPE_FUNCTIONS>,
    scale: f64,
) {
    for b in 0..SHAPE_FUNCTIONS {
        for j in 0..3 {
            let vb = scale * v[(j, b)];
            if vb == 0.0 {
                continue;
            }
            let col = 3 * b + j;
            for a in 0..SHAPE_FUNCTIONS {
                for i in 0..3 {
                    m[(3 * a + i, col)] += u[(i, a)] * vb;
                }
            }
        }
    }
}

/// Adds the viscous stiffness and damping of one point by directional derivatives.
fn add_viscous_tangent(
    stiffness: &mut ElementMatrix,
    damping: &mut ElementMatrix,
    p: &QuadraturePoint,
    kin: &PointKinematics,
    mu: f64,
) {
    let j = kin.j;
    let finv = kin.cof.transpose() / j;
    let finv_t = kin.cof / j;
    let l = kin.fdot * finv;
    let d = 0.5 * (l + l.transpose());
    let g = &p.gradient;
    let gt = g.transpose();
    for b in 0..SHAPE_FUNCTIONS {
        let gb = Vector3::new(g[(b, 0)], g[(b, 1)], g[(b, 2)]);
        for jc in 0..3 {
            // H = e_jc ĝ_bᵀ
            let mut h = Matrix3::zeros();
            h.set_row(jc, &gb.transpose());
            let hfinv = h * finv;
            let dj = j * hfinv.trace();
            let dl = -l * hfinv;
            let dd = 0.5 * (dl + dl.transpose());
            let dfinv_t = -finv_t * h.transpose() * finv_t;
            let dp = 2.0 * mu * (dj * d * finv_t + j * dd * finv_t + j * d * dfinv_t);
            let sym_h = 0.5 * (hfinv + hfinv.transpose());
            let dp_rate = 2.0 * mu * j * sym_h * finv_t;
            let col = 3 * b + jc;
            let qk = p.weight * dp * gt;
            let qc = p.weight * dp_rate * gt;
            for a in 0..SHAPE_FUNCTIONS {
                for i in 0..3 {
                    stiffness[(3 * a + i, col)] += qk[(i, a)];
                    damping[(3 * a + i, col)] += qc[(i, a)];
                }
            }
        }
    }
}

/// Stiffness ∂Q/∂e and damping ∂Q/∂ė of one element's internal force (fast kernel),
/// written into the caller's matrices (overwritten).
pub fn internal_tangent(
    el: &BrickElement,
    mat: &FluidMaterial,
    e: &ElementCoordinates,
    edot: &ElementCoordinates,
    stiffness: &mut ElementMatrix,
    damping: &mut ElementMatrix,
) {
    stiffness.fill(0.0);
    damping.fill(0.0);
    let (k, c) = (mat.bulk_modulus, mat.bulk_viscosity);
    match mat.rule {
        VolumetricRule::Full | VolumetricRule::Reduced => {
            for p in penalty_points(el, mat.rule) {
                let kin = PointKinematics::at(p, e, edot);
                let gt = p.gradient.transpose();
                let g_mat = kin.cof * gt;
                let gdot = cofactor_rate(&kin.f, &kin.fdot) * gt;
                let pressure = k * (kin.j - 1.0) + c * kin.jdot;
                let rhs = k * g_mat + c * gdot;
                add_outer(stiffness, &g_mat, &rhs, p.weight);
                add_outer(damping, &g_mat, &g_mat, p.weight * c);
                add_geometric(stiffness, p, &kin.f, p.weight * pressure);
            }
        }
        VolumetricRule::MeanDilatation => {
            let mut gbar = SMatrix::<f64, 3, SHAPE_FUNCTIONS>::zeros();
            let mut gdot_bar = SMatrix::<f64, 3, SHAPE_FUNCTIONS>::zeros();
            let mut volume = 0.0;
            let mut vol_rate = 0.0;
            for p in &el.points {
                let kin = PointKinematics::at(p, e, edot);
                let gt = p.gradient.transpose();
                gbar += p.weight * kin.cof * gt;
                gdot_bar += p.weight * cofactor_rate(&kin.f, &kin.fdot) * gt;
                volume += p.weight * kin.j;
                vol_rate += p.weight * kin.jdot;
            }
            let v0 = el.volume;
            let pressure = k * (volume / v0 - 1.0) + c * vol_rate / v0;
            let rhs = k * gbar + c * gdot_bar;
            add_outer(stiffness, &gbar, &rhs, 1.0 / v0);
            add_outer(damping, &gbar, &gbar, c / v0);
            for p in &el.points {
                let f = e * p.gradient;
                add_geometric(stiffness, p, &f, p.weight * pressure);
            }
        }
    }
    if mat.dilatation_modulus > 0.0 {
        add_dilatation_tangent(el, mat.dilatation_modulus, e, stiffness);
    }
    if mat.shear_modulus > 0.0 {
        for p in &el.points {
            let f = e * p.gradient;
            add_shear_tangent(stiffness, p, &f, mat.shear_modulus);
        }
    }
    if mat.include_viscous && mat.viscosity > 0.0 {
        for p in &el.points {
            let kin = PointKinematics::at(p, e, edot);
            add_viscous_tangent(stiffness, damping, p, &kin, mat.viscosity);
        }
    }
}
