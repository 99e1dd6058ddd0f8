//! An instance's stored values (what fmi2Set* wrote, or start values), one per variable in
//! table order, and what the simulation is built from: the [`Parameters`] and the
//! [`TankInput`].

use super::kinds::Value;
use super::table::VARIABLES;
use super::variable::Binding;
use crate::config::ParameterError;
use crate::fmi::parameters::Parameters;
use crate::tank::motion::{TankInput, POSE_CHANNELS};

/// Input derivatives of the six pose channels, `[order − 1][channel]`.
pub type PoseDerivatives = [[Option<f64>; POSE_CHANNELS]; 2];

/// Start values of every variable that stores one (inputs and parameters), in table order;
/// `None` for computed variables.
pub fn start_values() -> Vec<Option<Value>> {
    VARIABLES.iter().map(|v| v.start()).collect()
}

/// The parameter set of stored values (table order, as [`start_values`]): each parameter's
/// value written through its binding. Only values a field cannot hold are refused here; ranges
/// are checked by [`Parameters::simulation_config`].
pub fn parameters(values: &[Option<Value>]) -> Result<Parameters, ParameterError> {
    let mut parameters = Parameters::default();
    for (variable, value) in VARIABLES.iter().zip(values) {
        if let Some(value) = value {
            variable.write(&mut parameters, value.clone())?;
        }
    }
    Ok(parameters)
}

/// The tank input of the stored values. `with_velocities`: pass `tank.v*`/`tank.w*` (always
/// at initialization; afterwards when `motion.velocityInputs` is true).
pub fn tank_input(
    values: &[Option<Value>],
    with_velocities: bool,
    pose_derivatives: PoseDerivatives,
) -> TankInput {
    let (mut pose, mut rates) = ([0.0; POSE_CHANNELS], [0.0; POSE_CHANNELS]);
    for (variable, value) in VARIABLES.iter().zip(values) {
        match (variable.binding, value) {
            (Binding::Pose(c), Some(Value::Real(x))) => pose[c] = *x,
            (Binding::Velocity(c), Some(Value::Real(x))) => rates[c] = *x,
            _ => {}
        }
    }
    let [x, y, z, roll, pitch, yaw] = pose;
    let [vx, vy, vz, wx, wy, wz] = rates;
    TankInput {
        position: [x, y, z],
        angles: [roll, pitch, yaw],
        velocity: with_velocities.then_some([vx, vy, vz]),
        angular_velocity: with_velocities.then_some([wx, wy, wz]),
        pose_derivatives,
    }
}
