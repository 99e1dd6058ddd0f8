//! Criterion benches of the element kernels: the point-by-point internal force and tangent
//! ("fast") against the plain reference kernel, at each quadrature rule and (J − 1) rule, and
//! the mesh force kernel.
//!
//! Throughput is reported in floating-point operations ("elements" = flops) from the
//! operation counts below, so criterion's elem/s reads as flop/s:
//! - fast force, per quadrature point: F and Ḟ (2 × 3·32·3 multiply–adds), cofactor and J,
//!   the stress, and P·∇sᵀ (3·3·32 multiply–adds), ≈ 1 900 flops, +200 with shear stabilization;
//! - tangent, per point: two rank-3 outer products over 32×32 blocks (2 × 2 · 32·32·9) and the
//!   geometric term over 496 pairs (≈ 50 flops each), ≈ 61 700 flops; the shear-stabilization
//!   tangent adds 96 directional derivatives of ≈ 700 flops;
//! - iteration matrix by matrix products (`element::iteration`, the Newton iterations' matrix
//!   c_K K + c_C C), per point: the 96×96 material product (2·96·96), three 32×32 geometric
//!   products over 3 columns each (3 · 2·32·32·3) and their operands (≈ 2 300), ≈ 39 200 flops
//!   per point of the penalty rule (2×2×2 for Reduced; the mean-dilatation rule falls back to
//!   the loop kernel, so its figure is not comparable).
//! - the mesh kernel (`element::batched_mesh`, what `Model::forces` runs for the Full rule):
//!   the same count per point, for the 6 elements of a 1×3×2-like mesh in one call (label
//!   `q4-Full-6el`: scripts/benchmark.py divides its time by the 6 elements), on the path the
//!   model runs (`mesh`: `KernelPath::detected`) and on each path (`mesh-portable`,
//!   `mesh-avx2`, `mesh-avx2fma`: the fused multiply-adds).
//!
//! Run: `cargo bench --bench element_kernels`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use tankslosh::config::VolumetricRule;
use tankslosh::element::batched_mesh::{KernelPath, MeshForceKernel};
use tankslosh::element::brick::{straight_box, BrickElement};
use tankslosh::element::fluid::{internal_forces, internal_tangent, FluidMaterial};
use tankslosh::element::iteration::{iteration_matrix, IterationTerms, IterationWorkspace};
use tankslosh::element::reference::reference_forces;
use tankslosh::element::{ElementCoordinates, ElementMatrix};

fn element(quadrature: usize) -> (BrickElement, ElementCoordinates, ElementCoordinates) {
    let size = [1.2, 0.8, 0.6];
    let e0 = straight_box(size);
    let el =
        BrickElement::new([0, 1, 2, 3, 4, 5, 6, 7], size, &e0, quadrature, true).expect("element");
    let e = e0 + ElementCoordinates::from_fn(|i, a| 0.01 * ((i * 7 + a * 3) % 5) as f64);
    let edot = ElementCoordinates::from_fn(|i, a| 0.1 * ((i + a) % 3) as f64);
    (el, e, edot)
}

fn material(rule: VolumetricRule) -> FluidMaterial {
    FluidMaterial {
        viscosity: 9.3e-4,
        bulk_modulus: 1e6,
        bulk_viscosity: 1e4,
        rule,
        shear_modulus: 10.0,
        dilatation_modulus: 0.0,
        include_viscous: false,
    }
}

fn kernels(c: &mut Criterion) {
    for quadrature in [2usize, 3, 4] {
        let (el, e, edot) = element(quadrature);
        let points = (quadrature * quadrature * quadrature) as u64;
        for rule in [VolumetricRule::Full, VolumetricRule::Reduced, VolumetricRule::MeanDilatation]
        {
            let mat = material(rule);
            let label = format!("q{quadrature}-{rule:?}");
            let mut group = c.benchmark_group("internal_force");
            group.throughput(Throughput::Elements(points * 2100));
            group.bench_function(BenchmarkId::new("fast", &label), |b| {
                b.iter(|| black_box(internal_forces(&el, &mat, black_box(&e), black_box(&edot))))
            });
            group.bench_function(BenchmarkId::new("reference", &label), |b| {
                b.iter(|| black_box(reference_forces(&el, &mat, black_box(&e), black_box(&edot))))
            });
            group.finish();
            let mut group = c.benchmark_group("tangent");
            group.throughput(Throughput::Elements(points * (61_700 + 96 * 700)));
            let mut k = Box::new(ElementMatrix::zeros());
            let mut d = Box::new(ElementMatrix::zeros());
            group.bench_function(BenchmarkId::new("fast", &label), |b| {
                b.iter(|| {
                    internal_tangent(&el, &mat, black_box(&e), black_box(&edot), &mut k, &mut d)
                })
            });
            group.finish();
            let mut group = c.benchmark_group("iteration_matrix");
            // the products run over the penalty's points: 2×2×2 for the reduced rule
            let penalty_points = if rule == VolumetricRule::Reduced { 8 } else { points };
            group.throughput(Throughput::Elements(penalty_points * 39_200));
            let mut work = IterationWorkspace::default();
            group.bench_function(BenchmarkId::new("products", &label), |b| {
                b.iter(|| {
                    iteration_matrix(
                        &el,
                        &mat,
                        black_box(&e),
                        black_box(&edot),
                        2.7e-5,
                        5.4e-3,
                        IterationTerms::PENALTY,
                        &mut k,
                        &mut work,
                    )
                })
            });
            group.finish();
        }
    }
}

/// The mesh kernel on six elements of different sizes (the default mesh has six).
fn mesh_kernel(c: &mut Criterion) {
    let sizes = [
        [1.2, 0.8, 0.6],
        [1.2, 0.7, 0.6],
        [1.2, 0.8, 0.5],
        [1.2, 0.6, 0.7],
        [1.2, 0.9, 0.6],
        [1.2, 0.8, 0.8],
    ];
    let mat = material(VolumetricRule::Full);
    {
        let quadrature = 4usize;
        let elements: Vec<BrickElement> = sizes
            .iter()
            .map(|&size| {
                BrickElement::new(
                    [0, 1, 2, 3, 4, 5, 6, 7],
                    size,
                    &straight_box(size),
                    quadrature,
                    false,
                )
                .expect("element")
            })
            .collect();
        let e: Vec<ElementCoordinates> = sizes
            .iter()
            .map(|&size| {
                straight_box(size)
                    + ElementCoordinates::from_fn(|i, a| 0.01 * ((i * 7 + a * 3) % 5) as f64)
            })
            .collect();
        let edot: Vec<ElementCoordinates> = sizes
            .iter()
            .map(|_| ElementCoordinates::from_fn(|i, a| 0.1 * ((i + a) % 3) as f64))
            .collect();
        let points = (quadrature * quadrature * quadrature) as u64;
        let mut group = c.benchmark_group("internal_force");
        group.throughput(Throughput::Elements(sizes.len() as u64 * points * 2100));
        // the path the model runs (label `mesh`), then the portable one for comparison
        for (name, path) in [
            ("mesh", KernelPath::detected()),
            ("mesh-portable", KernelPath::Portable),
            ("mesh-avx2", KernelPath::Avx2),
            ("mesh-avx2fma", KernelPath::Avx2Fma),
        ] {
            let kernel = MeshForceKernel::new(&elements, quadrature).with_path(path);
            group.bench_function(
                BenchmarkId::new(name, format!("q{quadrature}-Full-{}el", sizes.len())),
                |b| {
                    b.iter(|| {
                        black_box(kernel.internal_forces(
                            &elements,
                            &mat,
                            black_box(&e),
                            black_box(&edot),
                        ))
                    })
                },
            );
        }
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(2));
    targets = kernels, mesh_kernel
}
criterion_main!(benches);
