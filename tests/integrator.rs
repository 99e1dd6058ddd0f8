//! The time integrators on a one-degree-of-freedom linear oscillator m ẍ + c ẋ + k x = 0,
//! against its closed form x(t) = x0 cos ωt + (v0/ω) sin ωt (ω² = k/m, c = 0) and the
//! closed-form properties of the two schemes:
//! - order: both are second-order accurate (the error falls by 4 when h halves);
//! - generalized-α: the spectral radius of the amplification matrix tends to ρ∞ as ωh → ∞;
//!   ρ∞ = 1 keeps the energy, ρ∞ < 1 damps high frequencies and barely touches low ones;
//! - central difference: stable up to ωh = 2, with the discrete invariant
//!   ½ v² + ½ ω² (1 − (ωh)²/4) x² (velocity Verlet on a linear oscillator) kept exactly, so
//!   the energy error stays bounded and does not drift.
//!
//! And, on a particle on a nearly rigid rod (a nonlinear toy of the dilatation moments), that
//! a stiff low-rank part applied by the Woodbury identity gives the steps of the whole matrix.

use nalgebra::{DMatrix, Matrix3};
use tankslosh::config::{SimulationConfig, SolverParameters};
use tankslosh::integrator::{
    explicit, implicit, low_rank, Failure, IterationCoefficients, State, StepFailure, StepReport,
    System,
};
use tankslosh::linalg::{NewtonMatrix, OutOfMemory};

/// m ẍ = −k x − c ẋ; optionally a wall at x = `wall` beyond which Q is not finite.
struct Oscillator {
    m: f64,
    c: f64,
    k: f64,
    wall: f64,
    /// The iteration matrix's memory cannot be had.
    out_of_memory: bool,
}

impl Oscillator {
    fn new(m: f64, k: f64) -> Self {
        Oscillator { m, c: 0.0, k, wall: f64::INFINITY, out_of_memory: false }
    }
    fn omega(&self) -> f64 {
        (self.k / self.m).sqrt()
    }
    fn energy(&self, s: &State) -> f64 {
        0.5 * self.m * s.v[0] * s.v[0] + 0.5 * self.k * s.x[0] * s.x[0]
    }
    /// The state (x0, v0) at t = 0 with its acceleration and force.
    fn start(&mut self, x0: f64, v0: f64) -> State {
        let (x, v) = (scalar(x0), scalar(v0));
        let q = self.forces(&x, &v, &());
        State { time: 0.0, a: self.accelerations(&q), x, v, q }
    }
}

fn scalar(value: f64) -> DMatrix<f64> {
    DMatrix::from_element(1, 1, value)
}

impl System for Oscillator {
    type Drive = ();
    type Evaluation = DMatrix<f64>;

    fn drive_at(&self, _t: f64) {}
    fn forces(&mut self, x: &DMatrix<f64>, v: &DMatrix<f64>, _: &()) -> DMatrix<f64> {
        let q = -self.k * x[0] - self.c * v[0];
        scalar(if x[0] > self.wall { f64::NAN } else { q })
    }
    fn mass_times(&self, a: &DMatrix<f64>) -> DMatrix<f64> {
        self.m * a
    }
    fn accelerations(&mut self, q: &DMatrix<f64>) -> DMatrix<f64> {
        q / self.m
    }
    fn iteration_matrix(
        &mut self,
        _x: &DMatrix<f64>,
        _v: &DMatrix<f64>,
        _: &(),
        c: &IterationCoefficients,
    ) -> Result<NewtonMatrix, OutOfMemory> {
        if self.out_of_memory {
            return Err(OutOfMemory { bytes: 8 });
        }
        Ok(scalar(c.mass * self.m + c.stiffness * self.k + c.damping * self.c).into())
    }
    /// The force of a unit displacement (or unit acceleration, if larger).
    fn residual_scale(&self) -> f64 {
        self.k.max(self.m)
    }
}

/// Solver settings for steps of h (Newton converged to round-off, no safety on the
/// explicit stable step).
fn solver(h: f64, rho_infinity: f64) -> SolverParameters {
    SolverParameters {
        max_step: h,
        rho_infinity,
        newton_tolerance: 1e-12,
        explicit_safety: 1.0,
        ..SimulationConfig::default().solver
    }
}

#[derive(Clone, Copy, Debug)]
enum Scheme {
    GeneralizedAlpha(f64),
    CentralDifference,
}

/// An oscillator, its state and one scheme with its memory.
struct Run {
    osc: Oscillator,
    state: State,
    scheme: Scheme,
    solver: SolverParameters,
    implicit: implicit::Memory<()>,
    explicit: explicit::Memory,
}

impl Run {
    fn new(mut osc: Oscillator, scheme: Scheme, h: f64, x0: f64, v0: f64) -> Self {
        let state = osc.start(x0, v0);
        let rho = match scheme {
            Scheme::GeneralizedAlpha(rho) => rho,
            Scheme::CentralDifference => 1.0,
        };
        let (implicit, explicit) = (implicit::Memory::default(), explicit::Memory::default());
        Run { osc, state, scheme, solver: solver(h, rho), implicit, explicit }
    }

    fn advance(&mut self, t_end: f64) -> Result<StepReport, Failure> {
        let (osc, state, solver) = (&mut self.osc, &mut self.state, &self.solver);
        let result = match self.scheme {
            Scheme::GeneralizedAlpha(_) => {
                implicit::advance(osc, state, &mut self.implicit, solver, t_end)
            }
            Scheme::CentralDifference => {
                explicit::advance(osc, state, &mut self.explicit, solver, t_end)
            }
        };
        result.map(|(report, _)| report)
    }

    /// The energy after each of `steps` steps of h.
    fn energies(&mut self, h: f64, steps: usize) -> Vec<f64> {
        (1..=steps)
            .map(|i| {
                self.advance(i as f64 * h).expect("step");
                self.osc.energy(&self.state)
            })
            .collect()
    }
}

/// Error in (x, v/ω) at t_end = 2 periods of ω = 2π after n equal steps, from x0 = 1.
fn global_error(scheme: Scheme, n: usize) -> f64 {
    let t_end = 2.0;
    let osc = Oscillator::new(1.0, (2.0 * std::f64::consts::PI).powi(2));
    let mut run = Run::new(osc, scheme, t_end / n as f64, 1.0, 0.0);
    let report = run.advance(t_end).expect("advance");
    assert_eq!(report.steps, n as u64);
    let w = run.osc.omega();
    let (x, v) = ((w * t_end).cos(), -w * (w * t_end).sin());
    (run.state.x[0] - x).hypot((run.state.v[0] - v) / w)
}

/// Error ratios e(h)/e(h/2) at ωh = 0.126, 0.063 (and 0.031): 4 for a second-order scheme.
fn assert_second_order(scheme: Scheme) {
    let errors: Vec<f64> = [100, 200, 400].iter().map(|&n| global_error(scheme, n)).collect();
    eprintln!(
        "{scheme:?}: errors {errors:?}, ratios {} {}",
        errors[0] / errors[1],
        errors[1] / errors[2]
    );
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((3.8..4.2).contains(&ratio), "{scheme:?}: errors {errors:?}, ratio {ratio}");
    }
}

#[test]
fn generalized_alpha_is_second_order_for_every_rho_infinity() {
    for rho in [0.0, 0.5, 0.8, 1.0] {
        assert_second_order(Scheme::GeneralizedAlpha(rho));
    }
}

#[test]
fn central_difference_is_second_order() {
    assert_second_order(Scheme::CentralDifference);
}

/// The amplification matrix of one generalized-α step at ωh: the images of the unit
/// states (x, h v, h² a) (each with its Qₙ = −k x).
fn amplification_matrix(rho: f64, omega_h: f64) -> Matrix3<f64> {
    let h = 1.0;
    let mut a = Matrix3::zeros();
    for j in 0..3 {
        let osc = Oscillator::new(1.0, (omega_h / h).powi(2));
        let mut run = Run::new(osc, Scheme::GeneralizedAlpha(rho), h, 0.0, 0.0);
        let unit = [1.0, 1.0 / h, 1.0 / (h * h)];
        let s = &mut run.state;
        match j {
            0 => s.x[0] = unit[0],
            1 => s.v[0] = unit[1],
            _ => s.a[0] = unit[2],
        }
        s.q[0] = -run.osc.k * s.x[0];
        run.advance(h).expect("step");
        let s = &run.state;
        a[(0, j)] = s.x[0];
        a[(1, j)] = s.v[0] * h;
        a[(2, j)] = s.a[0] * h * h;
    }
    a
}

fn spectral_radius(a: &Matrix3<f64>) -> f64 {
    a.complex_eigenvalues().iter().map(|l| l.norm()).fold(0.0, f64::max)
}

/// ρ(A) → ρ∞ as ωh → ∞ (here ωh = 10⁶; the three roots meet at −ρ∞, so at finite ωh they
/// are off by about (ωh)^(−2/3)), and ρ(A) ≤ 1 below: the scheme's defining property, which
/// holds only with β = ¼(1 − α_m + α_f)² and γ = ½ − α_m + α_f.
#[test]
fn generalized_alpha_spectral_radius_at_high_frequency_is_rho_infinity() {
    for rho in [0.0, 0.3, 0.5, 0.8, 1.0] {
        let measured = spectral_radius(&amplification_matrix(rho, 1e6));
        eprintln!("ρ∞ = {rho}: ρ(A) at ωh = 1e6 is {measured}");
        assert!((measured - rho).abs() < 1e-3, "ρ∞ = {rho}: ρ(A) at ωh = 1e6 is {measured}");
        for omega_h in [0.1, 1.0, 10.0] {
            let r = spectral_radius(&amplification_matrix(rho, omega_h));
            assert!(r <= 1.0 + 1e-9, "ρ∞ = {rho}, ωh = {omega_h}: ρ(A) = {r} > 1");
        }
    }
}

/// ρ∞ = 1: no numerical damping at any ωh (energy kept to 1e-9 over 2000 steps).
#[test]
fn generalized_alpha_with_rho_infinity_one_keeps_the_energy() {
    for omega_h in [0.05, 0.5, 5.0, 500.0] {
        let osc = Oscillator::new(2.0, 2.0 * omega_h * omega_h);
        let mut run = Run::new(osc, Scheme::GeneralizedAlpha(1.0), 1.0, 1.0, 0.3);
        let e0 = run.osc.energy(&run.state);
        let energies = run.energies(1.0, 2000);
        let worst = energies.iter().map(|e| (e / e0 - 1.0).abs()).fold(0.0, f64::max);
        eprintln!("ρ∞ = 1, ωh = {omega_h}: largest energy error {worst:e}");
        assert!(worst < 1e-9, "ωh = {omega_h}: energy error {worst:e}");
    }
}

/// ρ∞ = 0.8: low frequencies keep their energy (ωh = 0.1: < 1e-4 lost in ten periods, the
/// O((ωh)³) damping), high ones lose it (ωh = 100: below 1e-6 of it after 100 steps).
#[test]
fn generalized_alpha_damps_high_frequencies_and_keeps_low_ones() {
    let energy_left = |omega_h: f64, steps: usize| {
        let osc = Oscillator::new(1.0, omega_h * omega_h);
        let mut run = Run::new(osc, Scheme::GeneralizedAlpha(0.8), 1.0, 1.0, 0.0);
        let e0 = run.osc.energy(&run.state);
        run.energies(1.0, steps).last().unwrap() / e0
    };
    let periods = 10.0;
    let low = energy_left(0.1, (periods * 2.0 * std::f64::consts::PI / 0.1) as usize);
    assert!(low < 1.0 && low > 1.0 - 1e-4, "ωh = 0.1: energy ratio {low} after 10 periods");
    let high = energy_left(100.0, 100);
    eprintln!("ρ∞ = 0.8: energy left {low} after 10 periods at ωh = 0.1, {high:e} after 100 steps at ωh = 100");
    assert!(high < 1e-6, "ωh = 100: energy ratio {high} after 100 steps");
}

/// Velocity Verlet keeps ½ v² + ½ ω² (1 − (ωh)²/4) x² exactly, so the energy error does not
/// drift and stays within (ωh)²/4 of the energy at a turning point (start at v = 0: then it
/// reaches that bound where x passes 0; 10⁴ steps).
#[test]
fn central_difference_energy_error_is_bounded_without_drift() {
    for omega_h in [0.1, 0.5, 1.5] {
        let osc = Oscillator::new(1.0, omega_h * omega_h);
        let mut run = Run::new(osc, Scheme::CentralDifference, 1.0, 1.0, 0.0);
        let w2 = omega_h * omega_h;
        let invariant =
            |s: &State| 0.5 * s.v[0] * s.v[0] + 0.5 * w2 * (1.0 - w2 / 4.0) * s.x[0] * s.x[0];
        let (e0, i0) = (run.osc.energy(&run.state), invariant(&run.state));
        let bound = w2 / 4.0;
        let mut worst_energy: f64 = 0.0;
        for i in 1..=10_000 {
            run.advance(i as f64).expect("step");
            let drift = invariant(&run.state) / i0 - 1.0;
            assert!(drift.abs() < 1e-11, "ωh = {omega_h}, step {i}: invariant drifts {drift:e}");
            worst_energy = worst_energy.max((run.osc.energy(&run.state) / e0 - 1.0).abs());
        }
        assert!(
            worst_energy <= bound * (1.0 + 1e-9),
            "ωh = {omega_h}: energy error {worst_energy}"
        );
        assert!(worst_energy > 0.99 * bound, "ωh = {omega_h}: {worst_energy} (bound {bound})");
    }
}

/// The stability limit of the central difference is ωh = 2: just below it the energy stays
/// bounded, just above it grows without bound (steps of 1 s forced on the integrator: its
/// stable-step estimate set to 1 s and kept fresh).
fn central_difference_energy_growth(omega_h: f64) -> f64 {
    let osc = Oscillator::new(1.0, omega_h * omega_h);
    let mut run = Run::new(osc, Scheme::CentralDifference, 1.0, 1.0, 0.0);
    let e0 = run.osc.energy(&run.state);
    let mut worst: f64 = 0.0;
    for i in 1..=400 {
        run.explicit =
            explicit::Memory { stable_step: 1.0, estimated_at: run.state.time, stiffening: 1.0 };
        run.advance(i as f64).expect("step");
        worst = worst.max(run.osc.energy(&run.state) / e0);
    }
    worst
}

#[test]
fn central_difference_is_stable_up_to_omega_h_two() {
    let below = central_difference_energy_growth(1.99);
    assert!(below < 200.0, "ωh = 1.99: energy grew by {below}");
    let above = central_difference_energy_growth(2.01);
    assert!(above > 1e6, "ωh = 2.01: energy grew only by {above}");
}

/// The power-iteration estimate of the stable step is the closed form (2/ω)(√(1 + ζ²) − ζ),
/// and `advance` steps with it times the safety factor.
#[test]
fn central_difference_stable_step_is_the_closed_form() {
    for zeta in [0.0, 0.05, 0.5] {
        let mut osc = Oscillator::new(3.0, 300.0);
        let omega = osc.omega();
        osc.c = 2.0 * zeta * omega * osc.m;
        let state = osc.start(0.1, 0.2);
        let h = explicit::stable_step(&mut osc, &state.x, &state.v, &());
        let exact = 2.0 / omega * ((1.0 + zeta * zeta).sqrt() - zeta);
        assert!((h / exact - 1.0).abs() < 1e-6, "ζ = {zeta}: {h} against {exact}");
    }
    let mut run = Run::new(Oscillator::new(1.0, 100.0), Scheme::CentralDifference, 1.0, 1.0, 0.0);
    run.solver.explicit_safety = 0.5;
    let report = run.advance(1.0).expect("advance");
    // h = 0.5 · 2/ω = 0.1: ten steps
    assert_eq!(report.steps, 10);
    assert!((report.last_step - 0.1).abs() < 1e-9, "step {}", report.last_step);
}

/// A step that fails is retried with half the step for the rest of the span, down to 1/256
/// of it; then the advance fails with the reason and the work done (Q is not finite beyond a
/// wall at x = 0.52, which the oscillator moving at 1 m/s from x = 0 reaches near 0.52 s).
#[test]
fn generalized_alpha_halves_the_step_down_to_its_limit_then_fails() {
    let mut osc = Oscillator::new(1.0, 1e-6);
    osc.wall = 0.52;
    let mut run = Run::new(osc, Scheme::GeneralizedAlpha(0.8), 0.1, 0.0, 1.0);
    let Err(failure) = run.advance(1.0) else { panic!("the wall was passed") };
    assert!(matches!(failure.reason, StepFailure::NonFinite { .. }), "{failure:?}");
    let h_min = 0.1 / 256.0;
    let last = failure.report.last_step;
    assert!(last >= h_min * (1.0 - 1e-9) && 0.5 * last < h_min, "{failure:?}");
    assert!((7..=8).contains(&failure.report.halvings), "{failure:?}");
    // the accepted steps reached the wall to within the smallest step
    let x = run.state.x[0];
    assert!(x <= 0.52 && x > 0.52 - 2.0 * h_min, "stopped at x = {x}");
    assert!(failure.report.steps > 5, "{failure:?}");
}

/// An iteration matrix whose memory cannot be had ends the advance at once, with the state of
/// the last accepted step: a shorter step would need as much memory.
#[test]
fn generalized_alpha_stops_at_once_when_the_iteration_matrix_cannot_be_allocated() {
    let mut run = Run::new(Oscillator::new(1.0, 4.0), Scheme::GeneralizedAlpha(0.8), 0.1, 1.0, 0.0);
    run.advance(0.3).expect("steps");
    let before = run.state.x.clone();
    run.osc.out_of_memory = true;
    run.implicit = implicit::Memory::default();
    let Err(failure) = run.advance(0.6) else { panic!("stepped without an iteration matrix") };
    let StepFailure::OutOfMemory { time, bytes } = failure.reason else { panic!("{failure:?}") };
    assert!((time - 0.4).abs() < 1e-12 && bytes == 8, "{failure:?}");
    assert_eq!((failure.report.halvings, failure.report.steps), (0, 0), "{failure:?}");
    assert_eq!(run.state.x, before);
}

/// A particle in the plane on a nearly rigid rod to the origin: the energy ½κ m(x)² of the
/// rod's strain m(x) = (|x|² − L²)/(2L) (gradient g = x/L) under gravity. The rod's stiffness
/// κ g gᵀ turns with the particle, which the implicit integrator either takes into its
/// iteration matrix (`low_rank` false) or gets from [`System::low_rank_part`] at every step.
struct StiffPendulum {
    kappa: f64,
    length: f64,
    low_rank: bool,
}

impl StiffPendulum {
    fn strain(&self, x: &DMatrix<f64>) -> f64 {
        (x.norm_squared() - self.length * self.length) / (2.0 * self.length)
    }
    fn start(&mut self) -> State {
        // horizontal, at rest, the rod at its static strain (none: gravity is across it)
        let x = DMatrix::from_column_slice(2, 1, &[self.length, 0.0]);
        let v = DMatrix::zeros(2, 1);
        let q = self.forces(&x, &v, &());
        State { time: 0.0, a: q.clone(), x, v, q }
    }
}

impl System for StiffPendulum {
    type Drive = ();
    type Evaluation = DMatrix<f64>;

    fn drive_at(&self, _t: f64) {}
    fn forces(&mut self, x: &DMatrix<f64>, _v: &DMatrix<f64>, _: &()) -> DMatrix<f64> {
        let mut q = -(self.kappa * self.strain(x) / self.length) * x;
        q[1] -= 9.81;
        q
    }
    fn mass_times(&self, a: &DMatrix<f64>) -> DMatrix<f64> {
        a.clone()
    }
    fn accelerations(&mut self, q: &DMatrix<f64>) -> DMatrix<f64> {
        q.clone()
    }
    /// c_M I + c_K κ (m/L I + g gᵀ), the rank-one g gᵀ left out with `low_rank`.
    fn iteration_matrix(
        &mut self,
        x: &DMatrix<f64>,
        _v: &DMatrix<f64>,
        _: &(),
        c: &IterationCoefficients,
    ) -> Result<NewtonMatrix, OutOfMemory> {
        let g = x / self.length;
        let geometric = self.kappa * self.strain(x) / self.length;
        let mut a = DMatrix::identity(2, 2) * (c.mass + c.stiffness * geometric);
        if !self.low_rank {
            a += c.stiffness * self.kappa * &g * g.transpose();
        }
        Ok(a.into())
    }
    fn low_rank_part(
        &mut self,
        x: &DMatrix<f64>,
        c: &IterationCoefficients,
    ) -> Option<low_rank::LowRankPart> {
        self.low_rank.then(|| low_rank::LowRankPart {
            directions: x / self.length,
            weights: vec![c.stiffness * self.kappa],
        })
    }
    fn residual_scale(&self) -> f64 {
        9.81
    }
}

/// One second of the pendulum's swing from `state` in 100 communication steps of 10 ms: the
/// end state and the work of all of them.
fn swing(
    pendulum: &mut StiffPendulum,
    mut state: State,
    solver: &SolverParameters,
) -> (State, StepReport) {
    let mut memory = implicit::Memory::default();
    let mut report = StepReport::default();
    for k in 1..=100 {
        let (r, _) = implicit::advance(pendulum, &mut state, &mut memory, solver, k as f64 * 0.01)
            .expect("steps");
        report.steps += r.steps;
        report.factorizations += r.factorizations;
        report.newton_iterations += r.newton_iterations;
    }
    (state, report)
}

/// The stiff part taken fresh at every step by the Woodbury identity gives the steps of the
/// whole iteration matrix (to Newton's tolerance) with fewer factorizations: the rod (2500
/// times the mass term at h = 10 ms) turns by up to 0.1 rad a step, so a reused whole matrix
/// stops contracting after a step or two and is formed again.
#[test]
fn a_stiff_part_applied_by_woodbury_gives_the_whole_matrix_steps_with_fewer_factorizations() {
    let solver = SolverParameters { newton_tolerance: 1e-8, ..solver(0.01, 0.8) };
    let run = |low_rank: bool| {
        let mut pendulum = StiffPendulum { kappa: 1e8, length: 1.0, low_rank };
        let start = pendulum.start();
        swing(&mut pendulum, start, &solver)
    };
    let (whole, whole_work) = run(false);
    let (woodbury, woodbury_work) = run(true);
    let difference = (&whole.x - &woodbury.x).norm();
    // each step solves to |R| ≤ 1e-8 m g, which leaves 1e-9 m differences a step
    assert!(difference < 1e-6, "positions differ by {difference:e}");
    // the pendulum swung (it fell through more than a radian) and the rod held
    let angle = whole.x[1].atan2(whole.x[0]);
    assert!(angle < -1.0, "angle {angle}");
    assert!((whole.x.norm() - 1.0).abs() < 1e-6, "rod length {}", whole.x.norm());
    // one step of h each (no halving), one matrix for the whole run, and fewer iterations
    // (measured: 1 factorization and 384 iterations against 99 and 803 with a halving)
    assert_eq!(woodbury_work.steps, 100, "{woodbury_work:?}");
    assert!(
        woodbury_work.factorizations * 20 < whole_work.factorizations
            && woodbury_work.newton_iterations < whole_work.newton_iterations,
        "{woodbury_work:?} against {whole_work:?}"
    );
}

/// With single precision off, the implicit steps are a smooth function of their inputs even
/// at Newton's loose default tolerance (the same iteration counts in both runs): a start
/// perturbed by ε = 1e-10 moves the end of a stiff pendulum's swing (κ = 1e5: the rod 25 times
/// the mass term at h = 10 ms) by a hundredth of what ε = 1e-8 does, to 1e-3 (measured:
/// 1.0001, with and without secant updates). A single-precision solve rounds each correction
/// to 24 bits, a rounding that a perturbation of 1e-10 flips here and there: what comes out is
/// no longer proportional (measured: 76 and 86 times too much).
#[test]
fn double_precision_newton_steps_are_smooth_in_their_inputs() {
    let end = |solver: &SolverParameters, eps: f64| {
        let mut pendulum = StiffPendulum { kappa: 1e5, length: 1.0, low_rank: true };
        let mut start = pendulum.start();
        start.x[0] += eps;
        start.v[1] += eps;
        let (end, work) = swing(&mut pendulum, start, solver);
        (end.x, work.newton_iterations)
    };
    // d(1e-10) / d(1e-8) · 100: 1 for a smooth map
    let proportionality = |solver: &SolverParameters| {
        let (x0, n0) = end(solver, 0.0);
        let (small, n_small) = end(solver, 1e-10);
        let (large, n_large) = end(solver, 1e-8);
        assert!(n0 == n_small && n0 == n_large, "iteration counts {n0} {n_small} {n_large}");
        100.0 * (small - &x0).norm() / (large - &x0).norm()
    };
    let loose = SolverParameters { newton_tolerance: 3e-5, ..solver(0.01, 0.8) };
    for secant_updates in [false, true] {
        let double = SolverParameters { single_precision: false, secant_updates, ..loose.clone() };
        let single = SolverParameters { single_precision: true, ..double.clone() };
        let (d, s) = (proportionality(&double), proportionality(&single));
        assert!((d - 1.0).abs() < 1e-3, "double precision, secant updates {secant_updates}: {d}");
        assert!((s - 1.0).abs() > 1.0, "single precision, secant updates {secant_updates}: {s}");
    }
}

/// A step accepted when the observed contraction predicts its corrected iterate within the
/// tolerance, unevaluated (`solver.predictedConvergence`), follows the stiff pendulum's swing
/// as the evaluated steps do, to the Newton error, with fewer iterations (measured: 275
/// against 384).
#[test]
fn predicted_convergence_takes_fewer_iterations_to_the_same_swing() {
    let run = |predicted_convergence: bool| {
        let solver =
            SolverParameters { newton_tolerance: 1e-8, predicted_convergence, ..solver(0.01, 0.8) };
        let mut pendulum = StiffPendulum { kappa: 1e8, length: 1.0, low_rank: true };
        let start = pendulum.start();
        let (end, work) = swing(&mut pendulum, start, &solver);
        (end, work.newton_iterations)
    };
    let (evaluated, n_evaluated) = run(false);
    let (predicted, n_predicted) = run(true);
    let difference = (&evaluated.x - &predicted.x).norm();
    assert!(difference < 1e-6, "positions differ by {difference:e}");
    assert!(
        n_predicted < n_evaluated,
        "{n_predicted} iterations with the prediction against {n_evaluated}"
    );
}
