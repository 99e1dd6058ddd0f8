//! The largest penetration of the whole liquid boundary (`output::surface`, the output
//! `contact.maxPenetration`) against an independent brute-force evaluation of the surface, on
//! a state whose boundary pokes through the wall between the contact sample points; and, in
//! a moving scene, never below the contact points' value and equal to the boundary of the VTK
//! lattice of the same density.

use nalgebra::{DMatrix, Vector3};
use tankslosh::config::SimulationConfig;
use tankslosh::element::shape::{shape_functions, ShapeGradients};
use tankslosh::element::SHAPE_FUNCTIONS;
use tankslosh::mesh::Side;
use tankslosh::model::{global_scalar, Model};
use tankslosh::output::{LiquidSampler, SurfaceSampler, SURFACE_POINTS_PER_EDGE};
use tankslosh::tank::motion::{TankInput, TankKinematics};
use tankslosh::Simulation;

/// Intervals per face edge of the brute-force grid: a multiple of the lattice's 8, so that the
/// lattice points are among the grid's.
const FINE: usize = 96;

/// Penetration of a tank-frame point into the flat-ended tank, from the geometry alone:
/// max(ρ − R, |x| − L/2, 0).
fn depth(u: &Vector3<f64>, radius: f64, half_length: f64) -> f64 {
    let rho = (u.y * u.y + u.z * u.z).sqrt();
    (rho - radius).max(u.x.abs() - half_length).max(0.0)
}

/// The brute-force surface of state x: every boundary face of every element evaluated on a
/// (FINE + 1)² grid straight from the shape functions, r = Σ_a s_a e_a (the tank at rest at
/// the origin, so the tank frame is the world). Returns the largest penetration and the
/// sampling bound h²/8 (max |∂²r/∂s²| + max |∂²r/∂t²|) of `output::surface` for the lattice
/// spacing h = 1/(SURFACE_POINTS_PER_EDGE − 1), with the second derivatives from second
/// differences on the grid (exact for the cubic edges).
fn brute_force(model: &Model, x: &DMatrix<f64>, radius: f64, half_length: f64) -> (f64, f64) {
    let mut deepest: f64 = 0.0;
    let mut bound: f64 = 0.0;
    let mut values = [0.0; SHAPE_FUNCTIONS];
    let mut gradients = ShapeGradients::zeros();
    for face in model.mesh.boundary_faces() {
        let brick = &model.elements[face.element];
        let (axis, value) = face.side.axis_and_value();
        let (s_axis, t_axis) = match face.side {
            Side::UMin | Side::UMax => (1, 2),
            Side::VMin | Side::VMax => (0, 2),
            Side::WMin | Side::WMax => (0, 1),
        };
        let mut grid = vec![Vector3::zeros(); (FINE + 1) * (FINE + 1)];
        for i in 0..=FINE {
            for j in 0..=FINE {
                let mut xi = [0.0; 3];
                xi[axis] = value;
                xi[s_axis] = i as f64 / FINE as f64;
                xi[t_axis] = j as f64 / FINE as f64;
                shape_functions(xi, brick.size, &mut values, &mut gradients);
                let mut r = Vector3::zeros();
                for (a, s) in values.iter().enumerate() {
                    let g = global_scalar(brick, a);
                    r += *s * Vector3::new(x[(0, g)], x[(1, g)], x[(2, g)]);
                }
                deepest = deepest.max(depth(&r, radius, half_length));
                grid[i * (FINE + 1) + j] = r;
            }
        }
        let at = |i: usize, j: usize| grid[i * (FINE + 1) + j];
        let step2 = (1.0 / FINE as f64).powi(2);
        let (mut rss, mut rtt): (f64, f64) = (0.0, 0.0);
        for i in 1..FINE {
            for j in 1..FINE {
                rss = rss.max(((at(i + 1, j) - 2.0 * at(i, j) + at(i - 1, j)) / step2).norm());
                rtt = rtt.max(((at(i, j + 1) - 2.0 * at(i, j) + at(i, j - 1)) / step2).norm());
            }
        }
        let h = 1.0 / (SURFACE_POINTS_PER_EDGE - 1) as f64;
        bound = bound.max(h * h / 8.0 * (rss + rtt));
    }
    (deepest, bound)
}

/// The state at rest with the end of the liquid at x = +L/2 deformed along its top edge (the
/// free surface's edge) by `edge(j, position, r_v, r_w)` at the edge's nodes j = 0…ny:
/// returns the contact points' largest penetration, the output's and the brute force's with its
/// sampling bound.
fn deformed_end(edge: impl Fn(usize, &mut f64, &mut f64, &mut f64)) -> (f64, f64, f64, f64) {
    let config = SimulationConfig::default();
    let model = Model::new(&config).expect("model");
    let (radius, half_length) = (config.tank.radius, 0.5 * config.tank.cylinder_length);
    let mut x = model.reference_state();
    let top = model.mesh.free_surface;
    let mut on_edge: Vec<(f64, usize)> = model
        .mesh
        .nodes
        .iter()
        .enumerate()
        .filter(|(_, n)| (n[0].x - half_length).abs() < 1e-9 && (n[0].z - top).abs() < 1e-9)
        .map(|(k, n)| (n[0].y, k))
        .collect();
    assert_eq!(
        on_edge.len(),
        config.mesh.ny + 1,
        "the nodes of the free surface's edge at the end"
    );
    on_edge.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (j, &(_, k)) in on_edge.iter().enumerate() {
        let (mut position, mut r_v, mut r_w) =
            (x[(0, 4 * k)], x[(0, 4 * k + 2)], x[(0, 4 * k + 3)]);
        edge(j, &mut position, &mut r_v, &mut r_w);
        (x[(0, 4 * k)], x[(0, 4 * k + 2)], x[(0, 4 * k + 3)]) = (position, r_v, r_w);
    }
    let tank = TankKinematics::at_rest(&[0.0; 6]);
    let at_contact_points =
        model.forces(&x, &DMatrix::zeros(3, model.scalar_dofs()), &tank).max_penetration;
    let surface = SurfaceSampler::new(&model, SURFACE_POINTS_PER_EDGE);
    let dense = surface.max_penetration(&model, &x, &tank, at_contact_points);
    let (brute, bound) = brute_force(&model, &x, radius, half_length);
    println!(
        "contact points {:.2} mm, dense {:.3} mm, brute force {:.3} mm, sampling bound {:.3} mm",
        1e3 * at_contact_points,
        1e3 * dense,
        1e3 * brute,
        1e3 * bound
    );
    (at_contact_points, dense, brute, bound)
}

/// The lattice is among the brute-force points: the output is never above the brute force (but
/// for round-off) and below it by at most the documented sampling bound.
fn assert_dense_matches(dense: f64, brute: f64, bound: f64) {
    assert!(dense <= brute + 1e-12, "dense {dense} above the brute force {brute}");
    assert!(
        brute - dense <= bound,
        "dense {dense} short of the brute force {brute} by more than {bound}"
    );
}

/// The edge pushed 4 cm through the end wall, the end face bending back inside just below it
/// (a steep ∂x/∂w at the edge's nodes): the contact points, the nearest of which lie 0.07 of an
/// element edge from the edge (0.83 m along the 12 m element on the free surface, 2.4 cm down
/// the end face), see little of it; the dense surface sees all of it.
#[test]
fn dense_surface_sees_an_edge_through_the_wall() {
    let push = 0.04;
    let (contact, dense, brute, bound) = deformed_end(|_, position, _, r_w| {
        *position += push;
        *r_w += 25.0 * push;
    });
    assert!(brute > 0.99 * push, "the constructed bulge: {brute} m through the wall");
    assert!(contact < 0.5 * brute, "the contact points see little of it");
    assert_dense_matches(dense, brute, bound);
    assert!(brute - dense < 0.02 * brute, "dense {dense} against brute force {brute}");
}

/// The edge's nodes left on the wall, but its slopes ∂x/∂v alternating in sign and growing in
/// size, so that between every two nodes the edge bulges out or in, with its crests off the
/// lattice points, and the end face bending back inside below the edge: the dense surface sees
/// the bulges within the sampling bound, the contact points little or nothing.
#[test]
fn dense_surface_sees_bulges_between_the_nodes() {
    let (contact, dense, brute, bound) = deformed_end(|j, _, r_v, r_w| {
        let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
        *r_v += sign * 0.3 * (1.0 + 0.7 * j as f64);
        *r_w += 2.0;
    });
    assert!(brute > 5e-3, "the constructed bulges: {brute} m through the wall");
    assert!(contact < 0.5 * brute, "the contact points see little of it");
    assert_dense_matches(dense, brute, bound);
    assert!(dense > 0.9 * brute, "dense {dense} against brute force {brute}");
}

/// The lateral paper scene driven as fmpy drives the FMU: at every communication point the
/// output is at least the contact points' value, and equals the largest penetration of the
/// boundary points of the VTK lattice of the same density (the points `output::vtk` writes,
/// tank frame) or the contact points' value, whichever is larger; somewhere it is well above
/// the contact points' value.
#[test]
fn output_is_the_boundary_of_the_vtk_lattice_in_a_moving_scene() {
    let w = std::f64::consts::PI;
    let initial = TankInput {
        velocity: Some([0.0, 0.1 * w, 0.0]),
        angular_velocity: Some([0.0; 3]),
        ..Default::default()
    };
    let config = SimulationConfig::default();
    let shape = tankslosh::tank::TankShape {
        radius: config.tank.radius,
        half_length: 0.5 * config.tank.cylinder_length,
        head_depth: config.tank.head_depth,
    };
    let mut sim = Simulation::new(config, 0.0, &initial).expect("simulation");
    let lattice = LiquidSampler::new(sim.model(), SURFACE_POINTS_PER_EDGE);
    let [di, dj, dk] = lattice.dims();
    let mut largest_ratio: f64 = 0.0;
    for k in 0..400 {
        let t = k as f64 * 0.01;
        let input = TankInput { position: [0.0, 0.1 * (w * t).sin(), 0.0], ..Default::default() };
        sim.set_input(&input).unwrap();
        sim.advance_to(t + 0.01).unwrap();
        let o = sim.outputs();
        assert!(o.max_penetration >= o.contact_penetration, "t {}", o.time);
        if k % 20 == 19 {
            let (x, v) = sim.coordinates();
            let sampled = lattice.sample(sim.model(), x, v, &sim.tank(), 1e6, sim.time());
            let mut deepest: f64 = 0.0;
            for (p, u) in sampled.points.iter().enumerate() {
                let (i, j, l) = (p / (dj * dk), (p / dk) % dj, p % dk);
                if i == 0 || j == 0 || l == 0 || i + 1 == di || j + 1 == dj || l + 1 == dk {
                    let u = Vector3::new(u[0], u[1], u[2]);
                    let mut walls = Vec::new();
                    shape.penetrations(&u, false, &mut walls);
                    deepest = walls.iter().map(|w| w.depth).fold(deepest, f64::max);
                }
            }
            let expected = deepest.max(o.contact_penetration);
            assert!(
                (o.max_penetration - expected).abs() <= 1e-12,
                "t {}: output {} against the VTK lattice's boundary {}",
                o.time,
                o.max_penetration,
                expected
            );
            largest_ratio = largest_ratio.max(o.max_penetration / o.contact_penetration);
        }
    }
    assert!(
        largest_ratio > 2.0,
        "the surface reaches further than the contact points: {largest_ratio}"
    );
}
