//! Hydrostatic equilibrium Q(X, 0) = 0 of the liquid in the tank at rest.
//!
//! The fluid has no shear stiffness, so K is singular along the volume-preserving
//! ("vortical") modes, and the contact stiffness 1.5 K δ^{1/2} vanishes at first touch.
//! Pseudo-transient continuation regularizes both: each iteration solves
//! (K + M/τ²) ΔX = Q(X) — an implicit-Euler step of pseudo-time τ with the velocity reset to
//! zero. Q = −∇E for the potential energy E (gravity, penalty, shear stabilization, contact).
//! Two solves, the second only where the first does not converge:
//!
//! 1. `continuation`, from the given geometry: the step is taken if the residual or the
//!    energy falls (a short pseudo-time step always lowers E, while |Q| may rise on the way
//!    down an ill-conditioned valley), then τ lengthens (×2; pure Newton as τ → ∞), else τ
//!    shortens (÷4) and the step is retried. Where K + M/τ² is indefinite (the pressure's
//!    geometric stiffness) its LU gives the step. Fast where the start is close; but LU steps
//!    of metres along the soft modes can keep it from converging (a 14 m tank with 1.2 m heads
//!    at 95 % fill, k = 1e8 and 3e8).
//! 2. `definite_descent`, from the closed-form state of a penalty liquid at rest
//!    ([`hydrostatic_start`]; the given geometry where that has the lower energy): the
//!    pressure is hydrostatic, p = ρ g d at depth d, and the penalty law p = k (1 − J) gives
//!    J = 1 − ρ g d / k; a vertical stretch with that J, anchored at the liquid's lowest
//!    point, compresses each node column, and the whole liquid sinks by the contact's static
//!    penetration at the bottom, δ = (ρ g d_max / K)^{2/3} (p = K δ^{3/2}). K + M/τ² is made
//!    positive definite by halving τ until its Cholesky factorization succeeds (a shifted
//!    Cholesky), so that ΔX descends: E falls at the rate Qᵀ ΔX > 0 along it. The full step is
//!    taken if the residual or the energy falls; else a line search on the energy along ΔX
//!    (`energy_line_search`: the minimum of the parabola through E(0), E′(0) and the last
//!    trial, safeguarded, down to a step of 1/64) takes the first step length that lowers E
//!    by Armijo's sufficient decrease. After a full step τ grows (×4), after a shortened one it
//!    stays, and when nothing lowers E it shrinks (÷4).
//!
//! Both stop at |Q| ≤ tol · m g, or, when no step improves any more (round-off), at
//! |Q| ≤ 100 tol · m g. The Newton matrix is the model's ([`Model::newton_matrix`]): band
//! storage on larger meshes, factorized by the band Cholesky, or the band LU.

use crate::element::iteration::IterationTerms;
use crate::linalg::{Factorization, NewtonMatrix, OutOfMemory};
use crate::model::{column3, set_column3, ForceEvaluation, Model};
use crate::tank::motion::TankKinematics;
use nalgebra::{DMatrix, Vector3};

/// Outcome of the static solve.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticSolve {
    pub iterations: usize,
    /// |Q| / (m g) at the end.
    pub residual: f64,
    pub converged: bool,
}

/// Iterations of the continuation before the definite descent takes over.
pub const CONTINUATION_ITERATIONS: usize = 300;
/// Iterations before the definite descent gives up. A liquid mesh that starts far inside a wall (the
/// heads at fills near full) must flow into the tank, along its soft vortical modes, in a few
/// hundred iterations.
pub const MAX_ITERATIONS: usize = 1000;
/// The first pseudo-time step τ \[s\]: M/τ² then dominates the soft part of K (vortical modes,
/// contact at first touch) and weighs about as much as the penalty stiffness k/(ρ L²) of
/// the default mesh.
const FIRST_TAU: f64 = 0.05;
/// The largest τ \[s\]: M/τ² is then ~10⁻⁸ of the mass-normalized stiffness.
const LARGEST_TAU: f64 = 1e4;
/// Iterations without halving the best residual after which a residual within 100× the
/// tolerance is taken as the round-off floor (see [`hydrostatic_equilibrium`]).
const STALL_ITERATIONS: usize = 20;
/// Halvings of τ within one iteration before it gives up on a definite K + M/τ².
const MAX_SHIFTS: usize = 12;
/// Armijo's sufficient-decrease factor of the line search.
const ARMIJO: f64 = 1e-4;
/// The shortest step length of the line search.
const MIN_STEP: f64 = 1.0 / 64.0;

/// The potential energy E whose gradient is −Q at rest: gravity −m g·c (c the centroid),
/// the stored energy of penalty and shear stabilization, the contact energy \[J\].
fn energy(model: &Model, x: &DMatrix<f64>, eval: &ForceEvaluation) -> f64 {
    -model.gravity.dot(&model.centroid(x)) * model.total_mass
        + eval.penalty_energy
        + eval.contact_energy
}

/// A state with its forces and energy.
struct Point {
    x: DMatrix<f64>,
    q: DMatrix<f64>,
    residual: f64,
    energy: f64,
}

impl Point {
    fn at(model: &Model, x: DMatrix<f64>, tank: &TankKinematics, zero: &DMatrix<f64>) -> Self {
        let scale = model.total_mass * model.gravity.norm().max(1e-12);
        let eval = model.forces(&x, zero, tank);
        let energy = energy(model, &x, &eval);
        let residual = eval.total.norm() / scale;
        Point { x, q: eval.total, residual, energy }
    }

    /// Whether this trial state is a step forward from `now`: finite, and a lower residual or
    /// a lower energy (module doc).
    fn improves_on(&self, now: &Point) -> bool {
        let lower_energy = self.energy < now.energy - 1e-14 * now.energy.abs();
        self.residual.is_finite() && (self.residual < now.residual || lower_energy)
    }

    /// The end of a solve that stalled below the round-off floor of the assembled force (no
    /// step lowers |Q| or E any more): a residual within 100× the tolerance, a force
    /// imbalance of ~10⁻⁸ m g, is accepted. Moves the state to X.
    fn stalled(self, x: &mut DMatrix<f64>, iterations: usize, tolerance: f64) -> StaticSolve {
        let (residual, converged) = (self.residual, self.residual <= 100.0 * tolerance);
        *x = self.x;
        StaticSolve { iterations, residual, converged }
    }
}

/// Moves X to the hydrostatic equilibrium with the tank at rest at `tank` (module doc). A
/// model with dense Newton matrices (small meshes) takes the pseudo-transient continuation
/// from X, and where it does not converge the definite descent from the closed-form start;
/// the iterations are those of both. A model with band matrices takes the definite descent
/// only: the continuation's LU steps would be band LUs, unblocked and several times dearer
/// than the band Cholesky (docs/decisions.md). An error if a Newton matrix's memory cannot be
/// had.
pub fn hydrostatic_equilibrium(
    model: &Model,
    x: &mut DMatrix<f64>,
    tank: &TankKinematics,
    tolerance: f64,
) -> Result<StaticSolve, OutOfMemory> {
    let zero = DMatrix::zeros(3, model.scalar_dofs());
    if model.newton_layout.is_some() {
        return definite_descent(model, x, tank, &zero, tolerance);
    }
    let mut first = x.clone();
    let continued = continuation(model, &mut first, tank, &zero, tolerance)?;
    if continued.converged {
        *x = first;
        return Ok(continued);
    }
    let descended = definite_descent(model, x, tank, &zero, tolerance)?;
    if !descended.converged && continued.residual < descended.residual {
        *x = first;
    }
    Ok(StaticSolve {
        iterations: continued.iterations + descended.iterations,
        residual: descended.residual.min(continued.residual),
        converged: descended.converged,
    })
}

/// The frozen shear-stabilization stiffness at X (K at rest with and without it; see
/// [`continuation`]).
fn shear_stiffness(
    model: &Model,
    x: &DMatrix<f64>,
    zero: &DMatrix<f64>,
    tank: &TankKinematics,
) -> Result<NewtonMatrix, OutOfMemory> {
    let mut shear = model.newton_matrix(x, zero, tank, 0.0, 1.0, 0.0, IterationTerms::AT_REST)?;
    let penalty = model.newton_matrix(x, zero, tank, 0.0, 1.0, 0.0, IterationTerms::PENALTY)?;
    shear.add_scaled(-1.0, &penalty);
    Ok(shear)
}

/// The pseudo-transient continuation of the module doc, from X: (K + M/τ²) ΔX = Q with the
/// Cholesky factor where it is definite and the LU else, the full step taken when the
/// residual or the energy falls (τ ×2, from 0.01 s), else τ ÷4; at most
/// [`CONTINUATION_ITERATIONS`].
fn continuation(
    model: &Model,
    x: &mut DMatrix<f64>,
    tank: &TankKinematics,
    zero: &DMatrix<f64>,
    tolerance: f64,
) -> Result<StaticSolve, OutOfMemory> {
    let mut now = Point::at(model, x.clone(), tank, zero);
    let mut tau: f64 = 0.01;
    let mut iterations = 0;
    // The shear stabilization's stiffness, formed once at the starting state and reused while
    // every step is accepted: it only holds the soft vortical modes (G = 10 Pa against
    // k = 1e6 Pa) and the strains of the solve are ~1 %, so the Newton matrix stays as good
    // for less work per iteration. After the first rejected step it is re-formed at every
    // iteration. The residual is exact, so is the solution.
    let mut frozen_shear = Some(shear_stiffness(model, &now.x, zero, tank)?);
    while iterations < CONTINUATION_ITERATIONS {
        if now.residual <= tolerance {
            *x = now.x;
            return Ok(StaticSolve { iterations, residual: now.residual, converged: true });
        }
        iterations += 1;
        let k = static_matrix(model, &now.x, zero, tank, tau, frozen_shear.as_ref())?;
        let Some(factor) = Factorization::new(k, false) else {
            tau *= 0.25;
            frozen_shear = None;
            continue;
        };
        let mut delta = now.q.clone();
        factor.solve_in_place(delta.as_mut_slice());
        let trial = Point::at(model, &now.x + delta, tank, zero);
        if trial.improves_on(&now) {
            now = trial;
            tau = (tau * 2.0).min(LARGEST_TAU);
        } else {
            tau *= 0.25;
            frozen_shear = None;
            if tau < 1e-8 {
                break;
            }
        }
    }
    Ok(now.stalled(x, iterations, tolerance))
}

/// The definite descent of the module doc, from the closed-form start of X's geometry
/// ([`hydrostatic_start`]) or X itself, whichever has the lower energy; at most
/// [`MAX_ITERATIONS`].
fn definite_descent(
    model: &Model,
    x: &mut DMatrix<f64>,
    tank: &TankKinematics,
    zero: &DMatrix<f64>,
    tolerance: f64,
) -> Result<StaticSolve, OutOfMemory> {
    let mut start = x.clone();
    hydrostatic_start(model, &mut start);
    let rest = Point::at(model, x.clone(), tank, zero);
    let started = Point::at(model, start, tank, zero);
    // the closed form is a start only where it is better than the geometry given: lower in
    // the energy the iterations descend
    let mut now =
        if started.residual.is_finite() && started.energy < rest.energy { started } else { rest };
    let mut tau: f64 = FIRST_TAU;
    let mut iterations = 0;
    // the frozen shear stiffness as in `continuation`, kept while every full step is taken
    let mut frozen_shear = Some(shear_stiffness(model, &now.x, zero, tank)?);
    let (mut best, mut since_best) = (now.residual, 0);
    while iterations < MAX_ITERATIONS {
        if now.residual < 0.5 * best {
            (best, since_best) = (now.residual, 0);
        } else {
            since_best += 1;
        }
        if since_best >= STALL_ITERATIONS && now.residual <= 100.0 * tolerance {
            break;
        }
        if now.residual <= tolerance {
            *x = now.x;
            return Ok(StaticSolve { iterations, residual: now.residual, converged: true });
        }
        iterations += 1;
        let mut k = static_matrix(model, &now.x, zero, tank, tau, frozen_shear.as_ref())?;
        // shifted Cholesky: K + M/τ² must be positive definite for ΔX to descend; where
        // the pressure's geometric stiffness makes K indefinite, τ shortens until it is
        let mut factor = Factorization::definite(&k);
        let mut shifts = 0;
        while factor.is_none() && shifts < MAX_SHIFTS {
            let c_m = 1.0 / (tau * tau);
            tau *= 0.5;
            model.add_mass(&mut k, 1.0 / (tau * tau) - c_m);
            factor = Factorization::definite(&k);
            shifts += 1;
        }
        let Some(factor) = factor else {
            tau *= 0.25;
            frozen_shear = None;
            continue;
        };
        let mut delta = now.q.clone();
        factor.solve_in_place(delta.as_mut_slice());
        let full = Point::at(model, &now.x + &delta, tank, zero);
        if full.improves_on(&now) {
            now = full;
            tau = (tau * 4.0).min(LARGEST_TAU);
            continue;
        }
        frozen_shear = None;
        match energy_line_search(model, &now, &delta, full, tank, zero) {
            Some(shorter) => now = shorter,
            None => {
                tau *= 0.25;
                if tau < 1e-8 {
                    break;
                }
            }
        }
    }
    Ok(now.stalled(x, iterations, tolerance))
}

/// K + M/τ² at rest: the iteration matrix with the shear stabilization (exact there; its
/// shear part `frozen_shear` if given, see [`hydrostatic_equilibrium`]). The soft vortical
/// modes are held only by the shear stabilization, which the lean dynamic iteration matrix
/// leaves out (fine for dynamics, where M/(βh²) dominates, but singular here).
fn static_matrix(
    model: &Model,
    x: &DMatrix<f64>,
    zero: &DMatrix<f64>,
    tank: &TankKinematics,
    tau: f64,
    frozen_shear: Option<&NewtonMatrix>,
) -> Result<NewtonMatrix, OutOfMemory> {
    let c_m = 1.0 / (tau * tau);
    match frozen_shear {
        Some(shear) => {
            let mut k =
                model.newton_matrix(x, zero, tank, c_m, 1.0, 0.0, IterationTerms::PENALTY)?;
            k.add_scaled(1.0, shear);
            Ok(k)
        }
        None => model.newton_matrix(x, zero, tank, c_m, 1.0, 0.0, IterationTerms::AT_REST),
    }
}

/// The first step length α ∈ [[`MIN_STEP`], 1) along ΔX that lowers the energy by Armijo's
/// condition E(X + αΔX) ≤ E(X) − c α Qᵀ ΔX, if ΔX is a descent direction (Qᵀ ΔX > 0). Each
/// trial is the minimum of the parabola through E(X), its slope −Qᵀ ΔX and the last trial
/// E(X + α ΔX), kept within [α/10, α/2].
fn energy_line_search(
    model: &Model,
    now: &Point,
    delta: &DMatrix<f64>,
    full: Point,
    tank: &TankKinematics,
    zero: &DMatrix<f64>,
) -> Option<Point> {
    let slope = now.q.dot(delta);
    if !(slope > 0.0) {
        return None;
    }
    let (mut alpha, mut e_alpha) = (1.0, full.energy);
    while alpha > MIN_STEP {
        // E(α) ≈ E(0) − s α + c α², c from the trial: minimum at s / (2c)
        let curvature = (e_alpha - now.energy + slope * alpha) / (alpha * alpha);
        let guess = if curvature > 0.0 && e_alpha.is_finite() {
            slope / (2.0 * curvature)
        } else {
            0.5 * alpha
        };
        alpha = guess.clamp(0.1 * alpha, 0.5 * alpha).max(MIN_STEP);
        let trial = Point::at(model, &now.x + delta * alpha, tank, zero);
        if trial.residual.is_finite() && trial.energy <= now.energy - ARMIJO * alpha * slope {
            return Some(trial);
        }
        if alpha <= MIN_STEP {
            break;
        }
        e_alpha = trial.energy;
    }
    None
}

/// The closed-form start of the module doc, applied to X (the liquid placed in the tank at
/// rest, its free surface level): with u the upward unit vector, h = u·r the height and h_s,
/// h_b the free surface's and the lowest point's, each position moves down by
///
/// ```text
/// s(h) = δ + ∫_{h_b}^{h} (1 − J) dζ = δ + (ρ g / k) [h_s (h − h_b) − (h² − h_b²)/2],
/// ```
///
/// and each gradient r_m by the stretch's deformation gradient F = I − (1 − J(h)) u uᵀ:
/// r_m ← r_m − (1 − J(h)) (u·r_m) u (J(h) = 1 − ρ g (h_s − h)/k, so det F = J).
pub fn hydrostatic_start(model: &Model, x: &mut DMatrix<f64>) {
    let g = model.gravity.norm();
    if !(g > 0.0) {
        return;
    }
    let up: Vector3<f64> = -model.gravity / g;
    let rho = model.total_mass / model.reference_volume;
    let k = model.material.bulk_modulus;
    let heights: Vec<f64> = (0..x.ncols()).step_by(4).map(|a| up.dot(&column3(x, a))).collect();
    let h_s = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let h_b = heights.iter().copied().fold(f64::INFINITY, f64::min);
    let rate = rho * g / k;
    let sink = (rho * g * (h_s - h_b) / model.law.stiffness).powf(2.0 / 3.0);
    for (node, &h) in heights.iter().enumerate() {
        let shift = sink + rate * (h_s * (h - h_b) - 0.5 * (h * h - h_b * h_b));
        let a = 4 * node;
        set_column3(x, a, &(column3(x, a) - shift * up));
        let squeeze = rate * (h_s - h);
        for m in 1..4 {
            let r = column3(x, a + m);
            set_column3(x, a + m, &(r - squeeze * up.dot(&r) * up));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SimulationConfig;

    /// The paper's tank (12 m, flat ends) half full and 95 % full at every bulk modulus from
    /// the paper's penalty to water's: the solve converges, to a state at rest (|Q| within
    /// the tolerance) whose volume is the reference volume compressed by about the mean
    /// hydrostatic pressure over k.
    #[test]
    fn converges_in_the_paper_tank_at_every_bulk_modulus() {
        for fill in [1.4, 2.66] {
            for k in [1e6, 1e7, 3e7, 1e8, 3e8, 1e9, 2.2e9] {
                let mut config = SimulationConfig { fill_height: fill, ..Default::default() };
                config.liquid.bulk_modulus = k;
                let model = Model::new(&config).expect("model");
                let tank = TankKinematics::at_rest(&[0.0; 6]);
                let mut x = model.reference_state();
                let solve = hydrostatic_equilibrium(&model, &mut x, &tank, 1e-10).expect("memory");
                assert!(solve.converged, "fill {fill} k {k:e}: {solve:?}");
                let zero = DMatrix::zeros(3, model.scalar_dofs());
                let eval = model.forces(&x, &zero, &tank);
                let scale = model.total_mass * model.gravity.norm();
                assert!(eval.total.norm() / scale <= 1e-8, "fill {fill} k {k:e}");
                // mean pressure ~ ρ g h/2 (a flat-bottomed column; the circular section's
                // mean depth is less): the volume shrinks by less than ρ g h / k
                let shrink = 1.0 - eval.volume / model.reference_volume;
                let bound = 1000.0 * 9.81 * fill / k;
                assert!(shrink > 0.0 && shrink < bound, "fill {fill} k {k:e}: {shrink:e}");
            }
        }
    }

    /// The closed-form start compresses the liquid by J = 1 − ρ g d / k: its volume is the
    /// reference volume less ∫ ρ g d / k dV0, and the free surface stays level.
    #[test]
    fn the_hydrostatic_start_has_the_closed_form_compression() {
        let mut config = SimulationConfig::default();
        config.liquid.bulk_modulus = 1e6;
        let model = Model::new(&config).expect("model");
        let tank = TankKinematics::at_rest(&[0.0; 6]);
        let zero = DMatrix::zeros(3, model.scalar_dofs());
        let rest = model.reference_state();
        let mut x = rest.clone();
        hydrostatic_start(&model, &mut x);
        let before = model.forces(&rest, &zero, &tank).volume;
        let after = model.forces(&x, &zero, &tank).volume;
        // ∫ d dV0 = V (h_s − z_c): the centroid's depth
        let depth = model.mesh.free_surface - model.centroid(&rest).z;
        let rho_g = model.total_mass / model.reference_volume * model.gravity.norm();
        let expected = before * rho_g * depth / model.material.bulk_modulus;
        let got = before - after;
        assert!((got - expected).abs() <= 0.02 * expected, "{got:e} against {expected:e}");
        // the top nodes (w = 1) keep one height
        let nz = model.mesh.counts[2];
        let heights: Vec<f64> = (0..model.mesh.node_count())
            .filter(|k| k % (nz + 1) == nz)
            .map(|k| x[(2, 4 * k)])
            .collect();
        let spread = heights.iter().fold(0.0f64, |m, h| m.max((h - heights[0]).abs()));
        assert!(spread < 1e-12, "free surface spread {spread:e}");
    }
}
