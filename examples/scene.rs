//! One of the paper's scenes straight on the Rust API, driven as fmpy drives the FMU (the pose
//! set at each communication point t_k, then an advance to t_k + Δt; the tank moving at t = 0
//! with the velocity of the harmonic law), writing every output to a CSV file.
//!
//! `cargo run --release --example scene -- lateral|longitudinal DT OUT.csv [T_END]`, with the
//! overrides of `common/overrides.rs` from the environment.

#[path = "common/overrides.rs"]
mod overrides;

use std::io::Write;
use std::time::Instant;
use tankslosh::*;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scene = args.get(1).map(String::as_str).unwrap_or("lateral");
    let dt: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.01);
    let path = args.get(3).cloned().unwrap_or_else(|| format!("{scene}.csv"));
    let (axis, amp, freq, t_end) = match scene {
        "lateral" => (1, 0.1, 0.5, 4.0),
        "longitudinal" => (0, 1.0, 0.1, 20.0),
        other => panic!("unknown scene {other}"),
    };
    let t_end: f64 = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(t_end);
    let w = std::f64::consts::TAU * freq;
    let mut initial = TankInput {
        velocity: Some([0.0; 3]),
        angular_velocity: Some([0.0; 3]),
        ..Default::default()
    };
    initial.velocity.as_mut().unwrap()[axis] = amp * w;
    let clock = Instant::now();
    let mut sim = Simulation::new(overrides::config_from_env(), 0.0, &initial).unwrap();
    let init = clock.elapsed().as_secs_f64();
    let mut out = std::fs::File::create(&path).unwrap();
    writeln!(out, "time,fx,fy,fz,mx,my,mz,fmx,fmy,fmz,cx,cy,cz,pen,minJ,volerr").unwrap();
    let n = (t_end / dt).round() as usize;
    let row = |o: &Outputs, out: &mut std::fs::File| {
        let v: Vec<String> = [o.time]
            .iter()
            .chain(&o.force_world)
            .chain(&o.moment_world)
            .chain(&o.force_mean_world)
            .chain(&o.centroid_tank)
            .chain(&[o.max_penetration, o.min_jacobian, o.volume_error])
            .map(|x| format!("{x:.10e}"))
            .collect();
        writeln!(out, "{}", v.join(",")).unwrap();
    };
    row(sim.outputs(), &mut out);
    for k in 0..n {
        let t = k as f64 * dt;
        let mut input = TankInput::default();
        input.position[axis] = amp * (w * t).sin();
        sim.set_input(&input).unwrap();
        if let Err(e) = sim.advance_to(t + dt) {
            println!("FAILED at t = {:.4}: {e}", t + dt);
            break;
        }
        row(sim.outputs(), &mut out);
    }
    let o = sim.outputs();
    println!(
        "{scene} dt {dt}: init {init:.3} s, run {:.3} s, steps {}, newton {}, factorizations {}",
        clock.elapsed().as_secs_f64() - init,
        o.steps,
        o.newton_iterations,
        sim.state().integrator.factorizations
    );
    let p = sim.profile();
    println!(
        "split: element forces {:.3} s, contact {:.3} s, tangent {:.3} s, factorization {:.3} s, \
         solves {:.3} s, force evaluations {}",
        p.element_forces, p.contact, p.tangent, p.factorization, p.solves, p.force_evaluations
    );
}
