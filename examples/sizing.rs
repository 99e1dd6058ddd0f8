//! The FMU's cost estimate of a mesh (`tankslosh::sizing::estimate`) as one JSON line, for
//! `scripts/scaling.py`, which prints it beside the measurement.
//!
//! `cargo run --release --example sizing -- NX NY NZ`

fn main() {
    let n: Vec<usize> =
        std::env::args().skip(1).map(|s| s.parse().expect("NX NY NZ: integers")).collect();
    let [nx, ny, nz] = n[..] else { panic!("usage: sizing NX NY NZ") };
    let e = tankslosh::sizing::estimate(&tankslosh::config::MeshParameters { nx, ny, nz });
    println!(
        "{{\"unknowns\": {}, \"bandwidth\": {}, \"band\": {}, \"bytes\": {}, \
         \"factorization_flops\": {:e}, \"initialization_s\": {:e}, \"step_s\": {:e}, \
         \"fits\": {}}}",
        e.unknowns,
        e.bandwidth,
        e.band,
        e.bytes,
        e.factorization_flops,
        e.initialization_s,
        e.step_s,
        tankslosh::sizing::fits(&tankslosh::config::MeshParameters { nx, ny, nz })
    );
}
