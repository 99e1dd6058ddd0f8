//! Per-call costs (force evaluation, tangent, LU) and the time split of a 4 s lateral run
//! from `Simulation::profile`. `cargo run --release --example timing -- NX NY NZ [--json]`:
//! with `--json` the last line is every figure as one JSON object (what scripts/benchmark.py
//! reads), the lines before it are for people.

use nalgebra::DMatrix;
use std::time::Instant;
use tankslosh::config::*;
use tankslosh::element::iteration::IterationTerms;
use tankslosh::model::Model;
use tankslosh::tank::motion::TankKinematics;
use tankslosh::*;
fn arg<T: std::str::FromStr>(i: usize, d: T) -> T {
    std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(d)
}
fn main() {
    let c = SimulationConfig {
        mesh: MeshParameters { nx: arg(1, 1), ny: arg(2, 2), nz: arg(3, 2) },
        ..Default::default()
    };
    let t = Instant::now();
    // the lateral paper scene as the FMU sees it through fmpy: y = 0.1 sin(πt), each
    // communication point's pose reached at the end of the step, moving from the start
    let init = TankInput {
        velocity: Some([0.0, 0.1 * std::f64::consts::PI, 0.0]),
        angular_velocity: Some([0.0; 3]),
        ..Default::default()
    };
    let sim = Simulation::new(c.clone(), 0.0, &init).unwrap();
    let init_s = t.elapsed().as_secs_f64();
    let init_iterations = sim.outputs().newton_iterations;
    println!("initialization (static solve) {init_s:.3} s, {init_iterations} iterations");
    let t = Instant::now();
    let model = Model::new(&c).unwrap();
    println!("model construction {:.3} s", t.elapsed().as_secs_f64());
    let (x, v) = sim.coordinates();
    let tank = TankKinematics::at_rest(&[0.0; 6]);
    let t = Instant::now();
    let n = 200;
    for _ in 0..n {
        std::hint::black_box(model.forces(x, v, &tank));
    }
    let tf = t.elapsed().as_secs_f64() / n as f64;
    let t = Instant::now();
    for _ in 0..10 {
        std::hint::black_box(model.tangent(x, v, &tank));
    }
    let tt = t.elapsed().as_secs_f64() / 10.0;
    let t = Instant::now();
    for _ in 0..10 {
        std::hint::black_box(model.iteration_matrix(
            x,
            v,
            &tank,
            0.9,
            2.7e-5,
            5.4e-3,
            IterationTerms::MATERIAL,
        ));
    }
    let iteration_ms = t.elapsed().as_secs_f64() / 10.0 * 1e3;
    println!(
        "iteration matrix (matrix products, as a Jacobian refresh forms it) {iteration_ms:.3} ms"
    );
    let t = Instant::now();
    for _ in 0..10 {
        std::hint::black_box(model.iteration_matrix(
            x,
            v,
            &tank,
            1e4,
            1.0,
            0.0,
            IterationTerms::AT_REST,
        ));
    }
    println!(
        "iteration matrix with the shear stiffness (as the static solve forms it) {:.3} ms",
        t.elapsed().as_secs_f64() / 10.0 * 1e3
    );
    let (k, _) = model.tangent(x, v, &tank);
    let t = Instant::now();
    for _ in 0..10 {
        std::hint::black_box(k.clone().lu());
    }
    let tl = t.elapsed().as_secs_f64() / 10.0;
    let t = Instant::now();
    for _ in 0..10 {
        std::hint::black_box(tankslosh::linalg::DenseLu::new(k.clone()));
    }
    let tb = t.elapsed().as_secs_f64() / 10.0;
    let ks = 0.5 * (&k + k.transpose())
        + DMatrix::<f64>::identity(k.nrows(), k.nrows()) * 1e3 * k.diagonal().abs().max();
    let t = Instant::now();
    for _ in 0..10 {
        std::hint::black_box(tankslosh::linalg::DenseCholesky::new(ks.clone()));
    }
    let tc = t.elapsed().as_secs_f64() / 10.0;
    let t = Instant::now();
    for _ in 0..10 {
        std::hint::black_box(tankslosh::linalg::DenseCholesky::of_symmetric_part(
            &ks,
            tankslosh::linalg::SYMMETRY_TOLERANCE,
            true,
        ));
    }
    let tc32 = t.elapsed().as_secs_f64() / 10.0;
    println!("contact samples {}", model.samples.len());
    println!("dofs {} forces {:.3} ms tangent {:.3} ms lu (nalgebra) {:.3} ms lu (blocked) {:.3} ms cholesky (blocked) {:.3} ms, in f32 {:.3} ms", 3 * model.scalar_dofs(), tf * 1e3, tt * 1e3, tl * 1e3, tb * 1e3, tc * 1e3, tc32 * 1e3);
    // a 4 s lateral run; the profile counts the advances only (the static solve of
    // Simulation::new is excluded, as it is from the wall time)
    let mut sim = sim;
    let t = Instant::now();
    for i in 1..=400 {
        let time = i as f64 * 0.01;
        let y = 0.1 * (std::f64::consts::PI * (time - 0.01)).sin();
        sim.set_input(&TankInput { position: [0.0, y, 0.0], ..Default::default() }).unwrap();
        sim.advance_to(time).unwrap();
    }
    let o = sim.outputs();
    let st = sim.state();
    let wall = t.elapsed().as_secs_f64();
    println!(
        "4 s lateral: {:.3} s wall, steps {} newton {} factorizations {}",
        wall, o.steps, o.newton_iterations, st.integrator.factorizations
    );
    let p = sim.profile();
    println!("split of the run (static solve excluded): element forces {:.3} s, contact {:.3} s, tangent {:.3} s, factorization {:.3} s, solves {:.3} s, force evaluations {}",
        p.element_forces, p.contact, p.tangent, p.factorization, p.solves, p.force_evaluations);
    if std::env::args().any(|a| a == "--json") {
        let figures = serde_json::json!({
            "init_s": init_s, "init_iterations": init_iterations,
            "iteration_ms": iteration_ms, "cholesky_ms": tc * 1e3, "cholesky32_ms": tc32 * 1e3,
            "dofs": 3 * model.scalar_dofs(), "forces_ms": tf * 1e3, "tangent_ms": tt * 1e3,
            "lu_ms": tb * 1e3, "wall": wall, "steps": o.steps, "newton": o.newton_iterations,
            "factorizations": st.integrator.factorizations,
            "element_forces": p.element_forces, "contact": p.contact, "tangent": p.tangent,
            "factorization": p.factorization, "solves": p.solves, "evals": p.force_evaluations,
        });
        println!("{figures}");
    }
}
