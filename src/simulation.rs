//! The simulation: owns the state of the liquid, advances it to any time, and reports the
//! outputs. (API skeleton; the implementation follows.)

use crate::config::{ParameterError, SimulationConfig};
use crate::tank::motion::TankInput;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Everything a user reads after an advance.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Outputs {
    /// Simulation time [s].
    pub time: f64,
    /// Force of the liquid on the tank, world frame [N].
    pub force_world: [f64; 3],
    /// Moment of the liquid's force on the tank about the tank origin, world frame [N·m].
    pub moment_world: [f64; 3],
    /// Liquid centroid, world frame [m].
    pub centroid_world: [f64; 3],
    /// The same force in the tank frame [N].
    pub force_tank: [f64; 3],
    /// The same moment in the tank frame [N·m].
    pub moment_tank: [f64; 3],
    /// Liquid centroid in the tank frame [m].
    pub centroid_tank: [f64; 3],
    /// Liquid mass ∫ρ dV0 [kg].
    pub mass: f64,
    /// Current liquid volume ∫J dV0 [m³].
    pub volume: f64,
    /// Relative volume error V/V0 − 1 [1].
    pub volume_error: f64,
    /// Kinetic energy ½ėᵀMė [J].
    pub kinetic_energy: f64,
    /// Potential energy: gravity (relative to z = 0), penalty and contact energies [J].
    pub potential_energy: f64,
    /// Smallest J over the quadrature points [1].
    pub min_jacobian: f64,
    /// Largest contact penetration [m].
    pub max_penetration: f64,
    /// Largest speed of a node relative to the tank's rigid motion [m/s].
    pub max_relative_speed: f64,
    /// Internal steps taken since the start.
    pub steps: u64,
    /// Newton iterations since the start (implicit integrator).
    pub newton_iterations: u64,
    /// The internal step of the last advance [s].
    pub last_step_size: f64,
}

/// Why the simulation refused or failed.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// A parameter outside its allowed range.
    Parameter(ParameterError),
    /// A non-finite input value.
    Input { name: &'static str, value: f64 },
    /// advance_to(t) with t not after the current time.
    TimeNotAhead { now: f64, requested: f64 },
    /// The state became non-finite inside a step; the state of the last communication point
    /// is kept.
    NonFinite { time: f64 },
    /// Newton did not converge at the smallest allowed step.
    NewtonFailed { time: f64, iterations: usize, residual: f64 },
    /// The static equilibrium solve before t = 0 did not converge.
    StaticSolveFailed { iterations: usize, residual: f64 },
    /// A restored state does not fit this simulation's mesh or configuration.
    StateMismatch(String),
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Parameter(e) => write!(f, "{e}"),
            SimError::Input { name, value } => write!(f, "input {name} = {value} is not finite"),
            SimError::TimeNotAhead { now, requested } => {
                write!(f, "cannot advance from t = {now} s to t = {requested} s: the target must lie ahead")
            }
            SimError::NonFinite { time } => {
                write!(f, "the liquid state became non-finite near t = {time} s; the last good state is kept")
            }
            SimError::NewtonFailed { time, iterations, residual } => write!(
                f,
                "Newton iteration failed at t = {time} s after {iterations} iterations (residual {residual:e}) at the smallest step"
            ),
            SimError::StaticSolveFailed { iterations, residual } => write!(
                f,
                "the hydrostatic equilibrium solve did not converge in {iterations} iterations (residual {residual:e})"
            ),
            SimError::StateMismatch(why) => write!(f, "state does not fit this simulation: {why}"),
        }
    }
}

impl std::error::Error for SimError {}

impl From<ParameterError> for SimError {
    fn from(e: ParameterError) -> Self {
        SimError::Parameter(e)
    }
}

/// The complete dynamic state of a simulation (serializable; holds no pointers). Restoring it
/// into a simulation built from the same configuration continues bit-identically.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimulationState {
    pub time: f64,
    pub positions: Vec<f64>,
    pub velocities: Vec<f64>,
    pub accelerations: Vec<f64>,
    pub tracker: crate::tank::motion::MotionTracker,
    pub outputs: Outputs,
    pub integrator: crate::integrator::IntegratorMemory,
}

/// A running simulation of the liquid in one tank.
pub struct Simulation {
    _private: (),
}

impl Simulation {
    /// Validates the configuration, meshes the liquid, finds the hydrostatic equilibrium
    /// relative to the tank at its initial pose, and starts the liquid moving rigidly with
    /// the tank's initial velocity, at `start_time`.
    pub fn new(_config: SimulationConfig, _start_time: f64, _initial: &TankInput) -> Result<Self, SimError> {
        unimplemented!("solver core in progress")
    }
    /// The configuration.
    pub fn config(&self) -> &SimulationConfig {
        unimplemented!()
    }
    /// Current time [s].
    pub fn time(&self) -> f64 {
        unimplemented!()
    }
    /// Sets the tank input at the current time (a communication point).
    pub fn set_input(&mut self, _input: &TankInput) -> Result<(), SimError> {
        unimplemented!()
    }
    /// Advances to exactly t (t > time), sub-stepping internally. Transactional: on error the
    /// state of the call's start is kept.
    pub fn advance_to(&mut self, _t: f64) -> Result<(), SimError> {
        unimplemented!()
    }
    /// The outputs at the current time.
    pub fn outputs(&self) -> &Outputs {
        unimplemented!()
    }
    /// A copy of the dynamic state.
    pub fn state(&self) -> SimulationState {
        unimplemented!()
    }
    /// Restores a state taken from a simulation of the same configuration.
    pub fn set_state(&mut self, _state: &SimulationState) -> Result<(), SimError> {
        unimplemented!()
    }
}
