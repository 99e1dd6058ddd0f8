//! The liquid's hydrostatic rest state relative to the tank, solved once per configuration in a
//! process.
//!
//! Before t = 0 the liquid is brought to rest in the tank at its initial orientation by the
//! static solve of [`crate::integrator::statics`]: Q(X, 0) = 0 for the penalty liquid in the
//! penalty walls. The solve runs with the tank at rest at the origin of the world, and the state
//! found is then moved to the tank's initial position R₀: the walls' forces depend on
//! positions only through r − R ([`crate::tank`]), the elements' through F = ē ∇s, which a
//! translation leaves unchanged (Σ ∇s_a = 0 over the position functions), and gravity on none,
//! so the moved state is the equilibrium there to rounding.
//!
//! The solve is deterministic: the same configuration and the same initial orientation give the
//! same state to the bit. So the state is kept, for the later instances of the process with
//! both equal (the cars of a train with one wagon type and fill, the runs of a parameter study
//! that vary only the motion): [`KEPT_STATES`] of them, the oldest given up first. A kept state
//! is the one a fresh solve would find, so results do not depend on what ran before. The FMI
//! library frees them when it is unloaded on Linux ([`forget`]); elsewhere they stay until the
//! process ends.

use crate::config::SimulationConfig;
use crate::integrator::statics::{hydrostatic_equilibrium, StaticSolve};
use crate::model::Model;
use crate::simulation::SimError;
use crate::tank::motion::TankKinematics;
use nalgebra::DMatrix;
use std::sync::Mutex;

/// Rest states kept per process (a 1×3×2 mesh's is 2.3 KB, an 8×8×8 mesh's 70 KB).
pub const KEPT_STATES: usize = 8;

/// A rest state: the configuration and initial orientation it belongs to, written exactly.
struct Kept {
    key: String,
    x: DMatrix<f64>,
    iterations: usize,
}

static KEPT: Mutex<Vec<Kept>> = Mutex::new(Vec::new());

/// Frees every kept state (the FMI library does when it is unloaded). Skipped while another
/// thread holds them (a process exiting mid-initialization).
pub fn forget() {
    if let Ok(mut kept) = KEPT.try_lock() {
        kept.clear();
        kept.shrink_to_fit();
    }
}

/// The key of a configuration and an initial orientation (roll, pitch, yaw): the configuration
/// as JSON (every number written so that it reads back to the bit) and the angles' bits.
fn key(config: &SimulationConfig, angles: &[f64; 3]) -> String {
    let written = serde_json::to_string(config).expect("a configuration serializes");
    let bits = angles.map(f64::to_bits);
    format!("{written}|{bits:?}")
}

/// The rest state of `model` (built from `config`) in the tank at rest at the origin with the
/// orientation of `tank` (its position and rates are not read), from the start `x0` (the
/// reference geometry placed in that orientation), and the static solve's iterations (those of
/// the solve that found it, also when it is kept). The dilatation moments' stiffness is switched
/// on only after the equilibrium without it (which converges at every penalty k): it then only
/// decompresses each element's linear dilatation, a stiff but well-conditioned correction.
pub fn rest_state(
    config: &SimulationConfig,
    model: &Model,
    tank: &TankKinematics,
    angles: &[f64; 3],
    x0: DMatrix<f64>,
) -> Result<(DMatrix<f64>, usize), SimError> {
    let key = key(config, angles);
    let kept = KEPT.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some(k) = kept.iter().find(|k| k.key == key) {
        return Ok((k.x.clone(), k.iterations));
    }
    drop(kept);
    let at_origin = TankKinematics { position: nalgebra::Vector3::zeros(), ..tank.clone() };
    let mut x = x0;
    let mut iterations = 0;
    let out_of_memory = |e: crate::linalg::OutOfMemory| SimError::OutOfMemory { bytes: e.bytes };
    if config.liquid.dilatation_modulus > 0.0 {
        let mut soft = config.clone();
        soft.liquid.dilatation_modulus = 0.0;
        let soft = Model::new(&soft).map_err(|e| SimError::Model(e.0))?;
        let first =
            hydrostatic_equilibrium(&soft, &mut x, &at_origin, 1e-10).map_err(out_of_memory)?;
        iterations = first.iterations;
    }
    let solve: StaticSolve =
        hydrostatic_equilibrium(model, &mut x, &at_origin, 1e-10).map_err(out_of_memory)?;
    iterations += solve.iterations;
    if !solve.converged {
        return Err(SimError::StaticSolveFailed { iterations, residual: solve.residual });
    }
    let mut kept = KEPT.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    if !kept.iter().any(|k| k.key == key) {
        if kept.len() == KEPT_STATES {
            kept.remove(0);
        }
        kept.push(Kept { key, x: x.clone(), iterations });
    }
    Ok((x, iterations))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::MeshParameters;
    use crate::simulation::Simulation;
    use crate::tank::motion::TankInput;

    fn config(fill: f64) -> SimulationConfig {
        SimulationConfig {
            mesh: MeshParameters { nx: 1, ny: 2, nz: 2 },
            fill_height: fill,
            ..Default::default()
        }
    }

    /// The state a later instance takes is the one a fresh solve finds, to the bit; moved to
    /// another initial position it is that state translated; and the two instances then run
    /// alike.
    #[test]
    fn a_kept_rest_state_is_the_fresh_solve_and_moves_with_the_tank() {
        // a fill no other test uses, so that the first instance solves
        let c = config(1.2345);
        let first = Simulation::new(c.clone(), 0.0, &TankInput::default()).expect("first");
        let model = Model::new(&c).expect("model");
        let tank = TankKinematics::at_rest(&[0.0; 6]);
        let mut fresh = model.reference_state();
        let solve = hydrostatic_equilibrium(&model, &mut fresh, &tank, 1e-10).expect("memory");
        assert!(solve.converged);
        assert_eq!(first.state().positions, fresh.as_slice(), "the first instance's solve");
        let later = Simulation::new(c.clone(), 0.0, &TankInput::default()).expect("later");
        assert_eq!(later.state(), first.state(), "a later instance of the configuration");
        assert_eq!(later.outputs().newton_iterations, first.outputs().newton_iterations);
        let shift = [-47.5, 0.25, 1.5];
        let moved_input = TankInput { position: shift, ..Default::default() };
        let moved = Simulation::new(c.clone(), 0.0, &moved_input).expect("moved");
        let (x0, x1) = (first.state().positions, moved.state().positions);
        for (k, (a, b)) in x0.iter().zip(&x1).enumerate() {
            // component i of coordinate vector m of node: positions move, gradients do not
            let (i, m) = (k % 3, (k / 3) % 4);
            let expected = if m == 0 { a + shift[i] } else { *a };
            assert_eq!(*b, expected, "entry {k}");
        }
        // the same motion from both: the outputs in the tank frame agree to rounding
        let (mut a, mut b) = (first, moved);
        for step in 1..=20 {
            let t = 0.01 * step as f64;
            let y = 0.05 * (std::f64::consts::PI * t).sin();
            a.set_input(&TankInput { position: [0.0, y, 0.0], ..Default::default() }).unwrap();
            let at = [shift[0], shift[1] + y, shift[2]];
            b.set_input(&TankInput { position: at, ..Default::default() }).unwrap();
            a.advance_to(t).expect("advance");
            b.advance_to(t).expect("advance");
        }
        let (fa, fb) = (a.outputs().force_tank, b.outputs().force_tank);
        let scale = a.outputs().mass * 9.81;
        for i in 0..3 {
            assert!(
                (fa[i] - fb[i]).abs() <= 1e-6 * scale,
                "force {i}: {} against {}",
                fa[i],
                fb[i]
            );
        }
    }

    /// States of other configurations or orientations are not taken: a different fill or a
    /// pitched tank solves anew.
    #[test]
    fn other_configurations_and_orientations_solve_anew() {
        let level = Simulation::new(config(1.111), 0.0, &TankInput::default()).expect("level");
        let fuller = Simulation::new(config(1.112), 0.0, &TankInput::default()).expect("fuller");
        assert_ne!(level.state().positions, fuller.state().positions);
        let pitched_input = TankInput { angles: [0.0, 0.01, 0.0], ..Default::default() };
        let pitched = Simulation::new(config(1.111), 0.0, &pitched_input).expect("pitched");
        assert_ne!(level.state().positions, pitched.state().positions);
        assert_ne!(key(&config(1.111), &[0.0; 3]), key(&config(1.111), &[-0.0, 0.0, 0.0]));
    }
}
