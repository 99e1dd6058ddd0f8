//! Dense against band Newton matrices on the same model: assembly, factorization (f64 as the
//! static solve, f32 as the implicit steps) and one solve, each the minimum of repeated runs,
//! and the memory of one matrix, for a list of meshes. This is the measurement behind
//! `linalg::prefers_band` and `Model::newton_layout`.
//!
//! `cargo run --release --example band_newton -- [NXxNYxNZ ...]` (default 1x3x2 2x3x2
//! 2x6x4 3x3x3 4x4x4); meshes above 4000 unknowns skip the dense path.

use nalgebra::DMatrix;
use std::sync::Arc;
use std::time::Instant;
use tankslosh::config::{MeshParameters, SimulationConfig};
use tankslosh::element::iteration::IterationTerms;
use tankslosh::linalg::{Factorization, NewtonMatrix};
use tankslosh::model::Model;
use tankslosh::tank::motion::TankKinematics;

fn best<T>(repeats: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut t = f64::INFINITY;
    let mut out = None;
    for _ in 0..repeats {
        let start = Instant::now();
        let r = f();
        t = t.min(start.elapsed().as_secs_f64());
        out = Some(r);
    }
    (t, out.expect("one run"))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let meshes = if args.is_empty() {
        ["1x3x2", "2x3x2", "2x6x4", "3x3x3", "4x4x4"].map(String::from).to_vec()
    } else {
        args
    };
    println!(
        "| mesh | unknowns | b | storage | assembly [ms] | factor f64 [ms] | factor f32 [ms] | \
         solve [ms] | one matrix [MB] |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for m in meshes {
        let n: Vec<usize> = m.split('x').map(|s| s.parse().expect("NXxNYxNZ")).collect();
        let mesh = MeshParameters { nx: n[0], ny: n[1], nz: n[2] };
        let config = SimulationConfig { mesh: mesh.clone(), ..Default::default() };
        let mut model = Model::new(&config).expect("model");
        let x = model.reference_state();
        let zero = DMatrix::zeros(x.nrows(), x.ncols());
        let tank = TankKinematics::at_rest(&[0.0; 6]);
        let layout = Arc::new(Model::band_layout(&mesh));
        let dofs = x.len();
        let repeats = if dofs > 2000 { 2 } else { 10 };
        for band in [false, true] {
            if !band && dofs > 4000 {
                continue;
            }
            model.newton_layout = band.then(|| layout.clone());
            let (t_asm, a) = best(repeats, || {
                model
                    .newton_matrix(&x, &zero, &tank, 400.0, 1.0, 0.0, IterationTerms::AT_REST)
                    .expect("memory")
            });
            let (t_f64, f) = best(repeats, || Factorization::definite(&a).expect("definite"));
            let (t_f32, _) =
                best(repeats, || Factorization::new(a.clone(), true).expect("regular"));
            let rhs: Vec<f64> = (0..dofs).map(|i| (i as f64 * 0.37).sin()).collect();
            let (t_solve, _) = best(repeats, || {
                let mut b = rhs.clone();
                f.solve_in_place(&mut b);
                b
            });
            let bytes = match &a {
                NewtonMatrix::Dense(_) => 8 * dofs * dofs,
                NewtonMatrix::Band(_) => layout.matrix_bytes(),
            };
            println!(
                "| {m} | {dofs} | {} | {} | {:.2} | {:.2} | {:.2} | {:.3} | {:.1} |",
                layout.bandwidth,
                if band { "band" } else { "dense" },
                t_asm * 1e3,
                t_f64 * 1e3,
                t_f32 * 1e3,
                t_solve * 1e3,
                bytes as f64 / 1e6
            );
        }
    }
}
