//! What one refresh of the implicit integrator's iteration matrix costs on a mesh, by part:
//! the element matrices (`element::iteration`), the whole assembly (`Model::iteration_matrix`,
//! elements, contact points and mass) and the factorization, at a deformed state in contact.
//!
//! `cargo run --release --example refresh_cost`, with the overrides of `common/overrides.rs`.

#[path = "common/overrides.rs"]
mod overrides;

use nalgebra::DMatrix;
use std::time::Instant;
use tankslosh::element::iteration::{iteration_matrix, IterationTerms, IterationWorkspace};
use tankslosh::element::ElementMatrix;
use tankslosh::linalg::Factorization;

fn main() {
    let (model, tank, x, _) = overrides::settled_model();
    let v = DMatrix::from_fn(3, model.scalar_dofs(), |i, a| 0.01 * ((3 * a + i) % 5) as f64);
    let (c_m, c_k, c_c) = (0.9, 2.5e-5, 5e-3);
    let reps = 50;
    let mut out = Box::new(ElementMatrix::zeros());
    let mut work = IterationWorkspace::default();
    let t = Instant::now();
    for _ in 0..reps {
        for (e, el) in model.elements.iter().enumerate() {
            let (ex, ev) = (model.gather(e, &x), model.gather(e, &v));
            let terms = IterationTerms::PENALTY;
            iteration_matrix(el, &model.material, &ex, &ev, c_k, c_c, terms, &mut out, &mut work);
        }
    }
    let elements = t.elapsed().as_secs_f64() / reps as f64;
    let t = Instant::now();
    let mut jac = DMatrix::zeros(1, 1);
    for _ in 0..reps {
        jac = model.iteration_matrix(&x, &v, &tank, c_m, c_k, c_c, IterationTerms::PENALTY);
    }
    let assembly = t.elapsed().as_secs_f64() / reps as f64;
    let t = Instant::now();
    let mut cholesky = false;
    for _ in 0..reps {
        let f = Factorization::new(jac.clone(), true).expect("a factorization");
        cholesky = f.is_cholesky();
    }
    let factor = t.elapsed().as_secs_f64() / reps as f64;
    println!(
        "dofs {}: element matrices {:.3} ms, whole assembly {:.3} ms (contact and mass {:.3} ms), \
         factorization {:.3} ms ({})",
        jac.nrows(),
        elements * 1e3,
        assembly * 1e3,
        (assembly - elements) * 1e3,
        factor * 1e3,
        if cholesky { "Cholesky, f32" } else { "LU" }
    );
}
