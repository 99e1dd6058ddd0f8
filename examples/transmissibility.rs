//! Steady force of the liquid under a small harmonic tank translation, straight on the Rust
//! API: x_axis(t) = A sin ωt with velocity inputs, communication step T/steps_per_period,
//! then the dynamic force amplitude |F − F_static| / (m a) (a = A ω²) from a least-squares fit
//! of F(t) over the last `cycles` periods to 1, sin ωt, cos ωt and the first sloshing mode
//! (sin/cos ω₁t, ω₁ given), which the start excites and which hardly decays.
//!
//! `cargo run --release --example transmissibility -- AXIS FREQ_HZ ACCEL [CYCLES] [STEPS]`
//! (AXIS 0 = x, 1 = y, 2 = z); environment: TS_F1 (ω₁/2π to fit, default 0.4905 / 0.1348; the
//! mode is left out of the fit for the vertical axis and within 20 % of the drive), and the
//! overrides of `common/overrides.rs`.

#[path = "common/overrides.rs"]
mod overrides;

use nalgebra::{DMatrix, DVector};
use std::time::Instant;
use tankslosh::*;

fn arg<T: std::str::FromStr>(i: usize, d: T) -> T {
    std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(d)
}

fn main() {
    let axis: usize = arg(1, 2);
    let freq: f64 = arg(2, 5.0);
    let accel: f64 = arg(3, 0.5);
    let cycles: usize = arg(4, 0);
    let steps_per_period: usize = arg(5, 100);
    let c = overrides::config_from_env();
    let f1 = overrides::env("TS_F1").unwrap_or(if axis == 0 { 0.1348 } else { 0.4905 });
    let w = std::f64::consts::TAU * freq;
    let amp = accel / (w * w);
    let dt = 1.0 / (freq * steps_per_period as f64);
    // at least 3 s of settling and 2 s of fit, and whole periods of the drive
    let fit_cycles = if cycles > 0 { cycles } else { ((2.0 * freq).ceil() as usize).max(4) };
    let settle_cycles = ((3.0 * freq).ceil() as usize).max(4);
    let total = (settle_cycles + fit_cycles) * steps_per_period;
    let input_at = |t: f64| {
        let mut p = TankInput {
            velocity: Some([0.0; 3]),
            angular_velocity: Some([0.0; 3]),
            ..Default::default()
        };
        p.position[axis] = amp * (w * t).sin();
        p.velocity.as_mut().unwrap()[axis] = amp * w * (w * t).cos();
        p
    };
    let clock = Instant::now();
    let mut sim = Simulation::new(c, 0.0, &input_at(0.0)).unwrap();
    let init = clock.elapsed().as_secs_f64();
    let mass = sim.outputs().mass;
    let (mut ts, mut fs, mut fm) = (Vec::new(), Vec::new(), Vec::new());
    let mut pen: f64 = 0.0;
    for i in 0..total {
        let t0 = i as f64 * dt;
        sim.set_input(&input_at(t0)).unwrap();
        if let Err(e) = sim.advance_to(t0 + dt) {
            println!("FAILED at t = {:.4}: {e}", t0 + dt);
            return;
        }
        if i >= settle_cycles * steps_per_period {
            let o = sim.outputs();
            ts.push(t0 + dt);
            fs.push(o.force_world[axis]);
            fm.push(o.force_mean_world[axis]);
            pen = pen.max(o.max_penetration);
        }
    }
    let o = sim.outputs();
    let fit = |f: &[f64], t_shift: f64| -> f64 {
        let w1 = std::f64::consts::TAU * f1;
        let cols = if axis == 2 || (freq / f1 - 1.0).abs() < 0.2 { 3 } else { 5 };
        let a = DMatrix::from_fn(ts.len(), cols, |r, k| {
            let t = ts[r] - t_shift;
            match k {
                0 => 1.0,
                1 => (w * t).sin(),
                2 => (w * t).cos(),
                3 => (w1 * t).sin(),
                _ => (w1 * t).cos(),
            }
        });
        let b = DVector::from_column_slice(f);
        let x = (a.transpose() * &a).lu().solve(&(a.transpose() * b)).unwrap();
        (x[1] * x[1] + x[2] * x[2]).sqrt() / (mass * accel)
    };
    println!(
        "axis {axis} f {freq} Hz a {accel}: |F|/(m a) instantaneous {:.4}, step mean {:.4} \
         (mean over [t-dt, t] fitted at t-dt/2) | pen {:.2} mm, steps {}, newton {}, init {:.3} s, run {:.2} s",
        fit(&fs, 0.0),
        fit(&fm, 0.5 * dt),
        pen * 1e3,
        o.steps,
        o.newton_iterations,
        init,
        clock.elapsed().as_secs_f64() - init
    );
}
