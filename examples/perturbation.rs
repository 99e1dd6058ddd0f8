//! Growth of a tiny input perturbation: two runs of a small multi-axis excitation (every pose
//! channel a few per cent of its scale, at its own frequency, 10 ms communication steps),
//! the second with inputs scaled by 1 + ε, printing the largest relative difference of the
//! force, moment and centroid outputs every 50 steps, and how many of the non-smooth decisions
//! differ between the two runs up to then: the communication steps whose internal step count,
//! Newton iteration count or number of Jacobian refreshes differ, and the contact sample points
//! on the other side of the wall (in contact in one run, not in the other) at the end of a step.
//!
//! `cargo run --release --example perturbation -- [EPS] [STEPS]`, with the overrides of
//! `common/overrides.rs` from the environment.

#[path = "common/overrides.rs"]
mod overrides;

use tankslosh::model::Model;
use tankslosh::*;

/// Which contact sample points lie beyond the wall at the end of the last advance.
fn in_contact(model: &Model, sim: &Simulation) -> Vec<bool> {
    let (x, _) = sim.coordinates();
    let tank = sim.tank();
    let at = tank.rotation.transpose();
    let mut out = Vec::with_capacity(model.samples.len());
    for (e, range) in model.element_samples.iter().enumerate() {
        let ex = model.gather(e, x);
        for s in &model.samples[range.clone()] {
            let r = ex * nalgebra::SVector::<f64, 32>::from_column_slice(&s.shape);
            out.push(model.shape.largest_depth(&(at * (r - tank.position))) > 0.0);
        }
    }
    out
}

fn input(t: f64, scale: f64) -> TankInput {
    let w = std::f64::consts::TAU;
    let mut p = TankInput::default();
    let amp = [0.02, 0.02, 0.005, 0.01, 0.005, 0.005];
    let freq = [0.31, 0.47, 1.7, 0.53, 0.23, 0.19];
    for c in 0..6 {
        let v = scale * amp[c] * (w * freq[c] * t).sin();
        if c < 3 {
            p.position[c] = v;
        } else {
            p.angles[c - 3] = v;
        }
    }
    p
}

fn outputs(o: &Outputs) -> Vec<f64> {
    o.force_world.iter().chain(&o.moment_world).chain(&o.centroid_tank).copied().collect()
}

fn main() {
    let eps: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(1e-12);
    let steps: usize = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let dt = 0.01;
    let cfg = overrides::config_from_env();
    let mut a = Simulation::new(cfg.clone(), 0.0, &input(0.0, 1.0)).unwrap();
    let mut b = Simulation::new(cfg, 0.0, &input(0.0, 1.0 + eps)).unwrap();
    let mut scale = [0.0f64; 9];
    let (mut counts_differ, mut newton_differ, mut refresh_differ, mut contact_flips) =
        (0, 0, 0, 0);
    let mut first_difference: Option<usize> = None;
    let (mut last_a, mut last_b) = ((0u64, 0u64, 0u64), (0u64, 0u64, 0u64));
    for k in 0..steps {
        let t = k as f64 * dt;
        a.set_input(&input(t, 1.0)).unwrap();
        b.set_input(&input(t, 1.0 + eps)).unwrap();
        a.advance_to(t + dt).unwrap();
        b.advance_to(t + dt).unwrap();
        let work = |s: &Simulation| {
            let o = s.outputs();
            (o.steps, o.newton_iterations, s.state().integrator.factorizations)
        };
        let (wa, wb) = (work(&a), work(&b));
        let (da, db) = (
            (wa.0 - last_a.0, wa.1 - last_a.1, wa.2 - last_a.2),
            (wb.0 - last_b.0, wb.1 - last_b.1, wb.2 - last_b.2),
        );
        (last_a, last_b) = (wa, wb);
        let flips = in_contact(a.model(), &a)
            .iter()
            .zip(in_contact(b.model(), &b))
            .filter(|(x, y)| **x != *y)
            .count();
        counts_differ += usize::from(da.0 != db.0);
        newton_differ += usize::from(da.1 != db.1);
        refresh_differ += usize::from(da.2 != db.2);
        contact_flips += flips;
        if first_difference.is_none() && (da != db || flips > 0) {
            first_difference = Some(k + 1);
        }
        let (oa, ob) = (outputs(a.outputs()), outputs(b.outputs()));
        for i in 0..9 {
            scale[i] = scale[i].max(oa[i].abs());
        }
        if (k + 1) % 50 == 0 {
            let worst =
                (0..9).map(|i| (oa[i] - ob[i]).abs() / scale[i].max(1e-300)).fold(0.0, f64::max);
            println!(
                "step {:5} t {:6.2} largest relative difference {worst:.2e}; steps differing in internal steps {counts_differ}, Newton iterations {newton_differ}, refreshes {refresh_differ}; contact points on the other side {contact_flips}; first difference at step {first_difference:?}",
                k + 1,
                t + dt
            );
        }
    }
}
