//! Physics checks of the solver core (issue "Liquid solver core"): the assembled tangent, the
//! liquid mass, the tank at rest, a steady lateral acceleration, and parameter errors.
//! Reference values: exact geometry (circular segment × L plus ellipsoidal caps) and the
//! momentum balance F_tank = m(g − a) of the liquid as a whole.

use nalgebra::DMatrix;
use tankslosh::config::{MeshParameters, SimulationConfig, VolumetricRule};
use tankslosh::element::iteration::IterationTerms;
use tankslosh::mesh::exact_liquid_volume;
use tankslosh::model::Model;
use tankslosh::tank::motion::{TankInput, TankKinematics};
use tankslosh::{SimError, Simulation};

fn gravity_force(sim: &Simulation) -> f64 {
    sim.outputs().mass * sim.config().gravity
}

/// The assembled tangent (internal forces and every contact, with the tank moving) agrees
/// with central differences of the assembled force.
/// A moving, rotated tank and the reference mesh placed in it, pushed 2 cm down and 1 cm
/// sideways into the wall and stretched 0.3 %, with node velocities: a state with contact,
/// pressure and strain rates on.
fn deformed_moving_state(model: &Model) -> (TankKinematics, DMatrix<f64>, DMatrix<f64>) {
    let tank = TankKinematics::from_channels(
        &[0.1, -0.05, 0.02, 0.03, 0.02, -0.04],
        &[0.2, 0.1, 0.0, 0.05, -0.02, 0.1],
    );
    let n = model.scalar_dofs();
    let mut x = model.reference_state();
    for a in 0..n {
        let p = nalgebra::Vector3::new(x[(0, a)], x[(1, a)], x[(2, a)]);
        let mut w = tank.rotation * p;
        if a % 4 == 0 {
            w += tank.position + nalgebra::Vector3::new(0.0, 0.01, -0.02);
        }
        for i in 0..3 {
            x[(i, a)] = w[i] * if a % 4 == 0 { 1.0 } else { 1.003 };
        }
    }
    let v = DMatrix::from_fn(3, n, |i, a| 0.01 * (((3 * a + i) % 7) as f64 - 3.0));
    (tank, x, v)
}

#[test]
fn assembled_tangent_matches_finite_differences() {
    // without and with the dilatation moments (k_d 3× the penalty: a wrong term shows)
    for kd in [0.0, 3e6] {
        assembled_tangent_matches_finite_differences_with(kd);
    }
}

fn assembled_tangent_matches_finite_differences_with(kd: f64) {
    let mut config =
        SimulationConfig { mesh: MeshParameters { nx: 1, ny: 1, nz: 1 }, ..Default::default() };
    config.tank.head_depth = 0.4;
    config.liquid.dilatation_modulus = kd;
    config.contact.damping = 2e4;
    config.contact.hunt_crossley = 0.3;
    config.contact.friction = 0.2;
    let model = Model::new(&config).expect("model");
    let (tank, x, v) = deformed_moving_state(&model);
    let n = model.scalar_dofs();
    let (k, c) = model.tangent(&x, &v, &tank);
    let h = 1e-7;
    let mut worst_k: f64 = 0.0;
    let mut worst_c: f64 = 0.0;
    for j in (0..3 * n).step_by(5) {
        let (a, i) = (j / 3, j % 3);
        let mut xp = x.clone();
        let mut xm = x.clone();
        xp[(i, a)] += h;
        xm[(i, a)] -= h;
        let col =
            -(model.forces(&xp, &v, &tank).total - model.forces(&xm, &v, &tank).total) / (2.0 * h);
        let exact = k.column(j);
        worst_k = worst_k
            .max((DMatrix::from_column_slice(3 * n, 1, col.as_slice()) - exact).norm() / k.norm());
        let mut vp = v.clone();
        let mut vm = v.clone();
        vp[(i, a)] += 1e-5;
        vm[(i, a)] -= 1e-5;
        let col = -(model.forces(&x, &vp, &tank).total - model.forces(&x, &vm, &tank).total) / 2e-5;
        worst_c = worst_c.max(
            (DMatrix::from_column_slice(3 * n, 1, col.as_slice()) - c.column(j)).norm() / c.norm(),
        );
    }
    assert!(worst_k < 1e-6, "kd {kd}: stiffness: worst column error {worst_k:e} of |K|");
    assert!(worst_c < 1e-6, "kd {kd}: damping: worst column error {worst_c:e} of |C|");
}

/// Liquid mass of the default tank within 0.5 % of ρ × the exact volume, flat and
/// ellipsoidal heads.
/// The implicit integrator's iteration matrix (element matrix products, one scatter)
/// equals c_M M + c_K K + c_C C assembled from the loop kernels' lean tangent, in a deformed,
/// moving state with wall contact, for each (J − 1) rule.
#[test]
fn iteration_matrix_equals_the_assembled_lean_tangent() {
    let rules = [VolumetricRule::Full, VolumetricRule::Reduced, VolumetricRule::MeanDilatation];
    for (rule, kd) in rules.into_iter().flat_map(|r| [(r, 0.0), (r, 3e6)]) {
        let mut config =
            SimulationConfig { mesh: MeshParameters { nx: 1, ny: 2, nz: 1 }, ..Default::default() };
        config.solver.volumetric_rule = rule;
        config.liquid.dilatation_modulus = kd;
        config.contact.damping = 2e4;
        config.contact.friction = 0.2;
        let model = Model::new(&config).expect("model");
        let (tank, x, v) = deformed_moving_state(&model);
        let n = model.scalar_dofs();
        let (c_m, c_k, c_c) = (0.9, 2.7e-5, 5.4e-3);
        let (k, c) = model.iteration_tangent(&x, &v, &tank);
        let mut expected = c_k * k + c_c * c;
        for a in 0..n {
            for b in 0..n {
                for i in 0..3 {
                    expected[(3 * a + i, 3 * b + i)] += c_m * model.mass.entry(a, b);
                }
            }
        }
        let got = model.iteration_matrix(&x, &v, &tank, c_m, c_k, c_c, IterationTerms::PENALTY);
        let diff = (&got - &expected).norm() / expected.norm();
        assert!(diff < 1e-12, "rule {rule:?} kd {kd}: relative difference {diff:e}");
        // at rest, with the shear stabilization, K is the exact tangent (the static solve's)
        let rest = DMatrix::zeros(3, n);
        let (exact, _) = model.tangent(&x, &rest, &tank);
        let got = model.iteration_matrix(&x, &rest, &tank, 0.0, 1.0, 0.0, IterationTerms::AT_REST);
        let diff = (&got - &exact).norm() / exact.norm();
        assert!(diff < 1e-12, "rule {rule:?} kd {kd}: static tangent differs by {diff:e}");
    }
}

/// The viscous stress is skipped for water (estimated viscous damping ratio of the first
/// sloshing mode 2νk²/ω ≈ 7e-7, below config::VISCOUS_DAMPING_THRESHOLD) and computed for a
/// heavy oil (≈ 9e-4).
#[test]
fn viscous_stress_is_computed_only_where_it_matters() {
    let water = SimulationConfig::default();
    let zeta = water.viscous_damping_estimate();
    assert!((5e-7..1e-6).contains(&zeta), "water: {zeta:e}");
    assert!(!Model::new(&water).expect("model").material.include_viscous);
    let mut oil = SimulationConfig::default();
    oil.liquid.viscosity = 1.0;
    oil.liquid.density = 900.0;
    let zeta = oil.viscous_damping_estimate();
    assert!((5e-4..2e-3).contains(&zeta), "oil: {zeta:e}");
    assert!(Model::new(&oil).expect("model").material.include_viscous);
}

#[test]
fn liquid_mass_of_the_default_tank_is_exact() {
    for head in [0.0, 0.5] {
        let mut config = SimulationConfig::default();
        config.tank.head_depth = head;
        let model = Model::new(&config).expect("model");
        let exact = config.liquid.density * exact_liquid_volume(&config.tank, config.fill_height);
        let err = (model.total_mass - exact) / exact;
        eprintln!(
            "head depth {head}: mass {:.2} kg, exact {exact:.2} kg, error {err:+.3e}",
            model.total_mass
        );
        assert!(err.abs() < 5e-3, "head depth {head}: mass error {err:e}");
    }
}

/// The default mesh at rest for 10 s: the liquid's weight on the tank, no sideways force, no
/// moment about the axis (frictionless normals pass through it), no drift, no settling.
#[test]
fn tank_at_rest_shows_no_settling_transient() {
    let mut sim = Simulation::new(SimulationConfig::default(), 0.0, &TankInput::default())
        .expect("simulation");
    let mg = gravity_force(&sim);
    let r = sim.config().tank.radius;
    let c0 = sim.outputs().centroid_world;
    eprintln!("default mesh volume error at rest: {:+.4e}", sim.outputs().volume_error);
    let mut worst_speed: f64 = 0.0;
    for step in 1..=1000 {
        sim.set_input(&TankInput::default()).unwrap();
        sim.advance_to(step as f64 * 0.01).expect("advance");
        let o = sim.outputs();
        worst_speed = worst_speed.max(o.max_relative_speed);
        assert!(
            ((-o.force_world[2]) - mg).abs() / mg < 2e-3,
            "t {}: Fz {}",
            o.time,
            o.force_world[2]
        );
        assert!(o.force_world[0].abs() < 1e-3 * mg && o.force_world[1].abs() < 1e-3 * mg);
        assert!(
            o.moment_tank[0].abs() < 1e-3 * mg * r,
            "moment about the axis {}",
            o.moment_tank[0]
        );
    }
    let c = sim.outputs().centroid_world;
    let drift = ((c[0] - c0[0]).powi(2) + (c[1] - c0[1]).powi(2) + (c[2] - c0[2]).powi(2)).sqrt();
    eprintln!(
        "at rest 10 s: centroid drift {drift:.3e} m, largest node speed {worst_speed:.3e} m/s"
    );
    assert!(drift < 1e-3, "centroid drift {drift} m");
    assert!(worst_speed < 1e-3, "largest relative node speed {worst_speed} m/s");
}

/// Adaptive steps at rest: with 0.1 s communication steps and the tank standing still, the
/// settled liquid is integrated in one step per communication interval (instead of ten of
/// solver.maxStep = 0.01 s) and stays at rest; as soon as the tank moves, the steps are
/// maxStep again.
#[test]
fn settled_liquid_at_rest_takes_long_steps() {
    let mut sim = Simulation::new(SimulationConfig::default(), 0.0, &TankInput::default())
        .expect("simulation");
    let c0 = sim.outputs().centroid_world;
    let e0 = sim.outputs().kinetic_energy + sim.outputs().potential_energy;
    for k in 1..=300 {
        sim.set_input(&TankInput::default()).unwrap();
        sim.advance_to(k as f64 * 0.1).expect("advance");
    }
    let o = sim.outputs().clone();
    let drift = (0..3).map(|i| (o.centroid_world[i] - c0[i]).powi(2)).sum::<f64>().sqrt();
    let energy_change = o.kinetic_energy + o.potential_energy - e0;
    eprintln!("30 s at rest, 0.1 s steps: {} internal steps, drift {drift:.2e} m, energy change {energy_change:.3e} J, speed {:.2e} m/s", o.steps, o.max_relative_speed);
    assert!(o.steps <= 320, "{} internal steps for 300 communication steps", o.steps);
    assert!(drift < 1e-4, "centroid drift {drift} m");
    assert!(o.max_relative_speed < 1e-3, "node speed {}", o.max_relative_speed);
    assert!(energy_change < 1e-3, "energy grew by {energy_change} J");
    // the tank starts moving: back to maxStep
    let before = o.steps;
    for k in 1..=10 {
        let t = 30.0 + k as f64 * 0.1;
        sim.set_input(&TankInput {
            position: [0.0, 0.05 * (t - 30.0).powi(2), 0.0],
            ..Default::default()
        })
        .unwrap();
        sim.advance_to(t).expect("advance");
    }
    assert_eq!(sim.outputs().steps - before, 100, "moving tank: ten steps of 0.01 s per 0.1 s");
}

/// A steady lateral acceleration of 0.1 g, ramped in over 5 s and held: averaged over whole
/// sloshing periods, the force on the tank is m(g − a) (the liquid pushes back).
#[test]
fn steady_lateral_acceleration_gives_the_momentum_balance_force() {
    let mut sim = Simulation::new(SimulationConfig::default(), 0.0, &TankInput::default())
        .expect("simulation");
    let m = sim.outputs().mass;
    let g = sim.config().gravity;
    let a_max = 0.1 * g;
    let ramp = 5.0;
    // a(t) = a_max s(t/T) with s = 3τ² − 2τ³; velocity and position by exact integration
    let velocity = |t: f64| {
        let tt = t.min(ramp);
        let tau = tt / ramp;
        let v_ramp = a_max * ramp * (tau.powi(3) - 0.5 * tau.powi(4));
        v_ramp + a_max * (t - tt)
    };
    let position = |t: f64| {
        let tt = t.min(ramp);
        let tau = tt / ramp;
        let y_ramp = a_max * ramp * ramp * (0.25 * tau.powi(4) - 0.1 * tau.powi(5));
        let v_end = a_max * ramp * 0.5;
        y_ramp + if t > ramp { v_end * (t - ramp) + 0.5 * a_max * (t - ramp).powi(2) } else { 0.0 }
    };
    let dt = 0.01;
    let period = 1.0 / 0.4905; // first transverse mode, half full (docs/method.md §6)
    let t_avg0 = ramp + 1.0;
    let t_avg1 = t_avg0 + 2.0 * period;
    let (mut fy, mut fz, mut count) = (0.0, 0.0, 0);
    let steps = (t_avg1 / dt).ceil() as usize;
    for k in 1..=steps {
        let t0 = (k - 1) as f64 * dt;
        let input = TankInput {
            position: [0.0, position(t0), 0.0],
            velocity: Some([0.0, velocity(t0), 0.0]),
            angular_velocity: Some([0.0; 3]),
            ..Default::default()
        };
        sim.set_input(&input).unwrap();
        let t = k as f64 * dt;
        sim.advance_to(t).expect("advance");
        if t > t_avg0 && t <= t_avg1 + 1e-9 {
            let o = sim.outputs();
            fy += o.force_world[1];
            fz += o.force_world[2];
            count += 1;
        }
    }
    let (fy, fz) = (fy / count as f64, fz / count as f64);
    let (ey, ez) = (-m * a_max, -m * g);
    let err = ((fy - ey).powi(2) + (fz - ez).powi(2)).sqrt() / (ey * ey + ez * ez).sqrt();
    eprintln!("mean force over two periods: Fy {fy:.1} N (expected {ey:.1}), Fz {fz:.1} N (expected {ez:.1}), error {err:.3e}");
    assert!(err < 0.01, "relative error of the mean force {err}");
}

/// Every invalid parameter gives an error that names it and its allowed range.
#[test]
fn invalid_parameters_are_named_with_their_range() {
    type Edit = fn(&mut SimulationConfig);
    let cases: [(&str, Edit); 14] = [
        ("fill.height", |c| c.fill_height = 0.0),
        ("fill.height", |c| c.fill_height = 2.8),
        ("tank.radius", |c| c.tank.radius = 0.0),
        ("tank.length", |c| c.tank.cylinder_length = -1.0),
        ("tank.headDepth", |c| c.tank.head_depth = -0.1),
        ("liquid.density", |c| c.liquid.density = 0.0),
        ("liquid.bulkModulus", |c| c.liquid.bulk_modulus = -1.0),
        ("liquid.bulkViscosity", |c| c.liquid.bulk_viscosity = f64::NAN),
        ("contact.stiffness", |c| c.contact.stiffness = 0.0),
        ("mesh.nx", |c| c.mesh.nx = 0),
        ("mesh.ny", |c| c.mesh.ny = 33),
        ("solver.maxStep", |c| c.solver.max_step = f64::INFINITY),
        ("gravity", |c| c.gravity = f64::NAN),
        ("liquid.viscosity", |c| c.liquid.viscosity = -1e-3),
    ];
    for (name, edit) in cases {
        let mut config = SimulationConfig::default();
        edit(&mut config);
        match Simulation::new(config, 0.0, &TankInput::default()) {
            Err(SimError::Parameter(e)) => {
                assert_eq!(e.name, name);
                let text = e.to_string();
                assert!(text.contains(name) && text.contains("allowed"), "{text}");
            }
            Err(other) => panic!("{name}: wrong error {other}"),
            Ok(_) => panic!("{name}: accepted"),
        }
    }
    let bad_input = TankInput { position: [f64::NAN, 0.0, 0.0], ..Default::default() };
    assert!(matches!(
        Simulation::new(SimulationConfig::default(), 0.0, &bad_input),
        Err(SimError::Input { name: "position[0]", .. })
    ));
}

/// The reduced and mean-dilatation rules leave modes of the elements without stiffness, and the
/// static solve settles into folded elements: the simulation is refused with the quantity, its
/// limit and the parameter to change, not started (its first step would fail, blaming the
/// tank's motion). The default rule's rest state is valid.
#[test]
fn a_rest_state_with_folded_elements_is_refused() {
    for rule in [VolumetricRule::Reduced, VolumetricRule::MeanDilatation] {
        let mut config =
            SimulationConfig { mesh: MeshParameters { nx: 1, ny: 1, nz: 1 }, ..Default::default() };
        config.solver.volumetric_rule = rule;
        match Simulation::new(config, 0.0, &TankInput::default()) {
            Err(e @ SimError::InvalidRestState { .. }) => {
                let text = e.to_string();
                assert!(text.contains("min_jacobian = -"), "{text}");
                assert!(
                    text.contains(&format!("solver.volumetricRule = {}", rule.code())),
                    "{text}"
                );
            }
            Err(other) => panic!("{rule:?}: wrong error {other}"),
            Ok(sim) => panic!("{rule:?}: accepted, min J {}", sim.outputs().min_jacobian),
        }
    }
    let config =
        SimulationConfig { mesh: MeshParameters { nx: 1, ny: 1, nz: 1 }, ..Default::default() };
    let sim = Simulation::new(config, 0.0, &TankInput::default()).expect("the default rule");
    assert!(sim.outputs().min_jacobian > 0.98, "{}", sim.outputs().min_jacobian);
}

/// A state restored into a second simulation continues bit-identically: the default liquid,
/// with the dilatation moments, whose stiffness the integrator takes from each step's state
/// (`integrator::low_rank`) on the matrix it rebuilds from the saved anchor, and with the
/// Newton iteration in double precision without secant updates (`solver.singlePrecision`,
/// `solver.secantUpdates`), whose matrix is rebuilt in double precision.
#[test]
fn restored_state_continues_bit_identically() {
    for kd in [0.0, 2.2e9] {
        restored_state_continues_bit_identically_with(kd, true);
    }
    restored_state_continues_bit_identically_with(0.0, false);
}

fn restored_state_continues_bit_identically_with(kd: f64, shortcuts: bool) {
    let mut config =
        SimulationConfig { mesh: MeshParameters { nx: 1, ny: 1, nz: 1 }, ..Default::default() };
    config.liquid.dilatation_modulus = kd;
    config.solver.single_precision = shortcuts;
    config.solver.secant_updates = shortcuts;
    let run = |sim: &mut Simulation, from: usize, to: usize| {
        for k in from..to {
            let t0 = k as f64 * 0.01;
            let y = 0.1 * (std::f64::consts::PI * t0).sin();
            sim.set_input(&TankInput { position: [0.0, y, 0.0], ..Default::default() }).unwrap();
            sim.advance_to((k + 1) as f64 * 0.01).unwrap();
        }
    };
    let mut a = Simulation::new(config.clone(), 0.0, &TankInput::default()).unwrap();
    run(&mut a, 0, 30);
    let saved = a.state();
    run(&mut a, 30, 60);
    let mut b = Simulation::new(config, 0.0, &TankInput::default()).unwrap();
    b.set_state(&saved).unwrap();
    run(&mut b, 30, 60);
    assert!(
        a.state() == b.state(),
        "k_d {kd}, shortcuts {shortcuts}: the restored run differs from the original"
    );
}

/// The default step and mesh leave the pressure's geometric stiffness out of the Newton
/// matrix (its share of the mass term below 1 %), a 0.04 s step keeps it.
#[test]
fn geometric_stiffness_is_left_out_only_where_negligible() {
    use tankslosh::integrator::implicit::GeneralizedAlpha;
    use tankslosh::integrator::liquid::GEOMETRIC_STIFFNESS_SHARE;
    let model = Model::new(&SimulationConfig::default()).unwrap();
    let ga = GeneralizedAlpha::new(0.8);
    let share = |h: f64| {
        (1.0 - ga.alpha_f) * ga.beta * h * h * model.geometric_stiffness_scale()
            / (1.0 - ga.alpha_m)
    };
    assert!(share(0.01) < GEOMETRIC_STIFFNESS_SHARE, "10 ms: {}", share(0.01));
    assert!(share(0.04) > GEOMETRIC_STIFFNESS_SHARE, "40 ms: {}", share(0.04));
}

/// Without damping or friction and with the liquid at rest relative to nothing (Ẋ = 0), Q is
/// conservative: Q = −∂E/∂X with E the potential energy (gravity, penalty with the shear
/// stabilization, contact), by central differences in a deformed state pressed into the wall.
#[test]
fn assembled_forces_are_the_gradient_of_the_potential_energy() {
    for kd in [0.0, 3e6] {
        assembled_forces_are_the_gradient_of_the_potential_energy_with(kd);
    }
}

fn assembled_forces_are_the_gradient_of_the_potential_energy_with(kd: f64) {
    let mut config =
        SimulationConfig { mesh: MeshParameters { nx: 1, ny: 1, nz: 1 }, ..Default::default() };
    config.tank.head_depth = 0.4;
    config.liquid.dilatation_modulus = kd;
    let model = Model::new(&config).expect("model");
    let (tank, x, _) = deformed_moving_state(&model);
    let n = model.scalar_dofs();
    let v = DMatrix::zeros(3, n);
    let energy = |x: &DMatrix<f64>| {
        let eval = model.forces(x, &v, &tank);
        -model.gravity.dot(&model.centroid(x)) * model.total_mass
            + eval.penalty_energy
            + eval.contact_energy
    };
    let eval = model.forces(&x, &v, &tank);
    assert!(eval.max_penetration > 1e-3, "the state is in contact");
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for j in (0..3 * n).step_by(3) {
        let (a, i) = (j / 3, (j / 3 + j) % 3);
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[(i, a)] += h;
        xm[(i, a)] -= h;
        let gradient = (energy(&xp) - energy(&xm)) / (2.0 * h);
        worst = worst.max((eval.total[(i, a)] + gradient).abs());
    }
    let scale = eval.total.amax();
    assert!(worst < 1e-6 * scale, "kd {kd}: worst |Q + ∂E/∂X| {worst:e} against |Q| {scale:e}");
}

/// The mass matrix gives a rigid translation V the liquid's mass: momentum m V, kinetic
/// energy ½ m |V|²; `accelerations` inverts it.
#[test]
fn mass_matrix_gives_a_rigid_translation_the_liquid_mass() {
    let model = Model::new(&SimulationConfig::default()).expect("model");
    let n = model.scalar_dofs();
    let velocity = nalgebra::Vector3::new(0.3, -1.2, 0.7);
    let v = DMatrix::from_fn(3, n, |i, a| if a % 4 == 0 { velocity[i] } else { 0.0 });
    let m = model.total_mass;
    let p = model.momentum(&v);
    assert!((p - m * velocity).norm() < 1e-12 * m * velocity.norm(), "momentum {p}");
    let ke = model.kinetic_energy(&v);
    let exact = 0.5 * m * velocity.norm_squared();
    assert!((ke / exact - 1.0).abs() < 1e-12, "kinetic energy {ke} against {exact}");
    let a = DMatrix::from_fn(3, n, |i, k| ((3 * k + i) % 5) as f64 - 2.0);
    let back = model.accelerations(&model.mass.multiply_components(&a));
    assert!((&back - &a).amax() < 1e-9 * a.amax(), "M⁻¹ M a differs by {}", (&back - &a).amax());
}
