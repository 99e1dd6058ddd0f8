//! The element's share of the implicit integrator's iteration matrix,
//! c_K K + c_C C with K = ∂Q/∂e, C = ∂Q/∂ė of the penalty terms (the lean tangent of
//! `Model::iteration_tangent`: no shear stabilization, no viscous stress), as matrix products.
//!
//! With G_q = cof F ĝ (3×32, flattened to 96 in the DOF order 3a + i), Ġ_q its rate and
//! p_q = k(J − 1) + cJ̇ at point q (see `fluid`):
//!
//! ```text
//! material:  Σ_q w G_q [c_K (k G_q + c Ġ_q) + c_C c G_q]ᵀ   = A Bᵀ, A = [w G_q], B = [...]
//! geometric: block(a, b) = −c_K [u_ab]×,  u_ab = Σ_q w p F (ĝ_a × ĝ_b)
//! ```
//!
//! The geometric vectors come from three 32×32 products: with (ĝ_a × ĝ_b)_γ = ε_γαβ ĝ_aα ĝ_bβ,
//! u_ab,k = Σ_q Σ_αβ ĝ_aα W_qk,αβ ĝ_bβ where W_qk = w p Σ_γ F_kγ ε_γ·· = −w p \[f_k\]× (f_k row k
//! of F), i.e. U_k = Σ_q Ĝ_q W_qk Ĝ_qᵀ = T_k Gsᵀ with T_k = [Ĝ_q W_qk]_q and Gs = \[Ĝ_q\]_q
//! (32 × 3n_q). Both products run through `linalg::gemm_a_bt` (SIMD kernels); the loop kernel
//! `fluid::internal_tangent` is the reference they are tested against (`tests.rs`).
//!
//! With `with_shear`, the stiffness of the shear stabilization W = G|dev E|² is added
//! (the static solve needs it: it alone holds the vortical modes there). With H = e_j ĝ_bᵀ,
//! δP = H S + F 2G dev(sym(Fᵀ H)), f_i = Fᵀ e_i and y_a = F ĝ_a:
//!
//! ```text
//! K_ai,bj = Σ_q w [δ_ij ĝ_aᵀ S ĝ_b + G (f_i·f_j)(ĝ_a·ĝ_b) + G y_a,j y_b,i − ⅔G y_a,i y_b,j]
//! ```
//!
//! The first two terms are, for each pair i ≤ j, Ĝ M_ij Ĝᵀ with M_ij = δ_ij S + G (f_i·f_j) I
//! (symmetric in i, j and in a, b); the last two are entries of one product Z = Σ_q w y yᵀ
//! (y in the DOF order 3a + k): G Z_(3a+j),(3b+i) − ⅔G Z_(3a+i),(3b+j).

use super::batched_mesh::KernelPath;
use super::brick::BrickElement;
use super::fluid::{
    add_outer, cofactor_rate, internal_tangent, DilatationMoments, FluidMaterial, PointKinematics,
};
use super::{ElementCoordinates, ElementMatrix, ELEMENT_DOFS, SHAPE_FUNCTIONS};
use crate::config::VolumetricRule;
use crate::linalg::gemm_a_bt;
use nalgebra::{Matrix3, SMatrix};

/// Which terms beyond the penalty's material stiffness and damping an iteration matrix has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IterationTerms {
    /// The shear stabilization's stiffness (the static solve needs it: it alone holds the
    /// vortical modes there).
    pub shear: bool,
    /// The geometric stiffness of the pressure, −c_K \[u_ab\]× (the hydrostatic prestress that
    /// restores gravity waves). In an implicit step it is of relative size
    /// c_K g·depth / (c_M L²) against the mass term (6e-3 with the default 10 ms step and
    /// mesh) and can be left out of the Newton matrix (`Model::geometric_stiffness_scale`).
    pub geometric: bool,
    /// The dilatation moments' rank-one terms c_K k_d Σ_i Γ_i Γ_iᵀ (module doc of `fluid`).
    /// Left out where the implicit integrator applies them itself, fresh at every step
    /// (`integrator::low_rank`); their pressure's geometric part stays with `geometric`.
    pub dilatation_outer: bool,
}

impl IterationTerms {
    /// The lean tangent of `Model::iteration_tangent`: penalty material and geometric terms.
    pub const PENALTY: IterationTerms =
        IterationTerms { shear: false, geometric: true, dilatation_outer: true };
    /// The exact tangent at rest (the static solve): every term.
    pub const AT_REST: IterationTerms =
        IterationTerms { shear: true, geometric: true, dilatation_outer: true };
    /// The penalty's material terms only.
    pub const MATERIAL: IterationTerms =
        IterationTerms { shear: false, geometric: false, dilatation_outer: true };
}

/// Scratch space of [`iteration_matrix`], reused across elements and calls.
#[derive(Default)]
pub struct IterationWorkspace {
    a: Vec<f64>,
    b: Vec<f64>,
    t: Vec<f64>,
    gs: Vec<f64>,
    u: Vec<f64>,
    y: Vec<f64>,
    yw: Vec<f64>,
    z: Vec<f64>,
    k: Box<Option<(ElementMatrix, ElementMatrix)>>,
}

/// `out` = c_K K + c_C C of the element's penalty terms (overwritten; the geometric part
/// only with `terms.geometric`), plus c_K times the shear-stabilization stiffness with
/// `terms.shear`. The viscous terms of `mat` are ignored (the lean tangent); the
/// mean-dilatation rule falls back to the loop kernel (always with the geometric part).
///
/// Runs the point loop compiled with AVX2 and FMA where the CPU has them and
/// `KernelPath::detected` is not `Portable`; no operation is fused there (Rust does not contract a b + c on its
/// own), so both compilations give the same numbers.
#[allow(clippy::too_many_arguments)]
pub fn iteration_matrix(
    el: &BrickElement,
    mat: &FluidMaterial,
    e: &ElementCoordinates,
    edot: &ElementCoordinates,
    c_k: f64,
    c_c: f64,
    terms: IterationTerms,
    out: &mut ElementMatrix,
    work: &mut IterationWorkspace,
) {
    #[cfg(target_arch = "x86_64")]
    if KernelPath::detected() != KernelPath::Portable {
        // SAFETY: iteration_matrix_avx2_fma only needs AVX2 and FMA, and `detected` returns
        // a path other than Portable only when the CPU has both.
        return unsafe { iteration_matrix_avx2_fma(el, mat, e, edot, c_k, c_c, terms, out, work) };
    }
    iteration_matrix_body(el, mat, e, edot, c_k, c_c, terms, out, work)
}

/// [`iteration_matrix_body`] compiled with AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[allow(clippy::too_many_arguments)]
fn iteration_matrix_avx2_fma(
    el: &BrickElement,
    mat: &FluidMaterial,
    e: &ElementCoordinates,
    edot: &ElementCoordinates,
    c_k: f64,
    c_c: f64,
    terms: IterationTerms,
    out: &mut ElementMatrix,
    work: &mut IterationWorkspace,
) {
    iteration_matrix_body(el, mat, e, edot, c_k, c_c, terms, out, work)
}

/// [`iteration_matrix`] on whichever target features its caller was compiled with.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn iteration_matrix_body(
    el: &BrickElement,
    mat: &FluidMaterial,
    e: &ElementCoordinates,
    edot: &ElementCoordinates,
    c_k: f64,
    c_c: f64,
    terms: IterationTerms,
    out: &mut ElementMatrix,
    work: &mut IterationWorkspace,
) {
    let shear = if terms.shear { mat.shear_modulus } else { 0.0 };
    let lean = FluidMaterial { shear_modulus: shear, include_viscous: false, ..*mat };
    let points = match mat.rule {
        _ if mat.dilatation_modulus > 0.0 && mat.rule != VolumetricRule::Full => {
            loop_kernel(el, &lean, e, edot, c_k, c_c, out, work);
            if !terms.dilatation_outer {
                for gamma in &DilatationMoments::at(el, e).gamma {
                    add_outer(out, gamma, gamma, -c_k * mat.dilatation_modulus);
                }
            }
            return;
        }
        VolumetricRule::Full => &el.points,
        VolumetricRule::Reduced => &el.reduced_points,
        VolumetricRule::MeanDilatation => {
            return loop_kernel(el, &lean, e, edot, c_k, c_c, out, work);
        }
    };
    let (k, c) = (mat.bulk_modulus, mat.bulk_viscosity);
    let nq = points.len();
    let n = ELEMENT_DOFS;
    let s = SHAPE_FUNCTIONS;
    work.a.resize(n * nq, 0.0);
    work.b.resize(n * nq, 0.0);
    for w in [&mut work.t, &mut work.gs] {
        w.resize(3 * s * 3 * nq, 0.0);
    }
    work.u.resize(3 * s * s, 0.0);
    let block = s * 3 * nq; // one T_k
                            // the dilatation moments (Full rule: the main points carry the pressure functions)
    let kd = mat.dilatation_modulus;
    // (needed for their rank-one terms, or for their pressure in the geometric part)
    let moments = (kd > 0.0 && (terms.dilatation_outer || terms.geometric))
        .then(|| DilatationMoments::at(el, e));
    for (q, p) in points.iter().enumerate() {
        let kin = PointKinematics::at(p, e, edot);
        let gt = p.gradient.transpose();
        let g: SMatrix<f64, 3, SHAPE_FUNCTIONS> = kin.cof * gt;
        let gdot: SMatrix<f64, 3, SHAPE_FUNCTIONS> = cofactor_rate(&kin.f, &kin.fdot) * gt;
        let pressure = k * (kin.j - 1.0)
            + c * kin.jdot
            + moments.as_ref().map_or(0.0, |m| m.pressure(kd, &el.pressure_basis[q]));
        let (ca, cb) = (c_k * k + c_c * c, c_k * c);
        let a_col = &mut work.a[q * n..(q + 1) * n];
        let b_col = &mut work.b[q * n..(q + 1) * n];
        for r in 0..n {
            a_col[r] = p.weight * g.as_slice()[r];
            b_col[r] = ca * g.as_slice()[r] + cb * gdot.as_slice()[r];
        }
        if !terms.geometric {
            continue;
        }
        // Gs columns 3q + β = ĝ_·β; T_k columns 3q + β = Σ_α ĝ_·α W_qk,αβ
        let grad = p.gradient.as_slice(); // 32×3 column-major
        work.gs[3 * q * s..3 * (q + 1) * s].copy_from_slice(grad);
        let wp = p.weight * pressure;
        for kr in 0..3 {
            let f = kin.f.row(kr);
            // W = −wp [f]×
            let w = [
                [0.0, wp * f[2], -wp * f[1]],
                [-wp * f[2], 0.0, wp * f[0]],
                [wp * f[1], -wp * f[0], 0.0],
            ];
            let t = &mut work.t[kr * block + 3 * q * s..kr * block + 3 * (q + 1) * s];
            for beta in 0..3 {
                for a in 0..s {
                    t[beta * s + a] = grad[a] * w[0][beta]
                        + grad[s + a] * w[1][beta]
                        + grad[2 * s + a] * w[2][beta];
                }
            }
        }
    }
    gemm_a_bt(n, nq, n, 1.0, &work.a, &work.b, 0.0, out.as_mut_slice());
    if let Some(m) = moments.as_ref().filter(|_| terms.dilatation_outer) {
        for gamma in &m.gamma {
            add_outer(out, gamma, gamma, c_k * kd);
        }
    }
    if terms.geometric {
        add_geometric_stiffness(nq, c_k, out, work);
    }
    if shear > 0.0 {
        add_shear_stiffness(el, e, c_k * shear, out, work);
    }
}

/// c_K K + c_C C by the loop kernel `fluid::internal_tangent` (the rules and terms the
/// products above do not cover).
#[allow(clippy::too_many_arguments)]
fn loop_kernel(
    el: &BrickElement,
    lean: &FluidMaterial,
    e: &ElementCoordinates,
    edot: &ElementCoordinates,
    c_k: f64,
    c_c: f64,
    out: &mut ElementMatrix,
    work: &mut IterationWorkspace,
) {
    let (k, c) = work.k.get_or_insert_with(|| (ElementMatrix::zeros(), ElementMatrix::zeros()));
    internal_tangent(el, lean, e, edot, k, c);
    // in place: no 96×96 temporaries on the stack
    for ((o, kv), cv) in out.iter_mut().zip(k.iter()).zip(c.iter()) {
        *o = c_k * kv + c_c * cv;
    }
}

/// Adds −c_K [u_ab]× from the T_k and Gs that `iteration_matrix` filled (module doc).
fn add_geometric_stiffness(
    nq: usize,
    c_k: f64,
    out: &mut ElementMatrix,
    work: &mut IterationWorkspace,
) {
    let s = SHAPE_FUNCTIONS;
    let block = s * 3 * nq;
    for kr in 0..3 {
        let u = &mut work.u[kr * s * s..(kr + 1) * s * s];
        gemm_a_bt(s, 3 * nq, s, 1.0, &work.t[kr * block..(kr + 1) * block], &work.gs, 0.0, u);
    }
    // block(a, b) += −c_K [u_ab]×: entry (i, j) = c_K ε_ijl u_ab,l
    let u = &work.u;
    for b in 0..s {
        for a in 0..s {
            let idx = a + b * s;
            let (x, y, z) = (c_k * u[idx], c_k * u[s * s + idx], c_k * u[2 * s * s + idx]);
            let (r, col) = (3 * a, 3 * b);
            out[(r, col + 1)] += z;
            out[(r, col + 2)] -= y;
            out[(r + 1, col)] -= z;
            out[(r + 1, col + 2)] += x;
            out[(r + 2, col)] += y;
            out[(r + 2, col + 1)] -= x;
        }
    }
}

/// Adds the shear-stabilization stiffness times `c_k` (= c_K G as `cg`) by matrix products
/// (module doc).
fn add_shear_stiffness(
    el: &BrickElement,
    e: &ElementCoordinates,
    cg: f64,
    out: &mut ElementMatrix,
    work: &mut IterationWorkspace,
) {
    let s = SHAPE_FUNCTIONS;
    let n = ELEMENT_DOFS;
    let nq = el.points.len();
    let block = s * 3 * nq;
    work.t.resize(6 * block, 0.0);
    work.gs.resize(block, 0.0);
    work.u.resize(6 * s * s, 0.0);
    work.y.resize(n * nq, 0.0);
    work.yw.resize(n * nq, 0.0);
    work.z.resize(n * n, 0.0);
    const PAIRS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
    const PAIR_INDEX: [[usize; 3]; 3] = [[0, 3, 4], [3, 1, 5], [4, 5, 2]];
    for (q, p) in el.points.iter().enumerate() {
        let f = e * p.gradient;
        let strain = 0.5 * (f.transpose() * f - Matrix3::identity());
        // S/G = 2 dev E (the factor G is in cg)
        let stress = 2.0 * (strain - Matrix3::identity() * (strain.trace() / 3.0));
        let ff_t = f * f.transpose();
        let grad = p.gradient.as_slice();
        work.gs[3 * q * s..3 * (q + 1) * s].copy_from_slice(grad);
        for (pi, &(i, j)) in PAIRS.iter().enumerate() {
            let mut m = Matrix3::identity() * (p.weight * ff_t[(i, j)]);
            if i == j {
                m += p.weight * stress;
            }
            let t = &mut work.t[pi * block + 3 * q * s..pi * block + 3 * (q + 1) * s];
            for beta in 0..3 {
                for a in 0..s {
                    t[beta * s + a] = grad[a] * m[(0, beta)]
                        + grad[s + a] * m[(1, beta)]
                        + grad[2 * s + a] * m[(2, beta)];
                }
            }
        }
        let y: SMatrix<f64, 3, SHAPE_FUNCTIONS> = f * p.gradient.transpose();
        let col = &mut work.y[q * n..(q + 1) * n];
        col.copy_from_slice(y.as_slice());
        for (w, v) in work.yw[q * n..(q + 1) * n].iter_mut().zip(y.as_slice()) {
            *w = p.weight * v;
        }
    }
    for pi in 0..6 {
        let u = &mut work.u[pi * s * s..(pi + 1) * s * s];
        gemm_a_bt(s, 3 * nq, s, 1.0, &work.t[pi * block..(pi + 1) * block], &work.gs, 0.0, u);
    }
    gemm_a_bt(n, nq, n, 1.0, &work.yw, &work.y, 0.0, &mut work.z);
    let (u, z) = (&work.u, &work.z);
    for b in 0..s {
        for a in 0..s {
            for i in 0..3 {
                for j in 0..3 {
                    let pi = PAIR_INDEX[i][j];
                    let gg = u[pi * s * s + a + b * s];
                    let zz = z[(3 * a + j) + (3 * b + i) * n]
                        - (2.0 / 3.0) * z[(3 * a + i) + (3 * b + j) * n];
                    out[(3 * a + i, 3 * b + j)] += cg * (gg + zz);
                }
            }
        }
    }
}

#[cfg(test)]
mod dispatch_tests {
    use super::*;
    use crate::element::brick::straight_box;

    #[test]
    fn dispatched_point_loop_gives_the_portable_numbers() {
        let size = [1.2, 0.8, 0.6];
        let e0 = straight_box(size);
        let el = BrickElement::new([0; 8], size, &e0, 4, true).expect("element");
        let e = e0 + ElementCoordinates::from_fn(|i, a| 0.01 * ((i * 7 + a * 3) as f64).sin());
        let edot = ElementCoordinates::from_fn(|i, a| 0.1 * ((i + 2 * a) as f64).cos());
        let mat = FluidMaterial {
            viscosity: 9.3e-4,
            bulk_modulus: 1e6,
            bulk_viscosity: 1e4,
            rule: VolumetricRule::Full,
            shear_modulus: 10.0,
            dilatation_modulus: 0.0,
            include_viscous: false,
        };
        for terms in [IterationTerms::PENALTY, IterationTerms::AT_REST] {
            let (mut a, mut b) =
                (Box::new(ElementMatrix::zeros()), Box::new(ElementMatrix::zeros()));
            let mut work = IterationWorkspace::default();
            iteration_matrix(&el, &mat, &e, &edot, 2.7e-5, 5.4e-3, terms, &mut a, &mut work);
            iteration_matrix_body(&el, &mat, &e, &edot, 2.7e-5, 5.4e-3, terms, &mut b, &mut work);
            assert_eq!(*a, *b, "{terms:?}: the same numbers on both compilations");
        }
    }
}
