//! How far the contact part of the kept Newton matrix is from the current one: at every
//! communication step of the lateral paper scene, each contact sample's weight in the
//! iteration matrix, w = c_K |∂f/∂r| + c_C |∂f/∂ṙ| (Frobenius norms of its world tangents,
//! c_K = (1 − α_f) β h², c_C = (1 − α_f) γ h), at the state the kept matrix was formed at
//! (the saved Jacobian anchor) and at the step's start; printed: how many samples' weights
//! differ by more than a fraction of the larger (the rank a low-rank update of the contact
//! part would need), and whether the advance formed a new matrix.
//!
//! `cargo run --release --example contact_rank -- [FRACTION]` (default 0.3), with the
//! overrides of `common/overrides.rs` from the environment (TS_KD, TS_HC for the vehicle-band
//! option).

#[path = "common/overrides.rs"]
mod overrides;

use nalgebra::{DMatrix, Matrix3, SVector, Vector3};
use tankslosh::integrator::implicit::GeneralizedAlpha;
use tankslosh::model::Model;
use tankslosh::tank::contact::WallFrame;
use tankslosh::tank::motion::TankKinematics;
use tankslosh::*;

/// Each sample's iteration-matrix weight at (x, v) with the tank at `tank`.
fn weights(
    model: &Model,
    x: &DMatrix<f64>,
    v: &DMatrix<f64>,
    tank: &TankKinematics,
    ck: f64,
    cc: f64,
) -> Vec<f64> {
    let frame = WallFrame::new(tank);
    let (mut walls, mut contacts) = (Vec::new(), Vec::new());
    let mut out = Vec::with_capacity(model.samples.len());
    for (e, range) in model.element_samples.iter().enumerate() {
        let (ex, ev) = (model.gather(e, x), model.gather(e, v));
        for s in &model.samples[range.clone()] {
            let shape = SVector::<f64, 32>::from_column_slice(&s.shape);
            let (r, rdot): (Vector3<f64>, Vector3<f64>) = (ex * shape, ev * shape);
            model.law.point_contacts(
                &model.shape,
                &frame,
                s.area,
                &r,
                || rdot,
                true,
                &mut walls,
                &mut contacts,
            );
            out.push(
                contacts.iter().map(|c| ck * c.stiffness.norm() + cc * c.damping.norm()).sum(),
            );
        }
    }
    out
}

fn main() {
    let fraction: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(0.3);
    let config = overrides::config_from_env();
    let (h, rho) = (config.solver.max_step, config.solver.rho_infinity);
    let ga = GeneralizedAlpha::new(rho);
    let c = ga.iteration_coefficients(h);
    let (amp, w) = (0.1, std::f64::consts::TAU * 0.5);
    let mut initial = TankInput {
        velocity: Some([0.0, amp * w, 0.0]),
        angular_velocity: Some([0.0; 3]),
        ..Default::default()
    };
    initial.position[1] = 0.0;
    let mut sim = Simulation::new(config, 0.0, &initial).unwrap();
    let n_dofs = sim.model().scalar_dofs();
    let (mut changed_sum, mut steps, mut refreshes, mut largest) = (0usize, 0usize, 0u64, 0usize);
    // changed samples before the advances that formed a matrix, and before the others
    let (mut before_refresh, mut before_kept) = (Vec::new(), Vec::new());
    let mut changed_now = None;
    let mut touching_sum = 0usize;
    let mut last_factorizations = sim.state().integrator.factorizations;
    for k in 0..400 {
        let t = k as f64 * 0.01;
        let state = sim.state();
        if let Some(anchor) = &state.integrator.jacobian_anchor {
            let model = sim.model();
            let tank_now = sim.tank();
            let (x, v) = sim.coordinates();
            let ax = DMatrix::from_column_slice(3, n_dofs, &anchor.x);
            let av = DMatrix::from_column_slice(3, n_dofs, &anchor.v);
            let tk = &anchor.tank;
            let at = TankKinematics {
                position: Vector3::new(tk[0], tk[1], tk[2]),
                velocity: Vector3::new(tk[3], tk[4], tk[5]),
                rotation: Matrix3::from_column_slice(&tk[6..15]),
                angular_velocity: Vector3::new(tk[15], tk[16], tk[17]),
            };
            let w_anchor = weights(model, &ax, &av, &at, c.stiffness, c.damping);
            let w_now = weights(model, x, v, &tank_now, c.stiffness, c.damping);
            let changed = w_anchor
                .iter()
                .zip(&w_now)
                .filter(|(a, b)| (*a - *b).abs() > fraction * a.max(**b))
                .count();
            touching_sum += w_now.iter().filter(|w| **w > 0.0).count();
            changed_sum += changed;
            changed_now = Some(changed);
            largest = largest.max(changed);
            steps += 1;
        }
        let mut input = TankInput::default();
        input.position[1] = amp * (w * t).sin();
        sim.set_input(&input).unwrap();
        sim.advance_to(t + 0.01).unwrap();
        let f = sim.state().integrator.factorizations;
        refreshes += u64::from(f > last_factorizations);
        if let Some(changed) = changed_now.take() {
            if f > last_factorizations {
                before_refresh.push(changed)
            } else {
                before_kept.push(changed)
            }
        }
        last_factorizations = f;
    }
    println!(
        "weights changed by more than {fraction}: mean {:.1}, largest {largest} of {} samples ({:.1} touching on average); \
         communication steps that formed a matrix: {refreshes} of 400",
        changed_sum as f64 / steps.max(1) as f64,
        sim.model().samples.len(),
        touching_sum as f64 / steps.max(1) as f64
    );
    let mean = |v: &Vec<usize>| v.iter().sum::<usize>() as f64 / v.len().max(1) as f64;
    println!(
        "before the {} advances that formed a matrix: {:.1} samples changed on average; before the {} others: {:.1}",
        before_refresh.len(),
        mean(&before_refresh),
        before_kept.len(),
        mean(&before_kept)
    );
}
