//! The configuration: defaults, ranges at their bounds, the integer codes of the enum
//! parameters, and the viscous damping estimate against its closed form.

use tankslosh::config::{
    IntegratorKind, SimulationConfig, VolumetricRule, MAX_ELEMENTS_PER_DIRECTION,
    MAX_ELEMENTS_TOTAL,
};

type Edit = fn(&mut SimulationConfig);

fn verdict(edit: Edit) -> Result<(), &'static str> {
    let mut config = SimulationConfig::default();
    edit(&mut config);
    config.validate().map_err(|e| e.name)
}

#[test]
fn the_defaults_are_valid() {
    assert_eq!(SimulationConfig::default().validate(), Ok(()));
}

/// Each range accepts its bounds where they are inclusive and refuses the first value
/// beyond, naming the parameter.
#[test]
fn ranges_hold_at_their_bounds() {
    let accepted: [Edit; 10] = [
        |c| c.solver.rho_infinity = 0.0,
        |c| c.solver.rho_infinity = 1.0,
        |c| c.solver.explicit_safety = 1.0,
        |c| c.solver.max_step = 1e-6,
        |c| c.solver.max_step = 1.0,
        |c| c.solver.quadrature = 2,
        |c| c.contact.points_per_edge = 8,
        |c| c.tank.cylinder_length = 1e-9,
        |c| c.gravity = 0.0,
        |c| c.mesh.nx = MAX_ELEMENTS_PER_DIRECTION,
    ];
    for (i, edit) in accepted.iter().enumerate() {
        assert_eq!(verdict(*edit), Ok(()), "accepted case {i}");
    }
    let refused: [(&str, Edit); 12] = [
        ("solver.rhoInfinity", |c| c.solver.rho_infinity = 1.0 + 1e-12),
        ("solver.rhoInfinity", |c| c.solver.rho_infinity = -1e-12),
        ("solver.explicitSafety", |c| c.solver.explicit_safety = 0.0),
        ("solver.newtonTolerance", |c| c.solver.newton_tolerance = 1.0),
        ("solver.maxStep", |c| c.solver.max_step = 0.9e-6),
        ("solver.quadrature", |c| c.solver.quadrature = 5),
        ("solver.viscousThreshold", |c| c.solver.viscous_threshold = -1e-9),
        ("contact.pointsPerEdge", |c| c.contact.points_per_edge = 0),
        ("contact.frictionSlipSpeed", |c| c.contact.friction_slip_speed = 0.0),
        ("tank.length", |c| {
            c.tank.cylinder_length = 0.0;
            c.tank.head_depth = 0.0
        }),
        ("mesh.nz", |c| c.mesh.nz = MAX_ELEMENTS_PER_DIRECTION + 1),
        ("mesh.nx", |c| {
            c.mesh.nx = 32;
            c.mesh.ny = 32;
            c.mesh.nz = MAX_ELEMENTS_TOTAL / 1024 + 1
        }),
    ];
    for (name, edit) in refused {
        assert_eq!(verdict(edit), Err(name));
    }
}

/// A tank of heads only (no cylinder) is a valid tank.
#[test]
fn a_tank_of_heads_only_is_valid() {
    assert_eq!(
        verdict(|c| {
            c.tank.cylinder_length = 0.0;
            c.tank.head_depth = 1.0
        }),
        Ok(())
    );
}

/// The integer codes of the FMI parameters solver.method and solver.volumetricRule map back
/// to their variants, and no other integer maps to one.
#[test]
fn enum_codes_round_trip() {
    for kind in [IntegratorKind::Explicit, IntegratorKind::Implicit] {
        assert_eq!(IntegratorKind::from_code(kind.code()), Some(kind));
    }
    for rule in [VolumetricRule::Full, VolumetricRule::Reduced, VolumetricRule::MeanDilatation] {
        assert_eq!(VolumetricRule::from_code(rule.code()), Some(rule));
    }
    for code in [-1, 0, 3, 4, i32::MAX] {
        assert_eq!(IntegratorKind::from_code(code), None, "{code}");
    }
    for code in [-1, 0, 4, i32::MIN] {
        assert_eq!(VolumetricRule::from_code(code), None, "{code}");
    }
}

/// ζ = 2νk²/ω with k = π/(2R), ω² = g k tanh(k h): the decay rate of a linear gravity wave.
#[test]
fn viscous_damping_estimate_is_the_closed_form() {
    let mut c = SimulationConfig::default();
    c.tank.radius = 2.0;
    c.fill_height = 1.0;
    c.liquid.viscosity = 0.5;
    c.liquid.density = 800.0;
    let k = std::f64::consts::PI / 4.0;
    let omega = (9.81 * k * (k * 1.0f64).tanh()).sqrt();
    let exact = 2.0 * (0.5 / 800.0) * k * k / omega;
    let got = c.viscous_damping_estimate();
    assert!((got / exact - 1.0).abs() < 1e-14, "{got} against {exact}");
}
