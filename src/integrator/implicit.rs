//! Generalized-α (Chung & Hulbert 1993) for M Ẍ = Q(X, Ẋ, t), with Newton on Aₙ₊₁:
//!
//! ```text
//! Xₙ₊₁ = Xₙ + h Vₙ + h²[(½ − β) Aₙ + β Aₙ₊₁],   Vₙ₊₁ = Vₙ + h[(1 − γ) Aₙ + γ Aₙ₊₁]
//! R(Aₙ₊₁) = (1 − α_m) M Aₙ₊₁ + α_m M Aₙ − (1 − α_f) Qₙ₊₁ − α_f Qₙ = 0
//! ∂R/∂Aₙ₊₁ = (1 − α_m) M + (1 − α_f)(β h² K + γ h C),  K = −∂Q/∂X, C = −∂Q/∂Ẋ
//! α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1), γ = ½ − α_m + α_f, β = ¼(1 − α_m + α_f)²
//! ```
//!
//! Second-order accurate (γ = ½ − α_m + α_f); unconditionally stable for linear systems, with
//! the spectral radius of the amplification matrix going to ρ∞ as ωh → ∞ (β as above). ρ∞ < 1
//! damps the penalty's pressure and contact modes while the slow sloshing modes (ωh ≪ 1) keep
//! their energy to O((ωh)³); ρ∞ = 1 has no numerical damping.
//!
//! The iteration matrix is factorized by `linalg::Factorization` (Cholesky of its symmetric
//! part, in single precision unless `solver.singlePrecision` is off; LU if it is not nearly
//! symmetric or not definite); a Newton matrix only has to approximate the Jacobian, the
//! residual is exact.
//!
//! Jacobian reuse: the factorized iteration matrix is kept across steps of the same h and
//! refreshed when Newton contracts slowly. Between refreshes, Broyden's "good" secant update
//! corrects it within a step (in product form, so the factors are never touched): each
//! iteration costs one solve and a few dot products more, and the iterations contract faster
//! than with the frozen matrix (`solver.secantUpdates`, on by default). The updates start
//! afresh at every step and every refresh, so they carry no state. The state the matrix was
//! formed at (its [`JacobianAnchor`]) is part of the saved state, so a restored simulation
//! rebuilds the very same matrix and continues bit-identically.
//!
//! Both shortcuts make the accepted step a rough function of its inputs: a single-precision
//! solve rounds each correction to 24 bits, and a secant update divides by the size of the
//! last correction, so the step's sensitivity to its inputs does not shrink with the Newton
//! error. Two runs whose inputs differ by an ulp drift apart through them (docs/method.md
//! §8). With both off, every correction is a fixed linear map of the residual between
//! refreshes, and the step's sensitivity contracts to the exact step's like the Newton error.
//!
//! Convergence: a step is accepted once an evaluated iterate's residual is within the
//! tolerance (after at least one correction), or — `solver.predictedConvergence`, on by
//! default — once the contraction observed over the last two evaluated iterates,
//! ρ = |R_k|/|R_{k−1}| < 1, predicts the residual of the iterate just corrected below it:
//! ρ |R_k| ≤ tol. That iterate is then accepted without evaluating its forces; its Qₙ₊₁ (which
//! the next step needs) is the one that zeroes its residual, ((1 − α_m) M Aₙ₊₁ + α_m M Aₙ −
//! α_f Qₙ)/(1 − α_f), and the step's outputs are those of the last evaluated iterate, one
//! correction earlier. It spares one force evaluation in most steps (measured: the lateral
//! paper scene's 1374 evaluations become 1062); what it changes is within the Newton error
//! (docs/decisions.md, 2026-12-24).
//!
//! A stiff low-rank part of the matrix ([`System::low_rank_part`]: the dilatation moments'
//! c_K k_d Σ Γ_i Γ_iᵀ) is not kept with the rest: the system leaves it out of the matrix, and
//! each step takes it from its own predictor state and applies it to the kept factor by the
//! Woodbury identity (`low_rank`). Its directions turn with the liquid, and a kept matrix
//! that holds them stops contracting within a step or two.
//!
//! [`advance`] takes equal steps of at most `solver.maxStep` (× [`REST_STEP_FACTOR`] while
//! [`System::at_rest`]); a failed step is retried with half the step for the rest of the
//! span, down to [`MIN_STEP_FRACTION`] of that step.

use super::low_rank::WoodburySolve;
use super::{
    record, substeps, Evaluation, Failure, IterationCoefficients, State, StepFailure, StepReport,
    System,
};
use crate::config::SolverParameters;
use crate::linalg::{Factorization, OutOfMemory};
use nalgebra::DMatrix;

/// Smallest step, as a fraction of the advance's largest, before a Newton failure is final.
pub const MIN_STEP_FRACTION: f64 = 1.0 / 256.0;
/// Steps at rest: while [`System::at_rest`], the step may grow to this multiple of
/// `solver.maxStep` (never beyond the span of the advance). Settled sloshing of < 1 mm/s has
/// an amplitude below 1 mm, where the larger step's period error (≈ (ωh)²/12 ≈ 0.7 % at
/// h = 0.1 s) and numerical damping do not matter; the penalty and contact modes are damped
/// at any step.
pub const REST_STEP_FACTOR: f64 = 10.0;
/// Newton iterations per step before the step fails.
const MAX_ITERATIONS: usize = 25;
/// The kept matrix is formed again (once a step) when an iteration shrinks the residual by
/// less than this factor, or after [`REFRESH_ITERATIONS`] iterations: a refresh costs about
/// as much as 15–20 force evaluations on the default mesh, so a slowly contracting iteration
/// is kept going a while first (docs/decisions.md).
const REFRESH_CONTRACTION: f64 = 0.8;
/// See [`REFRESH_CONTRACTION`].
const REFRESH_ITERATIONS: usize = 8;

/// Coefficients of generalized-α for a spectral radius ρ∞ (Chung & Hulbert 1993, see the
/// module doc).
#[derive(Clone, Copy, Debug)]
pub struct GeneralizedAlpha {
    pub alpha_m: f64,
    pub alpha_f: f64,
    pub beta: f64,
    pub gamma: f64,
}

impl GeneralizedAlpha {
    pub fn new(rho_infinity: f64) -> Self {
        let alpha_m = (2.0 * rho_infinity - 1.0) / (rho_infinity + 1.0);
        let alpha_f = rho_infinity / (rho_infinity + 1.0);
        let gamma = 0.5 - alpha_m + alpha_f;
        let beta = 0.25 * (1.0 - alpha_m + alpha_f).powi(2);
        GeneralizedAlpha { alpha_m, alpha_f, beta, gamma }
    }

    /// The iteration matrix's weights (1 − α_m, (1 − α_f) β h², (1 − α_f) γ h) for step h.
    pub fn iteration_coefficients(&self, h: f64) -> IterationCoefficients {
        IterationCoefficients {
            mass: 1.0 - self.alpha_m,
            stiffness: (1.0 - self.alpha_f) * self.beta * h * h,
            damping: (1.0 - self.alpha_f) * self.gamma * h,
        }
    }
}

/// Where an iteration matrix was formed: enough to form it again exactly.
#[derive(Clone, Debug, PartialEq)]
pub struct JacobianAnchor<D> {
    /// The step \[s\].
    pub h: f64,
    pub x: DMatrix<f64>,
    pub v: DMatrix<f64>,
    pub drive: D,
}

/// What generalized-α keeps between steps and advances: the factorized iteration matrix and
/// its anchor. Only the anchor is part of a saved state; the matrix is formed from it again on
/// first use.
pub struct Memory<D> {
    factor: Option<Factorization>,
    /// Whether a band iteration matrix that is not definite may be factorized by the band LU
    /// ([`Factorization::with_band_lu`]): only at the shortest step, where no shorter one is
    /// left to try.
    band_lu: bool,
    /// The system's stiff low-rank part on that factor (`low_rank`), formed at the anchor
    /// with it, then again at each step's own predictor state.
    stiff: Option<WoodburySolve>,
    anchor: Option<JacobianAnchor<D>>,
}

impl<D> Default for Memory<D> {
    fn default() -> Self {
        Memory { factor: None, band_lu: false, stiff: None, anchor: None }
    }
}

impl<D: Clone> Memory<D> {
    /// Where the current iteration matrix was formed (None: no matrix).
    pub fn anchor(&self) -> Option<&JacobianAnchor<D>> {
        self.anchor.as_ref()
    }

    /// Restores an anchor (a saved state, or a rollback): the matrix is formed from it on
    /// first use, without counting it as a factorization (the original run counted it).
    pub fn restore(&mut self, anchor: Option<JacobianAnchor<D>>) {
        self.factor = None;
        self.stiff = None;
        self.anchor = anchor;
    }

    /// Forgets the matrix and its anchor.
    fn clear(&mut self) {
        self.restore(None);
    }

    fn form<S: System<Drive = D>>(
        &mut self,
        system: &mut S,
        ga: &GeneralizedAlpha,
        single_precision: bool,
        anchor: JacobianAnchor<D>,
    ) -> Result<(), OutOfMemory> {
        let c = ga.iteration_coefficients(anchor.h);
        let jac = system.iteration_matrix(&anchor.x, &anchor.v, &anchor.drive, &c);
        let jac = match jac {
            Ok(jac) => jac,
            Err(e) => {
                self.clear();
                return Err(e);
            }
        };
        let start = std::time::Instant::now();
        self.factor = Factorization::with_band_lu(jac, single_precision, self.band_lu);
        self.take_stiff_part(system, &c, &anchor.x);
        record(system, start, |p| &mut p.factorization);
        self.anchor = Some(anchor);
        Ok(())
    }

    /// The system's stiff low-rank part at X on the current factor (`low_rank`). A singular
    /// capacitance S drops the factor too: the step then fails as with a singular matrix and
    /// is retried shorter.
    fn take_stiff_part<S: System<Drive = D>>(
        &mut self,
        system: &mut S,
        c: &IterationCoefficients,
        x: &DMatrix<f64>,
    ) {
        self.stiff = None;
        if let (Some(factor), Some(part)) = (&self.factor, system.low_rank_part(x, c)) {
            self.stiff = WoodburySolve::new(factor, part);
            if self.stiff.is_none() {
                self.factor = None;
            }
        }
    }
}

/// Advances `state` to `t_end` (see the module doc); `memory` is this method's. On failure
/// the state is that of the last accepted step.
pub fn advance<S: System>(
    system: &mut S,
    state: &mut State,
    memory: &mut Memory<S::Drive>,
    solver: &SolverParameters,
    t_end: f64,
) -> Result<(StepReport, S::Evaluation), Failure> {
    let ga = GeneralizedAlpha::new(solver.rho_infinity);
    let h_max = solver.max_step * if system.at_rest() { REST_STEP_FACTOR } else { 1.0 };
    let h_min = h_max * MIN_STEP_FRACTION;
    let t_start = state.time;
    let mut report = StepReport::default();
    let mut n = substeps(t_end - t_start, h_max);
    let mut h = (t_end - t_start) / n as f64;
    let mut base = t_start;
    let mut done = 0;
    let mut last = None;
    while done < n {
        let ti = if done + 1 == n { t_end } else { base + h * (done + 1) as f64 };
        if !solver.jacobian_reuse {
            memory.clear();
        }
        memory.band_lu = h * 0.5 < h_min;
        match step(system, &ga, solver, memory, state, ti) {
            Ok((eval, work)) => {
                report.steps += 1;
                report.newton_iterations += work.iterations as u64;
                report.factorizations += work.factorizations as u64;
                done += 1;
                last = Some(eval);
            }
            Err(reason) => {
                // a shorter step needs as much memory: only Newton failures are retried
                let out_of_memory = matches!(reason, StepFailure::OutOfMemory { .. });
                if out_of_memory || h * 0.5 < h_min {
                    report.last_step = h;
                    return Err(Failure { reason, report });
                }
                h *= 0.5;
                n = substeps(t_end - state.time, h);
                h = (t_end - state.time) / n as f64;
                base = state.time;
                done = 0;
                report.halvings += 1;
            }
        }
    }
    report.last_step = h;
    Ok((report, last.expect("at least one step")))
}

/// Newton work of one step.
struct StepWork {
    iterations: usize,
    factorizations: usize,
}

/// One generalized-α step from the state's time to t1. `state.a` holds Aₙ on entry and Aₙ₊₁
/// on exit, `state.q` Qₙ and Qₙ₊₁. The state is unchanged on failure.
fn step<S: System>(
    system: &mut S,
    ga: &GeneralizedAlpha,
    solver: &SolverParameters,
    memory: &mut Memory<S::Drive>,
    state: &mut State,
    t1: f64,
) -> Result<(S::Evaluation, StepWork), StepFailure> {
    let tolerance = solver.newton_tolerance;
    let single = solver.single_precision;
    let h = t1 - state.time;
    let drive = system.drive_at(t1);
    let scale = system.residual_scale();
    let const_part = ga.alpha_m * system.mass_times(&state.a) - ga.alpha_f * &state.q;
    let x_pred = &state.x + h * &state.v + h * h * (0.5 - ga.beta) * &state.a;
    let v_pred = &state.v + h * (1.0 - ga.gamma) * &state.a;
    let mut a_new = state.a.clone();
    system.predict_acceleration(&mut a_new, state.time, t1);
    let mut work = StepWork { iterations: 0, factorizations: 0 };
    match &memory.anchor {
        // a matrix of another step size is stale (steps a few ulps apart share it)
        Some(a) if (a.h - h).abs() > 1e-9 * h => memory.clear(),
        Some(a) if memory.factor.is_none() => {
            // form the matrix of a restored state again (not counted: the original run did)
            let a = a.clone();
            memory.form(system, ga, single, a).map_err(|e| out_of_memory(t1, e))?;
        }
        _ => {}
    }
    let mut refreshed = false;
    let mut formed_here = false;
    let mut last_norm = f64::INFINITY;
    // Newton steps since the matrix was formed (Broyden's secant updates, see below)
    let mut steps: Vec<DMatrix<f64>> = Vec::new();
    for it in 0..MAX_ITERATIONS {
        let x_new = &x_pred + h * h * ga.beta * &a_new;
        let v_new = &v_pred + h * ga.gamma * &a_new;
        let eval = system.forces(&x_new, &v_new, &drive);
        let residual = (1.0 - ga.alpha_m) * system.mass_times(&a_new) + &const_part
            - (1.0 - ga.alpha_f) * eval.q();
        let norm = residual.norm();
        if !norm.is_finite() {
            return Err(StepFailure::NonFinite { time: t1 });
        }
        work.iterations = it + 1;
        // converged, after at least one correction: accepting the predictor itself whenever
        // its residual is below the tolerance lets the error of every step at rest have the
        // same sign, and the energy of a resting liquid creeps up
        if norm <= tolerance * scale && it > 0 {
            state.time = t1;
            state.x = x_new;
            state.v = v_new;
            state.a = a_new;
            state.q = eval.q().clone();
            return Ok((eval, work));
        }
        // refresh the Jacobian when missing, or (once per step) when the iteration contracts
        // slowly or takes long
        let slow = norm > REFRESH_CONTRACTION * last_norm || it >= REFRESH_ITERATIONS;
        if memory.factor.is_none() || (it > 0 && slow && !refreshed) {
            let anchor = JacobianAnchor { h, x: x_new.clone(), v: v_new, drive: drive.clone() };
            memory.form(system, ga, single, anchor).map_err(|e| out_of_memory(t1, e))?;
            work.factorizations += 1;
            refreshed = it > 0;
            steps.clear();
            formed_here = true;
        }
        // converged by prediction once this iterate is corrected (module doc): the
        // contraction from the previous iterate predicts the corrected one's residual
        let predicted = solver.predicted_convergence
            && it > 0
            && norm < last_norm
            && norm * (norm / last_norm) <= tolerance * scale;
        if norm > last_norm {
            // the secant updates made things worse: restart from the plain matrix
            steps.clear();
        }
        last_norm = norm;
        if it == 0 && !formed_here && memory.stiff.is_some() {
            // the stiff part from this step's state, on the reused factor (`low_rank`)
            let start = std::time::Instant::now();
            memory.take_stiff_part(system, &ga.iteration_coefficients(h), &x_new);
            record(system, start, |p| &mut p.factorization);
        }
        let Some(factor) = memory.factor.as_ref() else {
            // a singular iteration matrix (or Woodbury capacitance)
            memory.clear();
            return Err(StepFailure::NewtonFailed {
                time: t1,
                iterations: it + 1,
                residual: norm / scale,
            });
        };
        let mut z = residual;
        let start = std::time::Instant::now();
        match &memory.stiff {
            Some(stiff) => stiff.solve_in_place(factor, z.as_mut_slice()),
            None => factor.solve_in_place(z.as_mut_slice()),
        }
        record(system, start, |p| &mut p.solves);
        z.neg_mut();
        if solver.secant_updates {
            broyden(&mut steps, &mut z);
        }
        a_new += &z;
        if solver.secant_updates {
            steps.push(z);
        }
        if predicted {
            // the iterate just corrected is accepted unevaluated, with the Q that makes its
            // residual zero
            let q =
                ((1.0 - ga.alpha_m) * system.mass_times(&a_new) + &const_part) / (1.0 - ga.alpha_f);
            state.time = t1;
            state.x = &x_pred + h * h * ga.beta * &a_new;
            state.v = &v_pred + h * ga.gamma * &a_new;
            state.a = a_new;
            state.q = q;
            return Ok((eval, work));
        }
    }
    memory.clear();
    Err(StepFailure::NewtonFailed {
        time: t1,
        iterations: MAX_ITERATIONS,
        residual: last_norm / scale,
    })
}

/// The step failure of an iteration matrix whose memory could not be had.
fn out_of_memory(time: f64, e: OutOfMemory) -> StepFailure {
    StepFailure::OutOfMemory { time, bytes: e.bytes }
}

/// Broyden's good method in product form (Kelley 1995, alg. brsol): with the steps
/// s_0..s_n since the matrix B0 was formed and z = −B0⁻¹F on entry, z += s_{j+1}(s_j·z)/|s_j|²
/// (j < n), then z /= 1 − s_n·z/|s_n|² (z is then s_{n+1}). A near-zero denominator restarts
/// from the plain matrix (forgets the steps, keeps z).
fn broyden(steps: &mut Vec<DMatrix<f64>>, z: &mut DMatrix<f64>) {
    if steps.is_empty() {
        return;
    }
    let plain = z.clone();
    let n = steps.len();
    for j in 0..n - 1 {
        let c = steps[j].dot(z) / steps[j].norm_squared();
        *z += c * &steps[j + 1];
    }
    let last = &steps[n - 1];
    let denom = 1.0 - last.dot(z) / last.norm_squared();
    if denom.abs() > 1e-3 {
        *z /= denom;
    } else {
        steps.clear();
        *z = plain;
    }
}
