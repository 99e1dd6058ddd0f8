//! FMU states (FMI 2.0 standard §2.1.8): taking a snapshot and restoring one.

use super::Instance;
use crate::fmi::snapshot::FmuSnapshot;
use crate::fmi::state_machine::{FmiFunction, FmiState};
use crate::fmi::types::Status;
use crate::fmi::variables::store::{self, tank_input};
use crate::simulation::{Simulation, SimulationState};
use crate::tank::motion::POSE_CHANNELS;

impl Instance {
    /// fmi2GetFMUstate (§2.1.8): a snapshot of the FMI layer and, once initialized, of the
    /// simulation.
    pub fn snapshot(&self) -> FmuSnapshot {
        FmuSnapshot {
            mode: self.state,
            time: self.time,
            last_successful_time: self.last_successful_time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            values: self.values.clone(),
            input_derivatives: self.input_derivatives,
            simulation: if self.is_initialized() {
                self.simulation.as_ref().map(Simulation::state)
            } else {
                None
            },
        }
    }

    /// fmi2SetFMUstate (§2.1.8): restores mode, time, values and the simulation state. Works
    /// on a fresh instance: without a simulation of the snapshot's configuration, one is built
    /// from the snapshot's parameters first. All or nothing: on a refusal the instance is
    /// unchanged.
    ///
    /// The stop time is an experiment setting: restored into an instance that is still in the
    /// instantiated state (a new experiment starting from a saved state, as fmpy's
    /// `simulate_fmu(fmu_state=...)` does, which calls no fmi2SetupExperiment), the instance keeps
    /// its own stop time (none unless it called fmi2SetupExperiment), so a run saved at its end
    /// can be continued; restored into a running instance (a rewind), the snapshot's.
    pub fn restore(&mut self, snapshot: &FmuSnapshot) -> Status {
        let f = FmiFunction::SetFmuState;
        if let Err(e) = snapshot.check() {
            return self.refuse(f, Status::Error, e.to_string());
        }
        let mut simulation = None;
        if let Some(state) = &snapshot.simulation {
            let config =
                match store::parameters(&snapshot.values).and_then(|p| p.simulation_config()) {
                    Ok(c) => c,
                    Err(e) => {
                        return self.refuse(
                            f,
                            Status::Error,
                            format!("the state's parameters are invalid: {e}"),
                        )
                    }
                };
            let reuse = self.simulation.as_ref().is_some_and(|s| s.config() == &config);
            if reuse {
                if let Some(existing) = self.simulation.as_mut() {
                    if let Err(why) = check_state_shape(existing, state) {
                        return self.refuse(f, Status::Error, why);
                    }
                    if let Err(e) = existing.set_state(state) {
                        return self.refuse(f, Status::Error, e.to_string());
                    }
                }
                simulation = self.simulation.take();
            } else {
                let input = tank_input(&snapshot.values, true, [[None; POSE_CHANNELS]; 2]);
                let mut rebuilt = match Simulation::new(config, snapshot.start_time, &input) {
                    Ok(s) => s,
                    Err(e) => {
                        return self.refuse(
                            f,
                            Status::Error,
                            format!("the state's simulation cannot be rebuilt: {e}"),
                        )
                    }
                };
                if let Err(why) = check_state_shape(&rebuilt, state) {
                    return self.refuse(f, Status::Error, why);
                }
                if let Err(e) = rebuilt.set_state(state) {
                    return self.refuse(f, Status::Error, e.to_string());
                }
                simulation = Some(rebuilt);
            }
        }
        self.simulation_is_current = simulation.is_some();
        self.simulation = simulation;
        self.time = snapshot.time;
        self.last_successful_time = snapshot.last_successful_time;
        self.start_time = snapshot.start_time;
        if self.state != FmiState::Instantiated {
            self.stop_time = snapshot.stop_time;
        }
        self.state = snapshot.mode;
        self.values = snapshot.values.clone();
        self.input_derivatives = snapshot.input_derivatives;
        self.refused_values.clear();
        self.restore_output();
        self.logger.debug(
            "logEvents",
            &format!("fmi2SetFMUstate: restored state {} at t = {} s", self.state, self.time),
        );
        Status::Ok
    }
}

/// What [`Simulation::set_state`] does not check of a (deserialized) state: the shape of the
/// implicit integrator's Jacobian anchor. A wrong length there is not caught on restore and
/// panics in the next fmi2DoStep when the iteration matrix is rebuilt (fmi2Fatal); refused
/// here instead, before anything changes (regression test
/// in tests/fmi/state.rs).
fn check_state_shape(simulation: &Simulation, state: &SimulationState) -> Result<(), String> {
    let Some(anchor) = &state.integrator.jacobian_anchor else {
        return Ok(());
    };
    let len = 3 * simulation.model().scalar_dofs();
    for (name, v, expected) in
        [("x", &anchor.x, len), ("v", &anchor.v, len), ("tank", &anchor.tank, 18)]
    {
        if v.len() != expected {
            return Err(format!(
                "state does not fit this simulation: the Jacobian anchor's {name} has {} numbers, {expected} expected",
                v.len()
            ));
        }
    }
    Ok(())
}
