//! Per-call costs (force evaluation, tangent, LU) and the time split of a 4 s lateral run
//! from `Simulation::profile`. `cargo run --release --example timing -- NX NY NZ [--json]`:
//! with `--json` the last line is every figure as one JSON object (what scripts/benchmark.py
//! reads), the lines before it are for people.
//!
//! `cargo run --release --example timing -- --table FILE`: the time split of a scene given as
//! the input table of benches/fmu_driver.c (start values, input columns by value reference,
//! one row per communication point), run through the FMU's own conversion of stored values
//! into the configuration and the tank input (`fmi::variables::store`) and its time stepping
//! (the step's end snapped to the stop time as fmi2DoStep does), so that the run is the FMU's:
//! one JSON line with the profile, the counters, the contact samples and how many of them touch
//! a wall, averaged over the communication points, and the last force.y (the driver's check).

use nalgebra::DMatrix;
use std::time::Instant;
use tankslosh::config::*;
use tankslosh::element::iteration::IterationTerms;
use tankslosh::fmi::instance::time_tolerance;
use tankslosh::fmi::variables::{store, Value, VARIABLES};
use tankslosh::model::Model;
use tankslosh::tank::contact::WallFrame;
use tankslosh::tank::motion::{TankKinematics, POSE_CHANNELS};
use tankslosh::*;
fn arg<T: std::str::FromStr>(i: usize, d: T) -> T {
    std::env::args().nth(i).and_then(|s| s.parse().ok()).unwrap_or(d)
}
/// The table file of benches/fmu_driver.c: start values (value reference, value), the input
/// columns' value references, and the rows (time, inputs).
struct Table {
    params: Vec<(u32, Value)>,
    inputs: Vec<u32>,
    rows: Vec<(f64, Vec<f64>)>,
}

fn read_table(path: &str) -> Table {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut table = Table { params: vec![], inputs: vec![], rows: vec![] };
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#')) {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words[0] {
            "param" => {
                let (vr, value): (u32, f64) =
                    (words[2].parse().unwrap(), words[4].parse().unwrap());
                table.params.push((
                    vr,
                    match words[3] {
                        "r" => Value::Real(value),
                        "i" => Value::Integer(value as i32),
                        _ => Value::Boolean(value != 0.0),
                    },
                ));
            }
            "inputs" => {
                table.inputs = words[1..]
                    .iter()
                    .map(|w| w.split_once('=').expect("NAME=VR").1.parse().unwrap())
                    .collect()
            }
            _ => {
                let x: Vec<f64> = words.iter().map(|w| w.parse().unwrap()).collect();
                table.rows.push((x[0], x[1..].to_vec()));
            }
        }
    }
    table
}

/// Writes value `value` of the variable with value reference `vr` into the stored values.
fn store_value(values: &mut [Option<Value>], vr: u32, value: Value) {
    let index = VARIABLES.iter().position(|v| v.value_reference == vr).expect("value reference");
    values[index] = Some(value);
}

/// How many contact samples touch a wall (penetrate it) in the simulation's current state.
fn touching(sim: &Simulation) -> usize {
    let model = sim.model();
    let (x, v) = sim.coordinates();
    let frame = WallFrame::new(&sim.tank());
    let (mut walls, mut contacts) = (Vec::new(), Vec::new());
    let mut count = 0;
    for (e, range) in model.element_samples.iter().enumerate() {
        let (ex, ev) = (model.gather(e, x), model.gather(e, v));
        for s in &model.samples[range.clone()] {
            let at = |c: &tankslosh::element::ElementCoordinates| -> nalgebra::Vector3<f64> {
                s.support.iter().map(|&a| s.shape[a as usize] * c.column(a as usize)).sum()
            };
            model.law.point_contacts(
                &model.shape,
                &frame,
                s.area,
                &at(&ex),
                || at(&ev),
                false,
                &mut walls,
                &mut contacts,
            );
            count += usize::from(!contacts.is_empty());
        }
    }
    count
}

/// The `--table FILE` mode (module documentation).
fn table_run(path: &str) {
    let table = read_table(path);
    let mut values = store::start_values();
    for (vr, value) in &table.params {
        store_value(&mut values, *vr, value.clone());
    }
    let set_row = |values: &mut [Option<Value>], row: &[f64]| {
        for (vr, x) in table.inputs.iter().zip(row) {
            store_value(values, *vr, Value::Real(*x));
        }
    };
    let none = [[None; POSE_CHANNELS]; 2];
    set_row(&mut values, &table.rows[0].1);
    let parameters = store::parameters(&values).unwrap();
    let config = parameters.simulation_config().unwrap();
    let (start, stop) = (table.rows[0].0, table.rows[table.rows.len() - 1].0);
    let t = Instant::now();
    let mut sim = Simulation::new(config, start, &store::tank_input(&values, true, none)).unwrap();
    let init_s = t.elapsed().as_secs_f64();
    let (init_steps, init_newton) = (sim.outputs().steps, sim.outputs().newton_iterations);
    let (mut time, mut wall, mut touching_sum) = (start, 0.0, 0usize);
    let steps = table.rows.len() - 1;
    for k in 0..steps {
        let (row, h) = (&table.rows[k].1, table.rows[k + 1].0 - table.rows[k].0);
        set_row(&mut values, row);
        let mut target = time + h;
        if (target - stop).abs() <= time_tolerance(stop, h) {
            target = stop;
        }
        let input = store::tank_input(&values, parameters.velocity_inputs, none);
        let t = Instant::now();
        sim.set_input(&input).unwrap();
        sim.advance_to(target).unwrap();
        wall += t.elapsed().as_secs_f64();
        time = target;
        touching_sum += touching(&sim);
    }
    let (o, p) = (sim.outputs(), sim.profile());
    let figures = serde_json::json!({
        "table": path, "init_s": init_s, "wall": wall, "communication_steps": steps,
        "steps": o.steps - init_steps, "newton": o.newton_iterations - init_newton,
        "factorizations": sim.state().integrator.factorizations,
        "element_forces": p.element_forces, "contact": p.contact, "tangent": p.tangent,
        "factorization": p.factorization, "solves": p.solves, "evals": p.force_evaluations,
        "samples": sim.model().samples.len(), "elements": sim.model().elements.len(),
        "touching_mean": touching_sum as f64 / steps as f64, "force_y": o.force_world[1],
    });
    println!("{figures}");
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(k) = args.iter().position(|a| a == "--table") {
        return table_run(&args[k + 1]);
    }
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
    let (mut wall, mut touching_sum) = (0.0, 0usize);
    for i in 1..=400 {
        let time = i as f64 * 0.01;
        let y = 0.1 * (std::f64::consts::PI * (time - 0.01)).sin();
        let t = Instant::now();
        sim.set_input(&TankInput { position: [0.0, y, 0.0], ..Default::default() }).unwrap();
        sim.advance_to(time).unwrap();
        wall += t.elapsed().as_secs_f64();
        touching_sum += touching(&sim);
    }
    let o = sim.outputs();
    let st = sim.state();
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
            "samples": model.samples.len(), "touching_mean": touching_sum as f64 / 400.0,
        });
        println!("{figures}");
    }
}
