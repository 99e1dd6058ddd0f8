//! # TankSlosh
//!
//! Liquid sloshing in railway tank cars with the total-Lagrangian ANCF method of
//! Shi, Wang & Wu (2018), "Liquid sloshing simulating in railway tank car based on total
//! Lagrangian approach", Journal of Dynamics and Control, DOI 10.6052/1672-6553-2018-008.
//!
//! The liquid is meshed with 96-coordinate ANCF bricks (8 nodes × position and three
//! gradients); incompressibility is a penalty on (J − 1) and J̇; the liquid touches the rigid,
//! moving tank through penalty contact at sample points of its boundary. The numerical core
//! knows nothing of FMI; [`fmi`] is a thin, `unsafe` shell that exports it as an FMI 2.0
//! co-simulation unit (`TankSlosh.fmu`).
//!
//! Modules follow the physics:
//! - [`element`]: shape functions, the brick's mass, gravity, internal forces and tangents;
//! - [`mesh`]: the liquid of a partially filled tank as a mesh of bricks; DOF numbering;
//! - [`tank`]: tank geometry in its own frame, pose, the contact law, input reconstruction;
//! - [`model`]: the assembled liquid–tank system (global forces, tangents, outputs);
//! - [`integrator`]: explicit and implicit steppers, the static solve;
//! - [`simulation`]: owns the state, `advance_to(t)`, outputs, the NaN guard;
//! - [`output`]: VTK snapshots of the liquid and the tank for ParaView;
//! - [`fmi`]: the FMI 2.0 C API (the only `unsafe` module).

#![deny(unsafe_op_in_unsafe_fn)]
// `!(x > 0.0)` is the idiom this crate uses to reject NaN together with the out-of-range
// values (a NaN fails every comparison); clippy's `partial_cmp` form hides that intent.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod config;
pub mod consistency;
pub mod element;
pub mod fmi;
pub mod integrator;
pub mod linalg;
pub mod mesh;
pub mod model;
pub mod output;
pub mod rest_state;
pub mod simulation;
pub mod sizing;
pub mod tank;
pub mod validity;

pub use config::{ParameterError, SimulationConfig};
pub use simulation::{Outputs, SimError, Simulation, SimulationState};
pub use tank::motion::TankInput;
