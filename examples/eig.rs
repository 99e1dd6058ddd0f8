//! Eigen-analysis of the hydrostatic state: solves the static equilibrium, forms the
//! tangent K and prints the lowest eigenvalues ω² of M⁻¹K (negative = unstable modes) with the
//! DOFs that dominate them, and the first positive frequencies. This probe found the
//! unstable vortical modes that `liquid.shearStabilization` holds, and the contact density
//! and quadrature the default needs.
//!
//! `cargo run --release --example eig -- NX NY NZ [POINTS_PER_EDGE] [QUADRATURE]`, with
//! overrides TS_G (shear stabilization), TS_K (bulk modulus), TS_KC (contact stiffness),
//! TS_A (head depth), TS_L (cylinder length) from the environment.

use nalgebra::{DMatrix, SymmetricEigen};
use tankslosh::config::*;
use tankslosh::integrator::statics::hydrostatic_equilibrium;
use tankslosh::model::Model;
use tankslosh::tank::motion::TankKinematics;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: Vec<usize> =
        (1..4).map(|i| args.get(i).map(|s| s.parse().unwrap()).unwrap_or(2)).collect();
    let mut c = SimulationConfig {
        mesh: MeshParameters { nx: n[0], ny: n[1], nz: n[2] },
        ..Default::default()
    };
    if let Some(p) = args.get(4) {
        c.contact.points_per_edge = p.parse().unwrap();
    }
    if let Some(p) = args.get(5) {
        c.solver.quadrature = p.parse().unwrap();
    }
    if let Ok(k) = std::env::var("TS_K") {
        c.liquid.bulk_modulus = k.parse().unwrap();
    }
    if let Ok(k) = std::env::var("TS_KC") {
        c.contact.stiffness = k.parse().unwrap();
    }
    if let Ok(k) = std::env::var("TS_A") {
        c.tank.head_depth = k.parse().unwrap();
    }
    if let Ok(k) = std::env::var("TS_L") {
        c.tank.cylinder_length = k.parse().unwrap();
    }
    if let Ok(k) = std::env::var("TS_G") {
        c.liquid.shear_stabilization = k.parse().unwrap();
    }
    let model = Model::new(&c).unwrap();
    let tank = TankKinematics::at_rest(&[0.0; 6]);
    let mut x = model.reference_state();
    let s = hydrostatic_equilibrium(&model, &mut x, &tank, 1e-10).expect("memory");
    println!("{:?}", s);
    let zero = DMatrix::zeros(3, model.scalar_dofs());
    let (k, _) = model.tangent(&x, &zero, &tank);
    let nd = 3 * model.scalar_dofs();
    let mut m = DMatrix::zeros(nd, nd);
    for a in 0..model.scalar_dofs() {
        for b in 0..model.scalar_dofs() {
            for i in 0..3 {
                m[(3 * a + i, 3 * b + i)] = model.mass.entry(a, b);
            }
        }
    }
    let asym = (&k - k.transpose()).norm() / k.norm();
    let ks = 0.5 * (&k + k.transpose());
    let chol = m.clone().cholesky().unwrap();
    let l = chol.l();
    let linv = l.clone().try_inverse().unwrap();
    let a = &linv * ks * linv.transpose();
    let e = SymmetricEigen::new(a);
    let mut idx: Vec<usize> = (0..e.eigenvalues.len()).collect();
    idx.sort_by(|a, b| e.eigenvalues[*a].partial_cmp(&e.eigenvalues[*b]).unwrap());
    for &m in idx.iter().take(4) {
        let y = linv.transpose() * e.eigenvectors.column(m);
        let mut parts: Vec<(f64, String)> = Vec::new();
        for d in 0..y.len() {
            let a = d / 3;
            let node = a / 4;
            let kind = a % 4;
            let p = model.mesh.nodes[node][0];
            parts.push((
                y[d].abs(),
                format!("node{node}({:.2},{:.2},{:.2}) m{kind} c{}", p.x, p.y, p.z, d % 3),
            ));
        }
        parts.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
        println!(
            "mode {:.3e}: {:?}",
            e.eigenvalues[m],
            &parts[..6].iter().map(|p| format!("{} {:.2}", p.1, p.0)).collect::<Vec<_>>()
        );
    }
    let mut ev: Vec<f64> = e.eigenvalues.iter().cloned().collect();
    ev.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!("asym {asym:.2e}");
    println!("lowest: {:?}", &ev[..16].iter().map(|l| format!("{:.3e}", l)).collect::<Vec<_>>());
    let f: Vec<String> = ev
        .iter()
        .filter(|l| **l > 0.1)
        .take(8)
        .map(|l| format!("{:.4}Hz", l.sqrt() / std::f64::consts::TAU))
        .collect();
    println!("first positive (Hz): {:?}", f);
    println!("highest: {:.3e} -> omega {:.1}", ev[ev.len() - 1], ev[ev.len() - 1].sqrt());
}
