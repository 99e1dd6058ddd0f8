//! The internal forces of ALL elements of a mesh for the Full (J − 1) rule in two matrix
//! products per evaluation (the fast path of `Model::forces`).
//!
//! The shape functions are s_a = c_a φ_a(ξ) with c_a = 1, a, b, c for a node's position and
//! its three gradients (shape.rs), so with the parent-domain gradients Φ_q = [∂φ_a/∂ξ_β] at
//! point q (the same for every element) and T_q = diag(1/a, 1/b, 1/c) J_0⁻¹ (per element and
//! point, `QuadraturePoint::parent_map`):
//!
//! ```text
//! ∇_X s = diag(c) Φ_q T_q
//! F_q = ē ∇_X s = F̂_q T_q,             F̂_q = (ē diag(c)) Φ_q
//! Q_ia = Σ_q w (P_q ∇_X sᵀ)_ia = c_a Σ_q Σ_β Φ_q,aβ P̂_q,iβ,   P̂_q = w P_q T_qᵀ
//! ```
//!
//! Stacking the points' Φ side by side (Φ: 32 × 3n_q) and every element's scaled coordinates
//! side by side, both products involve the one constant Φ for the whole mesh:
//!
//! ```text
//! [F̂ᵀ, F̂̇ᵀ]_{q, e} = Φᵀ [diag(c) ēᵀ, diag(c) ė̄ᵀ]_e      (3n_q × 6n_el)
//! [Q̂ᵀ]_e = Φ [P̂ᵀ]_{q, e}                                (32 × 3n_el)
//! ```
//!
//! matrixmultiply packs each operand once per product, so Φ is packed twice per evaluation
//! instead of twice per element, and the products have 6n_el and 3n_el columns instead of 6
//! (measured per element on the default mesh: see docs/performance.md).
//!
//! Φ's columns are ordered β n_q + q (direction-major), so that each component of F̂ and P̂
//! is a contiguous run over the points: the per-point algebra (F = F̂ T, cof F, J, the
//! stresses, P̂) runs on chunks of `LANES` points held in arrays, a form the compiler
//! vectorizes, with the reductions (volume, energy, min J) after it. The stresses are those of
//! `point_stress` (which the viscous case calls point by point), the terms of `fluid`; tested
//! against the point loop `fluid::internal_forces` in `tests.rs`.
//!
//! The per-point algebra is compiled for the x86-64 baseline (SSE2, the portable path every
//! machine runs) and, on x86-64, with AVX2 and FMA enabled, chosen at run time when the CPU has
//! both (`KernelPath`). The AVX2 path runs the same operations in the same order, so it gives
//! the portable path's numbers to the bit (results do not depend on the machine). A third path
//! also fuses the multiply-adds (`KernelPath::Avx2Fma`, opt-in): its results differ by
//! rounding (< 1e-13 relative per evaluation), and the dynamics amplify such differences over
//! a run past the paper-scene regression's tolerance (docs/performance.md), so it is not the
//! default. A process keeps its path, so runs are deterministic. The products go
//! through matrixmultiply, which picks its own SIMD kernels at run time.

use super::brick::{BrickElement, PRESSURE_FUNCTIONS};
use super::fluid::{
    cofactor, shear_piola, viscous_piola, ElementForces, FluidMaterial, PointKinematics,
};
use super::quadrature::gauss_cube;
use super::shape::{shape_functions, ShapeGradients};
use super::{ElementCoordinates, SHAPE_FUNCTIONS};
use nalgebra::{DMatrixView, DMatrixViewMut, Matrix3};
use std::cell::RefCell;
use std::sync::OnceLock;

/// Which compilation of the per-point algebra a [`MeshForceKernel`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KernelPath {
    /// The x86-64 baseline (SSE2), separate multiplies and adds: the reference path.
    Portable,
    /// AVX2 without fused operations: the portable path's numbers, twice the SIMD width
    /// (x86-64 CPUs with AVX2 and FMA only).
    Avx2,
    /// AVX2 with fused multiply-adds (x86-64 CPUs that have both features only).
    Avx2Fma,
}

/// The environment variable that chooses the path of every kernel of the process:
/// `portable` forces the portable path, `fma` asks for [`KernelPath::Avx2Fma`] (where the CPU
/// has it), so that whole runs can be compared across paths.
pub const KERNEL_ENV: &str = "TANKSLOSH_KERNEL";

impl KernelPath {
    /// This path where the CPU can run it, else [`KernelPath::Portable`].
    pub fn on_this_cpu(self) -> KernelPath {
        if avx2_fma_available() {
            self
        } else {
            KernelPath::Portable
        }
    }

    /// [`KernelPath::Avx2`] where the CPU has AVX2 and FMA, else the portable path, unless
    /// [`KERNEL_ENV`] says otherwise; decided once per process.
    pub fn detected() -> KernelPath {
        static PATH: OnceLock<KernelPath> = OnceLock::new();
        *PATH.get_or_init(|| match std::env::var(KERNEL_ENV).as_deref() {
            _ if !avx2_fma_available() => KernelPath::Portable,
            Ok("portable") => KernelPath::Portable,
            Ok("fma") => KernelPath::Avx2Fma,
            _ => KernelPath::Avx2,
        })
    }
}

/// Whether the CPU has AVX2 and FMA (cached by std's feature detection).
fn avx2_fma_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The constant data of the mesh kernel.
#[derive(Clone, Debug)]
pub struct MeshForceKernel {
    /// Quadrature points per element n_q.
    pub(super) points: usize,
    /// Φ: ∂φ_a/∂ξ_β of the unit box at the points, 32 × 3n_q column-major (column β n_q + q).
    pub(super) parent: Vec<f64>,
    /// c_a of each element (32 per element).
    pub(super) scales: Vec<[f64; SHAPE_FUNCTIONS]>,
    /// T_q of each element, component-major: maps[(9 el + 3α + β) n_q + q] = T_αβ at q.
    pub(super) maps: Vec<f64>,
    /// Quadrature weights w_q of each element: weights[el n_q + q].
    pub(super) weights: Vec<f64>,
    /// The compilation of the per-point algebra that runs.
    path: KernelPath,
    /// The products' operands and results, kept between calls (every entry is written before
    /// it is read, so they are never zeroed again: 96 KB less to allocate and clear per
    /// evaluation on the default mesh).
    work: RefCell<MeshWork>,
}

/// Buffers of [`MeshForceKernel::internal_forces`].
#[derive(Clone, Debug, Default)]
struct MeshWork {
    coords: Vec<f64>,
    ff: Vec<f64>,
    stress: Vec<f64>,
    qt: Vec<f64>,
    j: Vec<f64>,
    energy_density: Vec<f64>,
    /// w cof F Tᵀ of the current element's points, in the layout of its P̂ᵀ columns (the
    /// dilatation moments' pressure acts through it).
    cof_hat: Vec<f64>,
}

impl MeshWork {
    /// Every buffer sized for `nel` elements of `nq` points and `cols` stress columns (zeroed
    /// only when its size changes).
    fn fit(&mut self, nel: usize, nq: usize, cols: usize) {
        let (s, rows) = (SHAPE_FUNCTIONS, 3 * nq);
        for (buffer, len) in [
            (&mut self.coords, s * 6 * nel),
            (&mut self.ff, rows * 6 * nel),
            (&mut self.stress, rows * cols),
            (&mut self.qt, s * cols),
            (&mut self.j, nq),
            (&mut self.energy_density, nq),
            (&mut self.cof_hat, 3 * rows),
        ] {
            if buffer.len() != len {
                buffer.clear();
                buffer.resize(len, 0.0);
            }
        }
    }
}

/// Points per chunk of the vectorized per-point algebra (two SSE2 registers of f64).
const LANES: usize = 4;

/// Points per chunk on the AVX2 path (two AVX2 registers of f64).
const WIDE_LANES: usize = 8;

/// The stress of the Full rule at one point.
pub struct PointStress {
    /// First Piola stress P: penalty p cof F, viscous, shear stabilization \[Pa\].
    pub piola: Matrix3<f64>,
    /// Stored energy density ½k(J − 1)² + W_shear [J/m³].
    pub energy_density: f64,
    /// J = det F.
    pub j: f64,
}

/// P at a point from F and Ḟ (the terms of `fluid`, Full rule: every term at the point).
#[inline]
pub fn point_stress(mat: &FluidMaterial, f: &Matrix3<f64>, fdot: &Matrix3<f64>) -> PointStress {
    let (k, c) = (mat.bulk_modulus, mat.bulk_viscosity);
    let cof = cofactor(f);
    let j = f.column(0).dot(&cof.column(0));
    let jdot = cof.component_mul(fdot).sum();
    let mut piola = (k * (j - 1.0) + c * jdot) * cof;
    let mut energy_density = 0.5 * k * (j - 1.0).powi(2);
    if mat.include_viscous {
        piola +=
            viscous_piola(mat.viscosity, &PointKinematics { f: *f, fdot: *fdot, cof, j, jdot });
    }
    if mat.shear_modulus > 0.0 {
        let (p_shear, w) = shear_piola(mat.shear_modulus, f);
        piola += p_shear;
        energy_density += w;
    }
    PointStress { piola, energy_density, j }
}

impl MeshForceKernel {
    /// The kernel of the main quadrature of `elements` (n × n × n points, the order every
    /// element was built with).
    pub fn new(elements: &[BrickElement], quadrature: usize) -> Self {
        let pts = gauss_cube(quadrature);
        let nq = pts.len();
        let mut parent = vec![0.0; SHAPE_FUNCTIONS * 3 * nq];
        for (q, (xi, _)) in pts.iter().enumerate() {
            let mut values = [0.0; SHAPE_FUNCTIONS];
            let mut grad = ShapeGradients::zeros();
            shape_functions(*xi, [1.0; 3], &mut values, &mut grad);
            for beta in 0..3 {
                let col = beta * nq + q;
                parent[col * SHAPE_FUNCTIONS..(col + 1) * SHAPE_FUNCTIONS]
                    .copy_from_slice(grad.column(beta).as_slice());
            }
        }
        let mut maps = vec![0.0; 9 * nq * elements.len()];
        let mut weights = vec![0.0; nq * elements.len()];
        for (el, brick) in elements.iter().enumerate() {
            for (q, p) in brick.points.iter().enumerate() {
                weights[el * nq + q] = p.weight;
                for a in 0..3 {
                    for b in 0..3 {
                        maps[(9 * el + 3 * a + b) * nq + q] = p.parent_map[(a, b)];
                    }
                }
            }
        }
        let scales = elements
            .iter()
            .map(|el| {
                let mut c = [1.0; SHAPE_FUNCTIONS];
                for k in 0..super::NODES {
                    for m in 0..3 {
                        c[4 * k + 1 + m] = el.size[m];
                    }
                }
                c
            })
            .collect();
        MeshForceKernel {
            points: nq,
            parent,
            scales,
            maps,
            weights,
            path: KernelPath::detected(),
            work: RefCell::new(MeshWork::default()),
        }
    }

    /// The same kernel on `path` (the AVX2 paths only where the CPU has AVX2 and FMA, else
    /// `Portable`).
    pub fn with_path(mut self, path: KernelPath) -> Self {
        self.path = path.on_this_cpu();
        self
    }

    /// The path this kernel runs.
    pub fn path(&self) -> KernelPath {
        self.path
    }

    /// Internal forces of every element (in the order of `elements`) at coordinates `e` and
    /// rates `edot` (one 3×32 matrix per element).
    pub fn internal_forces(
        &self,
        elements: &[BrickElement],
        mat: &FluidMaterial,
        e: &[ElementCoordinates],
        edot: &[ElementCoordinates],
    ) -> Vec<ElementForces> {
        let nel = elements.len();
        let nq = self.points;
        let rows = 3 * nq;
        let s = SHAPE_FUNCTIONS;
        assert!(e.len() == nel && edot.len() == nel, "one coordinate matrix per element");
        assert!(
            elements.iter().all(|el| el.points.len() == nq),
            "every element on the kernel's quadrature"
        );
        // at least six columns of P̂ᵀ (nalgebra hands only products whose every dimension
        // exceeds 5 to matrixmultiply); the padding columns stay zero
        let cols = (3 * nel).max(6);
        let mut work = self.work.borrow_mut();
        work.fit(nel, nq, cols);
        let MeshWork { coords, ff, stress, qt, j, energy_density, cof_hat } = &mut *work;
        let kd = mat.dilatation_modulus;
        // [diag(c) ēᵀ, diag(c) ė̄ᵀ] per element: 32 × 6 n_el
        for (el, block) in coords.chunks_exact_mut(6 * s).enumerate() {
            let c = &self.scales[el];
            for a in 0..s {
                for i in 0..3 {
                    block[a + s * i] = c[a] * e[el][(i, a)];
                    block[a + s * (3 + i)] = c[a] * edot[el][(i, a)];
                }
            }
        }
        // ff[(β n_q + q) + rows (6 el + i)] = F̂_iβ at q, column 6 el + 3 + i: the rate
        {
            let phi_t = DMatrixView::from_slice_with_strides(&self.parent, rows, s, s, 1);
            let b = DMatrixView::from_slice(coords, s, 6 * nel);
            let mut c = DMatrixViewMut::from_slice(ff, rows, 6 * nel);
            c.gemm(1.0, &phi_t, &b, 0.0);
        }
        // P̂ᵀ stacked: stress[(β n_q + q) + rows (3 el + i)]
        let mut out = Vec::with_capacity(nel);
        for el in 0..nel {
            let fcols = &ff[rows * 6 * el..rows * 6 * (el + 1)];
            let maps = &self.maps[9 * nq * el..9 * nq * (el + 1)];
            let weights = &self.weights[nq * el..nq * (el + 1)];
            let scols = &mut stress[rows * 3 * el..rows * 3 * (el + 1)];
            if mat.include_viscous {
                // point by point through `point_stress` (the viscous stress is rarely on)
                for q in 0..nq {
                    let f_hat = Matrix3::from_fn(|i, b| fcols[b * nq + q + rows * i]);
                    let fdot_hat = Matrix3::from_fn(|i, b| fcols[b * nq + q + rows * (3 + i)]);
                    let t = Matrix3::from_fn(|a, b| maps[(3 * a + b) * nq + q]);
                    let st = point_stress(mat, &(f_hat * t), &(fdot_hat * t));
                    j[q] = st.j;
                    energy_density[q] = st.energy_density;
                    let p_hat = weights[q] * st.piola * t.transpose();
                    let g_hat = weights[q] * cofactor(&(f_hat * t)) * t.transpose();
                    for i in 0..3 {
                        for b in 0..3 {
                            scols[b * nq + q + rows * i] = p_hat[(i, b)];
                            cof_hat[b * nq + q + rows * i] = g_hat[(i, b)];
                        }
                    }
                }
            } else {
                let args = StressArgs { mat, nq, rows, fcols, maps, weights };
                let outs = StressOutputs {
                    scols,
                    j,
                    energy_density,
                    cof_hat: (kd > 0.0).then_some(cof_hat.as_mut_slice()),
                };
                match self.path {
                    #[cfg(target_arch = "x86_64")]
                    KernelPath::Avx2Fma if avx2_fma_available() => {
                        // SAFETY: stress_points_avx2_fma only needs AVX2 and FMA, which the
                        // CPU has (checked on this line).
                        unsafe { stress_points_avx2_fma::<true>(&args, outs) }
                    }
                    #[cfg(target_arch = "x86_64")]
                    KernelPath::Avx2 if avx2_fma_available() => {
                        // SAFETY: as above.
                        unsafe { stress_points_avx2_fma::<false>(&args, outs) }
                    }
                    _ => stress_points::<LANES, false>(&args, outs),
                }
            }
            let mut dilatation_energy = 0.0;
            if kd > 0.0 {
                // the dilatation moments (fluid module doc): m_i = Σ w φ_i (J − 1), then the
                // pressure k_d Σ_i m_i φ_i at each point acts through w cof F Tᵀ
                let basis = &elements[el].pressure_basis;
                let mut m = [0.0; PRESSURE_FUNCTIONS];
                for ((phis, w), jq) in basis.iter().zip(weights).zip(j.iter()) {
                    for (mi, phi) in m.iter_mut().zip(phis) {
                        *mi += w * phi * (jq - 1.0);
                    }
                }
                dilatation_energy = 0.5 * kd * m.iter().map(|x| x * x).sum::<f64>();
                for (q, phis) in basis.iter().enumerate() {
                    let dp: f64 = kd * m.iter().zip(phis).map(|(mi, phi)| mi * phi).sum::<f64>();
                    for i in 0..3 {
                        for b in 0..3 {
                            let at = b * nq + q + rows * i;
                            scols[at] += dp * cof_hat[at];
                        }
                    }
                }
            }
            let (mut energy, mut volume, mut min_j) = (dilatation_energy, 0.0, f64::INFINITY);
            for q in 0..nq {
                volume += weights[q] * j[q];
                energy += weights[q] * energy_density[q];
                min_j = min_j.min(j[q]);
            }
            out.push(ElementForces {
                force: ElementCoordinates::zeros(),
                energy,
                volume,
                min_jacobian: min_j,
            });
        }
        {
            let phi = DMatrixView::from_slice(&self.parent, s, rows);
            let sv = DMatrixView::from_slice(stress, rows, cols);
            let mut c = DMatrixViewMut::from_slice(qt, s, cols);
            c.gemm(1.0, &phi, &sv, 0.0);
        }
        for (el, f) in out.iter_mut().enumerate() {
            let c = &self.scales[el];
            f.force = ElementCoordinates::from_fn(|i, a| c[a] * qt[a + s * (3 * el + i)]);
        }
        out
    }
}

/// The read-only operands of the per-point algebra of one element.
struct StressArgs<'a> {
    mat: &'a FluidMaterial,
    nq: usize,
    rows: usize,
    fcols: &'a [f64],
    maps: &'a [f64],
    weights: &'a [f64],
}

/// What the per-point algebra of one element writes: P̂ᵀ (`scols`), J, the energy density
/// and, where asked for, w cof F Tᵀ in P̂ᵀ's layout.
struct StressOutputs<'a> {
    scols: &'a mut [f64],
    j: &'a mut [f64],
    energy_density: &'a mut [f64],
    cof_hat: Option<&'a mut [f64]>,
}

/// [`stress_points`] compiled with AVX2 and FMA, the multiply-adds fused with `FUSED`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn stress_points_avx2_fma<const FUSED: bool>(args: &StressArgs, outs: StressOutputs) {
    stress_points::<WIDE_LANES, FUSED>(args, outs)
}

/// The per-point algebra of one element, `L` points at a time, then the rest one by one;
/// `FMA`: fused multiply-adds.
#[inline(always)]
fn stress_points<const L: usize, const FMA: bool>(args: &StressArgs, mut outs: StressOutputs) {
    let mut q0 = 0;
    while q0 + L <= args.nq {
        stress_chunk::<L, FMA>(args, q0, &mut outs);
        q0 += L;
    }
    for q in q0..args.nq {
        stress_chunk::<1, FMA>(args, q, &mut outs);
    }
}

/// a b + c, fused (one rounding) with `FMA`.
#[inline(always)]
fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// a b − c d (the products fused into the difference with `FMA`).
#[inline(always)]
fn msub<const FMA: bool>(a: f64, b: f64, c: f64, d: f64) -> f64 {
    madd::<FMA>(a, b, -(c * d))
}

/// a₀ b₀ + a₁ b₁ + a₂ b₂, summed in that order.
#[inline(always)]
fn dot3<const FMA: bool>(a: [f64; 3], b: [f64; 3]) -> f64 {
    madd::<FMA>(a[2], b[2], madd::<FMA>(a[1], b[1], a[0] * b[0]))
}

/// The Full rule's stress (`point_stress` without the viscous term) at the points
/// q0..q0+L of one element, from the component runs of F̂, F̂̇ (`fcols`) and T (`maps`):
/// writes P̂ = w P Tᵀ, J, the energy density (and w cof F Tᵀ where asked) into `outs`.
#[inline(always)]
fn stress_chunk<const L: usize, const FMA: bool>(
    args: &StressArgs,
    q0: usize,
    outs: &mut StressOutputs,
) {
    let &StressArgs { mat, nq, rows, fcols, maps, weights } = args;
    let load = |src: &[f64], start: usize| -> [f64; L] {
        let mut v = [0.0; L];
        v.copy_from_slice(&src[start..start + L]);
        v
    };
    // F̂_ib, F̂̇_ib, T_ab as [component][lane]
    let mut fh = [[0.0; L]; 9];
    let mut fdh = [[0.0; L]; 9];
    let mut t = [[0.0; L]; 9];
    for i in 0..3 {
        for b in 0..3 {
            fh[3 * i + b] = load(fcols, b * nq + q0 + rows * i);
            fdh[3 * i + b] = load(fcols, b * nq + q0 + rows * (3 + i));
            t[3 * i + b] = load(maps, (3 * i + b) * nq + q0);
        }
    }
    let w = load(weights, q0);
    let (k, c, g) = (mat.bulk_modulus, mat.bulk_viscosity, mat.shear_modulus);
    let mut f = [[0.0; L]; 9];
    let mut fd = [[0.0; L]; 9];
    for i in 0..3 {
        for a in 0..3 {
            for l in 0..L {
                let tc = [t[a][l], t[3 + a][l], t[6 + a][l]];
                f[3 * i + a][l] =
                    dot3::<FMA>([fh[3 * i][l], fh[3 * i + 1][l], fh[3 * i + 2][l]], tc);
                fd[3 * i + a][l] =
                    dot3::<FMA>([fdh[3 * i][l], fdh[3 * i + 1][l], fdh[3 * i + 2][l]], tc);
            }
        }
    }
    let mut piola = [[0.0; L]; 9];
    // cof F per lane, kept only where the dilatation moments need it (`outs.cof_hat`)
    let keep_cof = outs.cof_hat.is_some();
    let mut cofs = [[0.0; L]; 9];
    let mut jv = [0.0; L];
    let mut ev = [0.0; L];
    for l in 0..L {
        let m = |r: usize, col: usize| f[3 * r + col][l];
        // cof F = [f2 × f3, f3 × f1, f1 × f2] with the columns f_I of F; by_column[3 col + r]
        let d = msub::<FMA>;
        let by_column = [
            d(m(1, 1), m(2, 2), m(2, 1), m(1, 2)),
            d(m(2, 1), m(0, 2), m(0, 1), m(2, 2)),
            d(m(0, 1), m(1, 2), m(1, 1), m(0, 2)),
            d(m(1, 2), m(2, 0), m(2, 2), m(1, 0)),
            d(m(2, 2), m(0, 0), m(0, 2), m(2, 0)),
            d(m(0, 2), m(1, 0), m(1, 2), m(0, 0)),
            d(m(1, 0), m(2, 1), m(2, 0), m(1, 1)),
            d(m(2, 0), m(0, 1), m(0, 0), m(2, 1)),
            d(m(0, 0), m(1, 1), m(1, 0), m(0, 1)),
        ];
        // row-major like F: cof[3 r + col]
        let cof: [f64; 9] = std::array::from_fn(|x| by_column[3 * (x % 3) + x / 3]);
        if keep_cof {
            for r in 0..9 {
                cofs[r][l] = cof[r];
            }
        }
        let j = dot3::<FMA>([m(0, 0), m(1, 0), m(2, 0)], [cof[0], cof[3], cof[6]]);
        let mut jdot = 0.0;
        for r in 0..9 {
            jdot = madd::<FMA>(cof[r], fd[r][l], jdot);
        }
        let p = madd::<FMA>(c, jdot, k * (j - 1.0));
        for r in 0..9 {
            piola[r][l] = p * cof[r];
        }
        let mut energy = 0.5 * k * (j - 1.0) * (j - 1.0);
        if g > 0.0 {
            // E = ½(FᵀF − I), S = 2G dev E, P += F S, W = G |dev E|²
            let mut e = [0.0; 9];
            for a in 0..3 {
                for b in 0..3 {
                    let gram =
                        dot3::<FMA>([m(0, a), m(1, a), m(2, a)], [m(0, b), m(1, b), m(2, b)]);
                    e[3 * a + b] = 0.5 * (gram - if a == b { 1.0 } else { 0.0 });
                }
            }
            let tr = (e[0] + e[4] + e[8]) / 3.0;
            e[0] -= tr;
            e[4] -= tr;
            e[8] -= tr;
            let mut dd = 0.0;
            for x in e {
                dd = madd::<FMA>(x, x, dd);
            }
            energy += g * dd;
            for r in 0..3 {
                for b in 0..3 {
                    let fs = dot3::<FMA>([m(r, 0), m(r, 1), m(r, 2)], [e[b], e[3 + b], e[6 + b]]);
                    piola[3 * r + b][l] = madd::<FMA>(2.0 * g, fs, piola[3 * r + b][l]);
                }
            }
        }
        jv[l] = j;
        ev[l] = energy;
    }
    // P̂ = w P Tᵀ: P̂_ib = w Σ_a P_ia T_ba; the same map of cof F where asked
    let weighted_times_tt = |m: &[[f64; L]; 9], out: &mut [f64]| {
        for i in 0..3 {
            for b in 0..3 {
                let mut v = [0.0; L];
                for l in 0..L {
                    v[l] = w[l]
                        * dot3::<FMA>(
                            [m[3 * i][l], m[3 * i + 1][l], m[3 * i + 2][l]],
                            [t[3 * b][l], t[3 * b + 1][l], t[3 * b + 2][l]],
                        );
                }
                let start = b * nq + q0 + rows * i;
                out[start..start + L].copy_from_slice(&v);
            }
        }
    };
    weighted_times_tt(&piola, outs.scols);
    if let Some(cof_hat) = outs.cof_hat.as_deref_mut() {
        weighted_times_tt(&cofs, cof_hat);
    }
    outs.j[q0..q0 + L].copy_from_slice(&jv);
    outs.energy_density[q0..q0 + L].copy_from_slice(&ev);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::VolumetricRule;
    use crate::element::brick::straight_box;
    use crate::element::fluid::internal_forces;

    /// Three elements of different sizes on slightly curved references, each deformed and
    /// moving, for the Full rule at `q`³ points.
    fn case(q: usize) -> (Vec<BrickElement>, Vec<ElementCoordinates>, Vec<ElementCoordinates>) {
        let sizes = [[1.2, 0.8, 0.6], [0.5, 1.7, 0.9], [2.0, 0.4, 1.1]];
        let wobble = |seed: usize, scale: f64| {
            ElementCoordinates::from_fn(|i, a| scale * ((seed * 31 + i * 7 + a * 3) as f64).sin())
        };
        let refs: Vec<ElementCoordinates> =
            sizes.iter().enumerate().map(|(k, &sz)| straight_box(sz) + wobble(k, 0.02)).collect();
        let elements = sizes
            .iter()
            .zip(&refs)
            .map(|(&sz, e0)| BrickElement::new([0; 8], sz, e0, q, false).expect("valid"))
            .collect();
        let e = refs.iter().enumerate().map(|(k, e0)| e0 + wobble(k + 5, 0.03)).collect();
        let edot = (0..sizes.len()).map(|k| wobble(k + 9, 0.3)).collect();
        (elements, e, edot)
    }

    fn material(shear_modulus: f64) -> FluidMaterial {
        FluidMaterial {
            viscosity: 0.0,
            bulk_modulus: 2e6,
            bulk_viscosity: 3e4,
            rule: VolumetricRule::Full,
            shear_modulus,
            dilatation_modulus: 0.0,
            include_viscous: false,
        }
    }

    fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
        let norm = b.iter().map(|x| x * x).sum::<f64>().sqrt();
        a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt() / norm
    }

    #[test]
    fn avx2_paths_agree_with_the_portable_one_and_the_point_loop() {
        for q in [2, 3, 4] {
            let (elements, e, edot) = case(q);
            let portable = MeshForceKernel::new(&elements, q).with_path(KernelPath::Portable);
            assert_eq!(portable.path(), KernelPath::Portable);
            // with the dilatation moments too (k_d above the penalty k, so that a wrong term shows)
            let with_moments = FluidMaterial { dilatation_modulus: 5e6, ..material(1e3) };
            for mat in [material(0.0), material(1e3), with_moments] {
                let a = portable.internal_forces(&elements, &mat, &e, &edot);
                for path in [KernelPath::Avx2, KernelPath::Avx2Fma] {
                    let fast = MeshForceKernel::new(&elements, q).with_path(path);
                    let b = fast.internal_forces(&elements, &mat, &e, &edot);
                    for (k, (a, b)) in a.iter().zip(&b).enumerate() {
                        let slow = internal_forces(&elements[k], &mat, &e[k], &edot[k]);
                        let d = rel_diff(b.force.as_slice(), slow.force.as_slice());
                        assert!(d < 1e-12, "q {q} element {k}: {path:?} vs point loop {d:e}");
                        let de = (b.energy - slow.energy).abs() / slow.energy.abs();
                        assert!(de < 1e-12, "q {q} element {k}: energy vs point loop {de:e}");
                        if fast.path() != KernelPath::Avx2Fma {
                            // the same operations in the same order: the same bits
                            assert_eq!(a.force, b.force, "q {q} element {k}: {path:?}");
                            assert_eq!(a.energy.to_bits(), b.energy.to_bits());
                            assert_eq!(a.volume.to_bits(), b.volume.to_bits());
                            continue;
                        }
                        let d = rel_diff(b.force.as_slice(), a.force.as_slice());
                        assert!(d < 1e-13, "q {q} element {k}: fused vs portable {d:e}");
                        assert!((a.energy - b.energy).abs() <= 1e-13 * a.energy.abs());
                        assert!((a.volume - b.volume).abs() <= 1e-14 * a.volume);
                        assert!((a.min_jacobian - b.min_jacobian).abs() <= 1e-14);
                    }
                }
            }
        }
    }

    #[test]
    fn each_path_is_deterministic() {
        let (elements, e, edot) = case(4);
        let mat = material(1e3);
        for path in [KernelPath::Portable, KernelPath::Avx2, KernelPath::Avx2Fma] {
            let first = MeshForceKernel::new(&elements, 4)
                .with_path(path)
                .internal_forces(&elements, &mat, &e, &edot);
            let kernel = MeshForceKernel::new(&elements, 4).with_path(path);
            for _ in 0..3 {
                let again = kernel.internal_forces(&elements, &mat, &e, &edot);
                for (a, b) in again.iter().zip(&first) {
                    assert_eq!(a.force, b.force, "{path:?}: bit-identical run to run");
                    assert_eq!(a.energy.to_bits(), b.energy.to_bits());
                }
            }
        }
    }
}
