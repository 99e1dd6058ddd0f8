//! The hydrostatic solve across bulk moduli, tanks, fills and meshes: iterations, final
//! residual and wall time of `integrator::statics::hydrostatic_equilibrium` (the model's
//! construction timed apart), one line per case.
//!
//! `cargo run --release --example static_solve -- [NX NY NZ]` (default 1 3 2): the paper's
//! tank (12 m, flat ends) at h = 1.4 m and 2.66 m and the 14 m tank with 1.2 m heads at 95 %
//! fill, each at k = 1e6 … 2.2e9 (TS_KS: a comma-separated list instead; TS_TANK: only the
//! tanks whose name starts so; TS_KD: the dilatation modulus).

use std::time::Instant;
use tankslosh::config::{MeshParameters, SimulationConfig};
use tankslosh::integrator::statics::hydrostatic_equilibrium;
use tankslosh::model::Model;
use tankslosh::tank::motion::TankKinematics;

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|s| s.parse().expect("NX NY NZ")).collect();
    let mesh = match args[..] {
        [nx, ny, nz] => MeshParameters { nx, ny, nz },
        _ => MeshParameters { nx: 1, ny: 3, nz: 2 },
    };
    let tanks = [
        ("paper, h 1.4", 12.0, 0.0, 1.4),
        ("paper, h 2.66", 12.0, 0.0, 2.66),
        ("14 m, 1.2 m heads, 95 %", 14.0, 1.2, 2.0 * 1.4 * 0.95),
    ];
    for (name, length, heads, fill) in tanks {
        let ks: Vec<f64> = match std::env::var("TS_KS") {
            Ok(v) => v.split(',').map(|s| s.parse().expect("TS_KS")).collect(),
            Err(_) => vec![1e6, 1e7, 3e7, 1e8, 3e8, 1e9, 2.2e9],
        };
        let only = std::env::var("TS_TANK").ok();
        if only.as_deref().is_some_and(|o| !name.starts_with(o)) {
            continue;
        }
        for k in ks {
            let mut c = SimulationConfig { mesh: mesh.clone(), ..Default::default() };
            c.tank.cylinder_length = length;
            c.tank.head_depth = heads;
            c.fill_height = fill;
            c.liquid.bulk_modulus = k;
            if let Some(kd) = std::env::var("TS_KD").ok().and_then(|v| v.parse().ok()) {
                c.liquid.dilatation_modulus = kd;
            }
            let start = Instant::now();
            let model = Model::new(&c).expect("model");
            let built = start.elapsed().as_secs_f64();
            let tank = TankKinematics::at_rest(&[0.0; 6]);
            let mut x = model.reference_state();
            let start = Instant::now();
            let s = hydrostatic_equilibrium(&model, &mut x, &tank, 1e-10).expect("memory");
            println!(
                "{name:24} k {k:7.1e}: {:3} iterations, residual {:8.1e}, converged {:5}, \
                 model {:6.1} ms, solve {:8.1} ms",
                s.iterations,
                s.residual,
                s.converged,
                built * 1e3,
                start.elapsed().as_secs_f64() * 1e3
            );
        }
    }
}
