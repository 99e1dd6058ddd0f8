//! A quick run of the lateral sine (or the tank at rest with amplitude 0) straight on the
//! Rust API, printing forces, centroid, step statistics every 1/40 of the run.
//! `cargo run --release --example probe -- NX NY NZ METHOD POINTS QUAD AMPLITUDE T_END DT`
//! (TS_MAXSTEP overrides solver.maxStep, TS_TOL solver.newtonTolerance).

use std::time::Instant;
use tankslosh::config::*;
use tankslosh::*;
fn arg<T: std::str::FromStr>(i: usize, d: T) -> T {
    std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(d)
}
fn main() {
    let mut c = SimulationConfig {
        mesh: MeshParameters { nx: arg(1, 2), ny: arg(2, 2), nz: arg(3, 2) },
        ..Default::default()
    };
    c.solver.method = IntegratorKind::from_code(arg(4, 1)).unwrap();
    c.contact.points_per_edge = arg(5, 5);
    c.solver.quadrature = arg(6, 4);
    let amp: f64 = arg(7, 0.0);
    let tend: f64 = arg(8, 10.0);
    let dt: f64 = arg(9, 0.01);
    if let Ok(v) = std::env::var("TS_MAXSTEP") {
        c.solver.max_step = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("TS_TOL") {
        c.solver.newton_tolerance = v.parse().unwrap();
    }
    let t = Instant::now();
    let w = std::f64::consts::PI;
    let init = TankInput {
        velocity: Some([0.0, amp * w, 0.0]),
        angular_velocity: Some([0.0; 3]),
        ..Default::default()
    };
    let mut sim = Simulation::new(c, 0.0, &init).unwrap();
    let o = sim.outputs().clone();
    let c0 = o.centroid_world;
    let e0 = o.kinetic_energy + o.potential_energy;
    println!(
        "init {:.3}s newton {} mass {:.1} F {:?} M {:?} c {:?} pen {:.4} volerr {:.4e} minJ {:.4}",
        t.elapsed().as_secs_f64(),
        o.newton_iterations,
        o.mass,
        o.force_world,
        o.moment_world,
        o.centroid_world,
        o.max_penetration,
        o.volume_error,
        o.min_jacobian
    );
    let t = Instant::now();
    let n = (tend / dt).round() as usize;
    for i in 1..=n {
        let time = i as f64 * dt;
        let y = amp * (std::f64::consts::PI * (time - dt)).sin();
        sim.set_input(&TankInput { position: [0.0, y, 0.0], ..Default::default() }).unwrap();
        if let Err(e) = sim.advance_to(time) {
            println!("error {e}");
            break;
        }
        if i % (n / 40).max(1) == 0 {
            let o = sim.outputs();
            println!("t {:.2} F [{:.1} {:.1} {:.1}] dc [{:.2e} {:.2e} {:.2e}] steps {} h {:.2e} ke {:.3e} vrel {:.2e} minJ {:.4} pen {:.4}", time, o.force_world[0], o.force_world[1], o.force_world[2] - o.mass * 9.81, o.centroid_world[0]-c0[0], o.centroid_world[1]-c0[1], o.centroid_world[2]-c0[2], o.steps, o.last_step_size, o.kinetic_energy, o.max_relative_speed, o.min_jacobian, o.max_penetration);
        }
    }
    let o = sim.outputs();
    println!("{tend} s simulated in {:.3}s, steps {} newton {} factorizations {} E(end) - E(0) = {:.3e} J", t.elapsed().as_secs_f64(), o.steps, o.newton_iterations, sim.state().integrator.factorizations,
        o.kinetic_energy + o.potential_energy - (e0));
}
