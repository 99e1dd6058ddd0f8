//! Linear modes of the liquid about its hydrostatic state: solves the static equilibrium,
//! forms the tangent K and the mass M, solves K φ = ω² M φ and prints, for a rigid tank
//! translation along x, y and z, every mode whose modal mass fraction
//! μ_n = (φ_nᵀ M r)² / (m φ_nᵀ M φ_n) exceeds 1e-4 (r: the unit rigid translation), with its
//! frequency, and the sum of the μ_n of the modes below 5 Hz and of all modes.
//!
//! `cargo run --release --example modes`, with the overrides of `common/overrides.rs` from the
//! environment (TS_MESH, TS_K, TS_KC, TS_H, …).

#[path = "common/overrides.rs"]
mod overrides;

use nalgebra::{DMatrix, DVector, SymmetricEigen};

fn main() {
    // the mesh from TS_MESH ("nx,ny,nz"), default 1×3×2, like every other override
    let (model, tank, x, s) = overrides::settled_model();
    println!("{s:?}");
    let zero = DMatrix::zeros(3, model.scalar_dofs());
    let (k, _) = model.tangent(&x, &zero, &tank);
    let nd = 3 * model.scalar_dofs();
    // M = M̄ ⊗ I₃ in the DOF order 3a + i, from M̄'s stored entries
    let mut m = DMatrix::zeros(nd, nd);
    for (a, b, value) in model.mass.nonzeros() {
        for i in 0..3 {
            m[(3 * a + i, 3 * b + i)] = value;
        }
    }
    let ks = 0.5 * (&k + k.transpose());
    let l = m.clone().cholesky().unwrap().l();
    let linv = l.clone().try_inverse().unwrap();
    let e = SymmetricEigen::new(&linv * ks * linv.transpose());
    let mut idx: Vec<usize> = (0..nd).collect();
    idx.sort_by(|a, b| e.eigenvalues[*a].partial_cmp(&e.eigenvalues[*b]).unwrap());
    let negative = idx.iter().filter(|&&i| e.eigenvalues[i] < 0.0).count();
    println!(
        "dofs {nd}, negative eigenvalues {negative} (lowest {:.3e}), highest f {:.1} Hz",
        e.eigenvalues[idx[0]],
        e.eigenvalues[idx[nd - 1]].max(0.0).sqrt() / std::f64::consts::TAU
    );
    for (dir, name) in ["x", "y", "z"].iter().enumerate() {
        let mut r = DVector::zeros(nd);
        for node in 0..model.mesh.nodes.len() {
            r[3 * (4 * node) + dir] = 1.0;
        }
        let mr = &m * &r;
        let mass = r.dot(&mr);
        let (mut below, mut all) = (0.0, 0.0);
        println!("direction {name} (rigid mass {mass:.1} kg):");
        for &i in &idx {
            // φ = L⁻ᵀ y is M-normalized (φᵀ M φ = yᵀ y = 1)
            let phi = linv.transpose() * e.eigenvectors.column(i);
            let mu = phi.dot(&mr).powi(2) / mass;
            let w2 = e.eigenvalues[i];
            let f = w2.signum() * w2.abs().sqrt() / std::f64::consts::TAU;
            all += mu;
            if f < 5.0 {
                below += mu;
            }
            if mu > 1e-4 {
                println!("  f {f:10.4} Hz  mu {mu:.5}");
            }
        }
        println!("  sum below 5 Hz {below:.5}, sum of all {all:.5}");
    }
}
