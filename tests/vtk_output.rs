//! VTK output of the liquid: the sampled mesh has the expected size, finite data, and
//! the volume of the liquid; the files are well-formed XML with consistent counts; the series
//! writes its snapshots at the right times.

use std::collections::BTreeMap;
use std::path::PathBuf;
use tankslosh::config::{MeshParameters, SimulationConfig};
use tankslosh::output::sample::hexahedron_volume;
use tankslosh::output::series::{snapshot_file, COLLECTION_FILE, TANK_FILE};
use tankslosh::output::vtk::{tank_surface, PART_CYLINDER};
use tankslosh::output::{LiquidSampler, OutputSettings, SnapshotSeries};
use tankslosh::tank::motion::TankInput;
use tankslosh::Simulation;

fn simulation(counts: [usize; 3], head_depth: f64, input: &TankInput) -> Simulation {
    let mut config = SimulationConfig {
        mesh: MeshParameters { nx: counts[0], ny: counts[1], nz: counts[2] },
        ..Default::default()
    };
    config.tank.head_depth = head_depth;
    Simulation::new(config, 0.0, input).expect("simulation")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tankslosh-vtk-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Sum of the hexahedra against ∫J dV0 (the simulation's volume): the polygonal sampling of
/// the curved boundary loses a little, ~(edge angle)²/12 per boundary segment.
#[test]
fn sampled_volume_matches_the_liquid_volume() {
    let input =
        TankInput { position: [0.3, -0.2, 0.1], angles: [0.02, 0.01, 0.03], ..Default::default() };
    for (counts, head, n, tolerance) in [
        ([2, 2, 2], 0.0, 5, 0.005),
        ([2, 2, 2], 0.0, 6, 0.003),
        ([1, 1, 1], 0.0, 9, 0.005),
        ([1, 1, 1], 0.0, 3, 0.08),
        ([1, 1, 1], 0.0, 16, 0.0015),
        ([2, 2, 2], 0.5, 5, 0.01),
    ] {
        let sim = simulation(counts, head, &input);
        let sampler = LiquidSampler::new(sim.model(), n);
        let (x, v) = sim.coordinates();
        let liquid = sampler.sample(
            sim.model(),
            x,
            v,
            &sim.tank(),
            sim.config().liquid.bulk_modulus,
            sim.time(),
        );
        let volume = liquid.volume(&sampler);
        let exact = sim.outputs().volume;
        let reference = sim.outputs().mass / sim.config().liquid.density;
        let rel = volume / exact - 1.0;
        println!(
            "mesh {counts:?} heads {head} n {n}: sampled {volume:.5} m3, liquid.volume {exact:.5} ({rel:+.4}), mass/density {reference:.5} ({:+.4})",
            volume / reference - 1.0
        );
        assert!(rel.abs() < tolerance, "{counts:?} n {n}: {rel}");
        assert!(rel < 0.0, "inscribed polygons lose volume");
        // sizes
        let dims = counts.map(|c| c * (n - 1) + 1);
        assert_eq!(sampler.point_count(), dims.iter().product::<usize>());
        assert_eq!(sampler.cell_count(), counts.iter().product::<usize>() * (n - 1).pow(3));
        assert_eq!(liquid.points.len(), sampler.point_count());
        let (jmin, jmax) =
            liquid.jacobian.iter().fold((f64::MAX, f64::MIN), |(a, b), &j| (a.min(j), b.max(j)));
        let worst = (0..liquid.points.len())
            .min_by(|&a, &b| liquid.jacobian[a].total_cmp(&liquid.jacobian[b]))
            .unwrap();
        println!("  J in [{jmin:.4}, {jmax:.4}], min at {:?} (lattice dims {:?}), min J quadrature {:.4}", liquid.points[worst], sampler.dims(), sim.outputs().min_jacobian);
        // finite data, J near 1 (penalty compression), every cell positive
        for (i, p) in liquid.points.iter().enumerate() {
            assert!(p
                .iter()
                .chain(&liquid.velocity[i])
                .chain(&liquid.relative_velocity[i])
                .all(|x| x.is_finite()));
            assert!(
                liquid.jacobian[i].is_finite() && liquid.jacobian[i] > 0.0,
                "J = {}",
                liquid.jacobian[i]
            );
            assert!(
                (liquid.pressure[i]
                    + sim.config().liquid.bulk_modulus * (liquid.jacobian[i] - 1.0))
                    .abs()
                    < 1e-6
            );
            // at rest relative to the tank
            assert!(liquid.relative_velocity[i].iter().all(|u| u.abs() < 1e-6));
        }
        for c in 0..sampler.cell_count() {
            assert!(
                hexahedron_volume(&sampler.cell(c).map(|i| liquid.points[i])) > 0.0,
                "cell {c}"
            );
        }
        // tank frame: inside the cylinder, under the free surface (plus the contact penetration)
        let r = sim.config().tank.radius;
        for p in &liquid.points {
            assert!((p[1] * p[1] + p[2] * p[2]).sqrt() < r + 0.01, "{p:?}");
            assert!(p[2] < sim.config().fill_height - r + 0.12, "{p:?}"); // level in the world: tilted by roll and pitch
        }
        // the pressure at the bottom is about rho g h (+ the contact layer)
        let bottom =
            liquid.points.iter().enumerate().min_by(|a, b| a.1[2].total_cmp(&b.1[2])).unwrap().0;
        let rgh = sim.config().liquid.density * sim.config().gravity * sim.config().fill_height;
        println!("  bottom pressure {:.0} Pa, rho g h {:.0} Pa", liquid.pressure[bottom], rgh);
    }
}

#[test]
fn hexahedron_volume_is_exact_for_a_sheared_box() {
    let c = [
        [0., 0., 0.],
        [2., 0., 0.],
        [2.5, 1., 0.],
        [0.5, 1., 0.],
        [0., 0., 3.],
        [2., 0., 3.],
        [2.5, 1., 3.],
        [0.5, 1., 3.],
    ];
    assert!((hexahedron_volume(&c) - 6.0).abs() < 1e-12);
}

#[test]
fn tank_surface_is_closed_and_outward() {
    for head in [0.0, 0.6] {
        let shape = tankslosh::tank::TankShape { radius: 1.4, half_length: 6.0, head_depth: head };
        let s = tank_surface(&shape);
        // closed: every edge is shared by exactly two cells, in opposite directions
        let mut edges: BTreeMap<(usize, usize), i32> = BTreeMap::new();
        for cell in &s.cells {
            for i in 0..cell.len() {
                let (a, b) = (cell[i], cell[(i + 1) % cell.len()]);
                *edges.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
            }
        }
        assert!(edges.values().all(|&n| n == 0), "every edge used once in each direction");
        // enclosed volume by the divergence theorem (fan triangulation of each cell)
        let mut volume = 0.0;
        for cell in &s.cells {
            let p0 = s.points[cell[0]];
            for i in 1..cell.len() - 1 {
                let (p1, p2) = (s.points[cell[i]], s.points[cell[i + 1]]);
                volume += (p0[0] * (p1[1] * p2[2] - p1[2] * p2[1])
                    - p0[1] * (p1[0] * p2[2] - p1[2] * p2[0])
                    + p0[2] * (p1[0] * p2[1] - p1[1] * p2[0]))
                    / 6.0;
            }
        }
        let exact = std::f64::consts::PI * 1.4 * 1.4 * (12.0 + 4.0 / 3.0 * head);
        assert!((volume / exact - 1.0).abs() < 0.01, "{volume} vs {exact}");
        assert!(volume > 0.0, "outward normals");
        assert!(s.parts.iter().filter(|&&p| p == PART_CYLINDER).count() == 72 * 24);
    }
}

/// Reads an XML file and counts elements and DataArray sizes.
fn parse_vtu(path: &std::path::Path) -> (usize, usize, BTreeMap<String, Vec<f64>>) {
    use quick_xml::events::Event;
    let text = std::fs::read_to_string(path).unwrap();
    let mut reader = quick_xml::Reader::from_str(&text);
    let (mut points, mut cells) = (0, 0);
    let mut arrays = BTreeMap::new();
    let mut current: Option<String> = None;
    let mut unnamed = 0;
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let attr = |key: &str| {
                    e.attributes()
                        .flatten()
                        .find(|a| a.key.as_ref() == key)
                        .map(|a| a.value.to_string())
                };
                match e.name().as_ref() {
                    "Piece" => {
                        points = attr("NumberOfPoints").unwrap().parse().unwrap();
                        cells = attr("NumberOfCells").unwrap().parse().unwrap();
                    }
                    "DataArray" => {
                        current = Some(attr("Name").unwrap_or_else(|| {
                            unnamed += 1;
                            format!("unnamed{unnamed}")
                        }))
                    }
                    _ => {}
                }
            }
            Event::Text(t) => {
                if let Some(name) = current.take() {
                    let text = t.as_ref().to_string();
                    let values: Vec<f64> =
                        text.split_whitespace().map(|w| w.parse().expect("number")).collect();
                    arrays.insert(name, values);
                }
            }
            Event::End(_) => current = None,
            Event::Eof => break,
            _ => {}
        }
    }
    (points, cells, arrays)
}

#[test]
fn series_writes_snapshots_at_the_interval_and_a_readable_collection() {
    let dir = temp_dir("series");
    let mut sim = simulation([1, 1, 1], 0.0, &TankInput::default());
    let settings = OutputSettings { directory: dir.clone(), interval: 0.05, points_per_edge: 4 };
    let mut series = SnapshotSeries::start(settings, &sim).expect("start");
    let h = 0.02;
    let mut written = Vec::new();
    let mut saved = None;
    for step in 1..=10 {
        let t = step as f64 * h;
        sim.set_input(&TankInput { position: [0.0, 0.05 * t, 0.0], ..Default::default() }).unwrap();
        sim.advance_to(t).unwrap();
        if series.after_step(&sim).unwrap() {
            written.push(t);
        }
        if step == 6 {
            saved = Some(sim.state());
        }
    }
    // multiples 0.05, 0.10, …: first communication points at or after them
    let expect = [0.06, 0.10, 0.16, 0.20];
    assert_eq!(written.len(), expect.len(), "{written:?}");
    for (w, e) in written.iter().zip(expect) {
        assert!((w - e).abs() < 1e-9, "{written:?}");
    }
    assert_eq!(series.entries().len(), 5);
    assert!(dir.join(TANK_FILE).is_file());
    for i in 0..5 {
        let (points, cells, arrays) = parse_vtu(&dir.join(snapshot_file(i)));
        assert_eq!(points, 4 * 4 * 4);
        assert_eq!(cells, 27);
        assert_eq!(arrays["velocity"].len(), 3 * points);
        assert_eq!(arrays["J"].len(), points);
        assert_eq!(arrays["pressure"].len(), points);
        assert_eq!(arrays["connectivity"].len(), 8 * cells);
        assert_eq!(arrays["types"], vec![12.0; cells]);
        assert_eq!(arrays["TimeValue"].len(), 1);
        assert!(arrays.values().flatten().all(|x| x.is_finite()));
    }
    let pvd = std::fs::read_to_string(dir.join(COLLECTION_FILE)).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 5);
    assert!(pvd.contains("timestep=\"0.0\"") && pvd.contains(&snapshot_file(4)));
    // a rewind to t = 0.12 keeps the snapshots up to it; the next one is at 0.16 again
    sim.set_state(&saved.unwrap()).unwrap();
    series.rewind(&sim).unwrap();
    assert_eq!(series.entries().len(), 3);
    for step in 7..=8 {
        sim.advance_to(step as f64 * h).unwrap();
        assert_eq!(series.after_step(&sim).unwrap(), step == 8);
    }
    assert_eq!(series.entries().len(), 4);
    assert_eq!(series.entries()[3].1, snapshot_file(3));
    let pvd = std::fs::read_to_string(dir.join(COLLECTION_FILE)).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 4);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Repeated snapshots of the default mesh at the default sampling are written whole: every
/// file of the series exists, the snapshots of one state have the same size, and the collection
/// lists them all.
#[test]
fn repeated_snapshots_of_the_default_mesh_are_written() {
    let dir = temp_dir("repeat");
    let sim = simulation([2, 2, 2], 0.0, &TankInput::default());
    let settings = OutputSettings { directory: dir.clone(), interval: 0.1, points_per_edge: 6 };
    let mut series = SnapshotSeries::start(settings, &sim).expect("start");
    let repeats = 20;
    for _ in 0..repeats {
        series.write_snapshot(&sim).unwrap();
    }
    let size = |i: usize| std::fs::metadata(dir.join(snapshot_file(i))).unwrap().len();
    assert!(size(0) > 0);
    for i in 1..=repeats {
        assert_eq!(size(i), size(0), "snapshot {i} of the same state");
    }
    assert!(std::fs::metadata(dir.join(TANK_FILE)).unwrap().len() > 0);
    let pvd = std::fs::read_to_string(dir.join(COLLECTION_FILE)).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), repeats + 1);
    let _ = std::fs::remove_dir_all(&dir);
}
