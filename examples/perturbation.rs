//! Growth of a tiny input perturbation: two runs of a small multi-axis excitation (every pose
//! channel a few per cent of its scale, at its own frequency, 10 ms communication steps),
//! the second with inputs scaled by 1 + ε, printing the largest relative difference of the
//! force, moment and centroid outputs every 50 steps.
//!
//! `cargo run --release --example perturbation -- [EPS] [STEPS]`, with the overrides of
//! `common/overrides.rs` from the environment.

#[path = "common/overrides.rs"]
mod overrides;

use tankslosh::*;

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
    for k in 0..steps {
        let t = k as f64 * dt;
        a.set_input(&input(t, 1.0)).unwrap();
        b.set_input(&input(t, 1.0 + eps)).unwrap();
        a.advance_to(t + dt).unwrap();
        b.advance_to(t + dt).unwrap();
        let (oa, ob) = (outputs(a.outputs()), outputs(b.outputs()));
        for i in 0..9 {
            scale[i] = scale[i].max(oa[i].abs());
        }
        if (k + 1) % 50 == 0 {
            let worst =
                (0..9).map(|i| (oa[i] - ob[i]).abs() / scale[i].max(1e-300)).fold(0.0, f64::max);
            println!("step {:5} t {:6.2} largest relative difference {worst:.2e}", k + 1, t + dt);
        }
    }
}
