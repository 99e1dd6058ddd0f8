//! Newton tolerance against error on the 4 s lateral scene (Rust API, 10 ms steps): RMS
//! difference of force.y and centroid.y from a run at tolerance 1e-10, wall time, iterations.
//! `cargo run --release --example newton_tolerance -- NX NY NZ`
use std::time::Instant;
use tankslosh::config::*;
use tankslosh::*;
fn arg<T: std::str::FromStr>(i: usize, d: T) -> T {
    std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(d)
}
fn run(c: &SimulationConfig) -> (Vec<[f64; 2]>, f64, u64, u64) {
    let w = std::f64::consts::PI;
    let a = 0.1;
    let init = TankInput {
        velocity: Some([0.0, a * w, 0.0]),
        angular_velocity: Some([0.0; 3]),
        ..Default::default()
    };
    let t = Instant::now();
    let mut sim = Simulation::new(c.clone(), 0.0, &init).unwrap();
    let mut out = Vec::new();
    for i in 1..=400 {
        let time = i as f64 * 0.01;
        sim.set_input(&TankInput {
            position: [0.0, a * (w * time).sin(), 0.0],
            ..Default::default()
        })
        .unwrap();
        sim.advance_to(time).unwrap();
        let o = sim.outputs();
        out.push([o.force_world[1], o.centroid_world[1]]);
    }
    let o = sim.outputs();
    (out, t.elapsed().as_secs_f64(), o.newton_iterations, sim.state().integrator.factorizations)
}
fn main() {
    let mut c = SimulationConfig {
        mesh: MeshParameters { nx: arg(1, 1), ny: arg(2, 3), nz: arg(3, 2) },
        ..Default::default()
    };
    if let Ok(v) = std::env::var("TS_RHO") {
        c.solver.rho_infinity = v.parse().unwrap();
    }
    c.solver.newton_tolerance = 1e-10;
    let (r, ..) = run(&c);
    let rms = |k: usize, v: &[[f64; 2]]| {
        (v.iter().map(|x| x[k] * x[k]).sum::<f64>() / v.len() as f64).sqrt()
    };
    let tols: Vec<f64> = std::env::var("TS_TOLS")
        .map(|s| s.split(',').map(|x| x.parse().unwrap()).collect())
        .unwrap_or(vec![1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3]);
    for tol in tols {
        c.solver.newton_tolerance = tol;
        let (o, wall, it, fac) = run(&c);
        let d: Vec<[f64; 2]> = o.iter().zip(&r).map(|(a, b)| [a[0] - b[0], a[1] - b[1]]).collect();
        println!("tol {:e}: wall {:.3} s newton {} factorizations {} force err {:.3e} centroid err {:.3e}", tol, wall, it, fac, rms(0, &d) / rms(0, &r), rms(1, &d) / rms(1, &r));
    }
}
