//! The largest penetration of the liquid boundary into the wall, at the contact points and on
//! the whole surface (`output::surface`), through a scene driven as the FMU is (the pose set at
//! each communication point, then an advance of 10 ms): the paper's lateral and longitudinal
//! scenes, and the braking step of tests/test_step_response.py (12 m tank, flat ends, 95 %
//! full, 1.5 m/s² along x raised over 50 ms by a smoothstep, held; pose and velocity inputs).
//!
//! Per scene it prints the largest value over the run and when, at the contact points, on the
//! surface lattice of `SURFACE_POINTS_PER_EDGE` (the output `contact.maxPenetration`) and on
//! lattices of 4, 6, 9, 16 and 33 points per element edge (how far the sampling has converged:
//! each one's largest shortfall against 33 at any step),
//! and the cost of the surface evaluation against that of a communication step (minimum of
//! repeated timings of one call at the state of largest penetration).
//!
//! `cargo run --release --example surface_penetration -- [lateral|longitudinal|braking|all]
//! [CSV_PREFIX]`, with the overrides of `common/overrides.rs` from the environment; with a
//! CSV prefix every step's values go to PREFIX_<scene>.csv.

#[path = "common/overrides.rs"]
mod overrides;

use std::io::Write;
use std::time::Instant;
use tankslosh::output::{SurfaceSampler, SURFACE_POINTS_PER_EDGE};
use tankslosh::*;

const DT: f64 = 0.01;
const LATTICES: [usize; 5] = [4, 6, 9, 16, 33];

/// A scene: its configuration, duration and the tank input at time t.
struct Scene {
    name: &'static str,
    config: SimulationConfig,
    duration: f64,
    input: Box<dyn Fn(f64) -> TankInput>,
}

fn harmonic(axis: usize, amp: f64, freq: f64) -> Box<dyn Fn(f64) -> TankInput> {
    let w = std::f64::consts::TAU * freq;
    Box::new(move |t| {
        let mut input = TankInput::default();
        input.position[axis] = amp * (w * t).sin();
        if t == 0.0 {
            let mut v = [0.0; 3];
            v[axis] = amp * w;
            input.velocity = Some(v);
            input.angular_velocity = Some([0.0; 3]);
        }
        input
    })
}

/// Position and velocity of the smoothstep ramp of tankslosh.motion.ramp_profile.
fn braking(accel: f64, ramp: f64) -> Box<dyn Fn(f64) -> TankInput> {
    Box::new(move |t| {
        let u = (t / ramp).clamp(0.0, 1.0);
        let tail = (t - ramp).max(0.0);
        let vel = accel * (ramp * (u.powi(3) - 0.5 * u.powi(4)) + tail);
        let pos = accel
            * (ramp * ramp * (0.25 * u.powi(4) - 0.1 * u.powi(5))
                + ramp * 0.5 * tail
                + 0.5 * tail * tail);
        TankInput {
            position: [pos, 0.0, 0.0],
            velocity: Some([vel, 0.0, 0.0]),
            angular_velocity: Some([0.0; 3]),
            ..Default::default()
        }
    })
}

fn scenes(which: &str) -> Vec<Scene> {
    let base = overrides::config_from_env();
    let mut braking_config = base.clone();
    braking_config.tank.radius = 1.4;
    braking_config.tank.cylinder_length = 12.0;
    braking_config.tank.head_depth = 0.0;
    braking_config.fill_height = 2.0 * 1.4 * 0.95;
    let all = vec![
        Scene {
            name: "lateral",
            config: base.clone(),
            duration: 4.0,
            input: harmonic(1, 0.1, 0.5),
        },
        Scene {
            name: "longitudinal",
            config: base.clone(),
            duration: 20.0,
            input: harmonic(0, 1.0, 0.1),
        },
        Scene {
            name: "braking",
            config: braking_config,
            duration: 5.05,
            input: braking(1.5, 0.05),
        },
    ];
    all.into_iter().filter(|s| which == "all" || s.name == which).collect()
}

/// Largest value and its time.
#[derive(Clone, Copy, Default)]
struct Peak {
    value: f64,
    time: f64,
}

impl Peak {
    fn add(&mut self, value: f64, time: f64) {
        if value > self.value {
            *self = Peak { value, time };
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("all");
    let prefix = args.get(2);
    for scene in scenes(which) {
        let mut sim = Simulation::new(scene.config.clone(), 0.0, &(scene.input)(0.0)).unwrap();
        let lattices: Vec<SurfaceSampler> =
            LATTICES.iter().map(|&n| SurfaceSampler::new(sim.model(), n)).collect();
        let mut csv = prefix.map(|p| {
            let mut f = std::fs::File::create(format!("{p}_{}.csv", scene.name)).unwrap();
            let names: Vec<String> = LATTICES.iter().map(|n| format!("n{n}")).collect();
            writeln!(f, "time,contact,surface,{}", names.join(",")).unwrap();
            f
        });
        let (mut contact, mut surface) = (Peak::default(), Peak::default());
        let mut fine = vec![Peak::default(); LATTICES.len()];
        let mut shortfall = vec![0.0f64; LATTICES.len()];
        let mut state_at_peak = sim.state();
        let steps = (scene.duration / DT).round() as usize;
        let clock = Instant::now();
        let mut failed = None;
        for k in 0..steps {
            let t = k as f64 * DT;
            sim.set_input(&(scene.input)(t)).unwrap();
            if let Err(e) = sim.advance_to(t + DT) {
                failed = Some(format!("failed at t = {:.2}: {e}", t + DT));
                break;
            }
            let o = sim.outputs().clone();
            contact.add(o.contact_penetration, o.time);
            if o.max_penetration > surface.value {
                state_at_peak = sim.state();
            }
            surface.add(o.max_penetration, o.time);
            let (x, _) = sim.coordinates();
            let values: Vec<f64> = lattices
                .iter()
                .map(|l| l.lattice_penetration(sim.model(), x, &sim.tank()))
                .collect();
            for (peak, v) in fine.iter_mut().zip(&values) {
                peak.add(*v, o.time);
            }
            let finest = values[LATTICES.len() - 1];
            for (worst, v) in shortfall.iter_mut().zip(&values) {
                *worst = worst.max(finest - v);
            }
            if let Some(f) = csv.as_mut() {
                let v: Vec<String> = values.iter().map(|v| format!("{v:.6e}")).collect();
                writeln!(
                    f,
                    "{:.4},{:.6e},{:.6e},{}",
                    o.time,
                    o.contact_penetration,
                    o.max_penetration,
                    v.join(",")
                )
                .unwrap();
            }
        }
        let wall = clock.elapsed().as_secs_f64();
        let done = sim.time();
        // the cost of one evaluation of the output's lattice at the deepest state
        sim.set_state(&state_at_peak).unwrap();
        let output_lattice = SurfaceSampler::new(sim.model(), SURFACE_POINTS_PER_EDGE);
        let (x, _) = sim.coordinates();
        let tank = sim.tank();
        let mut best = f64::INFINITY;
        for _ in 0..20 {
            let start = Instant::now();
            for _ in 0..100 {
                std::hint::black_box(output_lattice.lattice_penetration(sim.model(), x, &tank));
            }
            best = best.min(start.elapsed().as_secs_f64() / 100.0);
        }
        println!(
            "{} ({:.2} s simulated){}",
            scene.name,
            done,
            failed.map(|f| format!(", {f}")).unwrap_or_default()
        );
        println!(
            "  largest penetration at the contact points {:.2} mm (t {:.2} s); contact.maxPenetration (surface, n = {}) {:.2} mm (t {:.2} s)",
            1e3 * contact.value,
            contact.time,
            SURFACE_POINTS_PER_EDGE,
            1e3 * surface.value,
            surface.time
        );
        for ((n, peak), short) in LATTICES.iter().zip(&fine).zip(&shortfall) {
            println!(
                "  surface lattice n = {n:2}: largest {:.2} mm (t {:.2} s), largest shortfall against n = {} at a step {:.2} mm",
                1e3 * peak.value,
                peak.time,
                LATTICES[LATTICES.len() - 1],
                1e3 * short
            );
        }
        println!(
            "  cost: surface evaluation {:.1} us ({} points, minimum of 20 x 100 calls); the run {:.3} ms per communication step (its mean, the dense lattices' evaluations included)",
            best * 1e6,
            output_lattice.point_count(),
            wall / (done / DT) * 1e3
        );
    }
}
