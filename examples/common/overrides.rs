//! Parameter overrides from the environment, shared by the probing examples: TS_K (bulk
//! modulus), TS_KD (dilatation modulus), TS_C (bulk viscosity), TS_KC (contact stiffness),
//! TS_HC (Hunt–Crossley χ), TS_CD (contact damping C), TS_G (shear stabilization), TS_RHO (ρ∞), TS_H (fill height),
//! TS_A (head depth), TS_MAXSTEP, TS_TOL (Newton tolerance), TS_PPE (contact points per edge),
//! TS_MESH ("nx,ny,nz"), TS_REUSE (0: form and factorize the iteration matrix at every step),
//! TS_SINGLE (0: factorize and solve in double precision), TS_SECANT (0: no secant updates),
//! TS_PREDICT (0: evaluate every accepted Newton iterate),
//! TS_RULE (the code of `solver.volumetricRule`).

use nalgebra::DMatrix;
use tankslosh::config::{MeshParameters, SimulationConfig};
use tankslosh::integrator::statics::{hydrostatic_equilibrium, StaticSolve};
use tankslosh::model::Model;
use tankslosh::tank::motion::TankKinematics;

/// The model of the environment's configuration, the tank at rest at the origin, and the
/// liquid's hydrostatic state there with the solve's report.
#[allow(dead_code, reason = "the examples that probe a settled model use it, the others not")]
pub fn settled_model() -> (Model, TankKinematics, DMatrix<f64>, StaticSolve) {
    let model = Model::new(&config_from_env()).expect("model");
    let tank = TankKinematics::at_rest(&[0.0; 6]);
    let mut x = model.reference_state();
    let solve = hydrostatic_equilibrium(&model, &mut x, &tank, 1e-10).expect("memory");
    (model, tank, x, solve)
}

/// A number from the environment variable `name`, if it is set.
pub fn env(name: &str) -> Option<f64> {
    std::env::var(name).ok().map(|s| s.parse().unwrap_or_else(|_| panic!("{name}: a number")))
}

/// The default configuration with the environment's overrides applied.
pub fn config_from_env() -> SimulationConfig {
    let mut c = SimulationConfig::default();
    let reals: [(&str, &mut f64); 12] = [
        ("TS_KD", &mut c.liquid.dilatation_modulus),
        ("TS_K", &mut c.liquid.bulk_modulus),
        ("TS_C", &mut c.liquid.bulk_viscosity),
        ("TS_KC", &mut c.contact.stiffness),
        ("TS_HC", &mut c.contact.hunt_crossley),
        ("TS_CD", &mut c.contact.damping),
        ("TS_G", &mut c.liquid.shear_stabilization),
        ("TS_RHO", &mut c.solver.rho_infinity),
        ("TS_H", &mut c.fill_height),
        ("TS_A", &mut c.tank.head_depth),
        ("TS_MAXSTEP", &mut c.solver.max_step),
        ("TS_TOL", &mut c.solver.newton_tolerance),
    ];
    for (name, field) in reals {
        if let Some(v) = env(name) {
            *field = v;
        }
    }
    if let Some(p) = env("TS_PPE") {
        c.contact.points_per_edge = p as usize;
    }
    if let Some(r) = env("TS_REUSE") {
        c.solver.jacobian_reuse = r != 0.0;
    }
    if let Some(r) = env("TS_SINGLE") {
        c.solver.single_precision = r != 0.0;
    }
    if let Some(r) = env("TS_SECANT") {
        c.solver.secant_updates = r != 0.0;
    }
    if let Some(r) = env("TS_PREDICT") {
        c.solver.predicted_convergence = r != 0.0;
    }
    if let Some(code) = env("TS_RULE") {
        c.solver.volumetric_rule = tankslosh::config::VolumetricRule::from_code(code as i32)
            .expect("TS_RULE: a volumetric rule code");
    }
    if let Ok(m) = std::env::var("TS_MESH") {
        let n: Vec<usize> = m.split(',').map(|s| s.parse().expect("TS_MESH: nx,ny,nz")).collect();
        c.mesh = MeshParameters { nx: n[0], ny: n[1], nz: n[2] };
    }
    c
}
