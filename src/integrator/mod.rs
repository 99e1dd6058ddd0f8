//! Time integrators (skeleton; implementation follows).
use serde::{Deserialize, Serialize};

/// Integrator memory that must survive a state save/restore.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct IntegratorMemory {
    pub stable_step: f64,
}
