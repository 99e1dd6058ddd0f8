//! The largest growth rate of a small state perturbation along a trajectory (the largest
//! Lyapunov exponent of the discrete step map) by power iteration, and the shape of the mode
//! that grows.
//!
//! Two simulations with the same inputs: a base run A and a run B started at A's state plus a
//! perturbation of relative size EPS (every saved array: positions, velocities, accelerations
//! and forces, each scaled by its own largest entry). After every communication step the
//! difference d = B − A is measured (positions relative to the tank radius, velocities to their
//! largest entry) and B is put back at A + EPS d/|d|: |d| per step is the growth factor of the
//! linearized step map along d, and d turns towards the most amplified direction. Printed every
//! 50 steps: the mean growth per step and per second over the last 50 steps, the share of d's
//! positions that is antisymmetric under the mirror y → −y, the share carried by the
//! node positions against the gradients, the share that moves the centroid, and the nodes that
//! carry most of it.
//!
//! `cargo run --release --example lyapunov -- multi|longitudinal|lateral [EPS] [STEPS]`, with
//! the overrides of `common/overrides.rs` from the environment (TS_TOL = 1e-12 makes Newton
//! converge to round-off, so that the growth is the exact discrete map's).

#[path = "common/overrides.rs"]
mod overrides;

use tankslosh::*;

const DT: f64 = 0.01;

/// The tank input of a scene at time t.
fn input(scene: &str, t: f64) -> TankInput {
    let w = std::f64::consts::TAU;
    let mut p = TankInput::default();
    match scene {
        "multi" => {
            let amp = [0.02, 0.02, 0.005, 0.01, 0.005, 0.005];
            let freq = [0.31, 0.47, 1.7, 0.53, 0.23, 0.19];
            for c in 0..6 {
                let v = amp[c] * (w * freq[c] * t).sin();
                if c < 3 {
                    p.position[c] = v;
                } else {
                    p.angles[c - 3] = v;
                }
            }
        }
        "longitudinal" => p.position[0] = (w * 0.1 * t).sin(),
        "lateral" => p.position[1] = 0.1 * (w * 0.5 * t).sin(),
        other => panic!("unknown scene {other}"),
    }
    p
}

fn initial(scene: &str) -> TankInput {
    let w = std::f64::consts::TAU;
    let mut p = input(scene, 0.0);
    let mut v = [0.0; 3];
    match scene {
        "longitudinal" => v[0] = w * 0.1,
        "lateral" => v[1] = 0.1 * w * 0.5,
        _ => {}
    }
    p.velocity = Some(v);
    p.angular_velocity = Some([0.0; 3]);
    if scene == "multi" {
        // the multi-axis excitation starts from rest, as tests/test_roundoff.py drives it
        p.velocity = None;
        p.angular_velocity = None;
    }
    p
}

fn largest(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scene = args.get(1).map(String::as_str).unwrap_or("multi").to_string();
    let eps: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1e-7);
    let steps: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let config = overrides::config_from_env();
    let radius = config.tank.radius;
    let mut a = Simulation::new(config.clone(), 0.0, &initial(&scene)).unwrap();
    let mut b = Simulation::new(config, 0.0, &initial(&scene)).unwrap();
    let model_nodes: Vec<[f64; 3]> =
        a.model().mesh.nodes.iter().map(|n| [n[0].x, n[0].y, n[0].z]).collect();
    let first_moment = a.model().first_moment.clone();
    let mass = a.model().total_mass;
    // the mirror y -> -y of the mesh: node k's image, and the sign of each DOF component
    let image: Vec<usize> = model_nodes
        .iter()
        .map(|p| {
            model_nodes
                .iter()
                .position(|q| {
                    (q[0] - p[0]).abs() < 1e-9
                        && (q[1] + p[1]).abs() < 1e-9
                        && (q[2] - p[2]).abs() < 1e-9
                })
                .expect("a mirror-symmetric mesh")
        })
        .collect();
    // r' = P r(u, 1 − v, w): positions, r_u, r_w take P = diag(1, −1, 1); r_v takes −P
    let sign = |m: usize, i: usize| -> f64 {
        let p = if i == 1 { -1.0 } else { 1.0 };
        if m == 2 {
            -p
        } else {
            p
        }
    };
    // a deterministic, non-symmetric start direction
    let direction = |len: usize| -> Vec<f64> {
        (0..len).map(|j| ((j * 7919 + 13) % 1000) as f64 / 500.0 - 1.0).collect()
    };
    let perturb = |base: &SimulationState, d: &[Vec<f64>; 4], eps: f64| -> SimulationState {
        let mut s = base.clone();
        let arrays = [&mut s.positions, &mut s.velocities, &mut s.accelerations, &mut s.forces];
        for (k, arr) in arrays.into_iter().enumerate() {
            let scale = if k == 0 { radius } else { largest(arr) };
            for (x, dx) in arr.iter_mut().zip(&d[k]) {
                *x += eps * scale * dx;
            }
        }
        s
    };
    let sa = a.state();
    let len = sa.positions.len();
    let mut d = [direction(len), direction(len), direction(len), direction(len)];
    let norm0 = (d[0].iter().chain(&d[1]).map(|x| x * x).sum::<f64>()).sqrt();
    for arr in d.iter_mut() {
        for x in arr.iter_mut() {
            *x /= norm0;
        }
    }
    b.set_state(&perturb(&sa, &d, eps)).unwrap();
    let mut log_sum = 0.0;
    let mut window = 0.0;
    let mut velocity_scale: f64 = 1e-300;
    for k in 0..steps {
        let t = k as f64 * DT;
        let inp = input(&scene, t);
        a.set_input(&inp).unwrap();
        b.set_input(&inp).unwrap();
        a.advance_to(t + DT).unwrap();
        b.advance_to(t + DT).unwrap();
        let (sa, sb) = (a.state(), b.state());
        velocity_scale = velocity_scale.max(largest(&sa.velocities));
        let scales = [radius, velocity_scale, largest(&sa.accelerations), largest(&sa.forces)];
        let diff: Vec<Vec<f64>> = [
            (&sb.positions, &sa.positions),
            (&sb.velocities, &sa.velocities),
            (&sb.accelerations, &sa.accelerations),
            (&sb.forces, &sa.forces),
        ]
        .iter()
        .zip(scales)
        .map(|((pb, pa), s)| pb.iter().zip(pa.iter()).map(|(x, y)| (x - y) / (eps * s)).collect())
        .collect();
        // growth measured on positions and velocities
        let norm = (diff[0].iter().chain(&diff[1]).map(|x| x * x).sum::<f64>()).sqrt();
        log_sum += norm.ln();
        window += norm.ln();
        d = [diff[0].clone(), diff[1].clone(), diff[2].clone(), diff[3].clone()];
        for arr in d.iter_mut() {
            for x in arr.iter_mut() {
                *x /= norm;
            }
        }
        b.set_state(&perturb(&sa, &d, eps)).unwrap();
        if (k + 1) % 50 == 0 {
            let pos = &d[0];
            let total: f64 = pos.iter().map(|x| x * x).sum::<f64>().max(1e-300);
            // antisymmetric part (d − M d)/2 of the positions
            let mut anti = 0.0;
            let mut node_pos = 0.0;
            let mut per_node = vec![0.0; model_nodes.len()];
            for (kn, &im) in image.iter().enumerate() {
                for m in 0..4 {
                    for i in 0..3 {
                        let j = 3 * (4 * kn + m) + i;
                        let mirrored = sign(m, i) * pos[3 * (4 * im + m) + i];
                        anti += (0.5 * (pos[j] - mirrored)).powi(2);
                        if m == 0 {
                            node_pos += pos[j] * pos[j];
                        }
                        per_node[kn] += pos[j] * pos[j];
                    }
                }
            }
            let mut centroid = [0.0; 3];
            for (col, m) in first_moment.iter().enumerate() {
                for i in 0..3 {
                    centroid[i] += m * pos[3 * col + i] / mass;
                }
            }
            let centroid_norm = (centroid.iter().map(|c| c * c).sum::<f64>()).sqrt();
            let mut order: Vec<usize> = (0..per_node.len()).collect();
            order.sort_by(|x, y| per_node[*y].total_cmp(&per_node[*x]));
            let top: Vec<String> = order[..4]
                .iter()
                .map(|&n| {
                    let p = model_nodes[n];
                    format!(
                        "({:+.1},{:+.2},{:+.2}) {:.0}%",
                        p[0],
                        p[1],
                        p[2],
                        100.0 * per_node[n] / total
                    )
                })
                .collect();
            let o = a.outputs();
            println!(
                "step {:5} t {:6.2}: growth {:.4}/step ({:+.3}/s), since start {:+.3}/s; antisymmetric {:.0}%, node positions {:.0}%, centroid |c|/|d| {:.2e}; nodes {}; pen {:.1} mm contact {:.1} mm",
                k + 1,
                t + DT,
                (window / 50.0).exp(),
                window / 50.0 / DT,
                log_sum / (k + 1) as f64 / DT,
                100.0 * anti / total,
                100.0 * node_pos / total,
                centroid_norm / total.sqrt(),
                top.join(" "),
                1e3 * o.max_penetration,
                1e3 * o.contact_penetration
            );
            window = 0.0;
        }
    }
}
