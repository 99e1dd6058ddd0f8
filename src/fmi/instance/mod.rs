//! One FMU instance: the FMI layer's values, mode and time around a [`Simulation`], with the
//! semantics of the FMI 2.0 calls (standard §2.1 and §4.2) as safe Rust.
//!
//! The C exports ([`super::exports`]) convert raw arguments to slices and call one of these
//! methods each; every method logs its own refusals and returns the FMI status. Per-call state checks (the §4.2.4
//! table) are done before, by the guard; the per-variable rules are here:
//!
//! - inputs may be set in the instantiated state, in initialization mode and after each step;
//! - fixed parameters only before fmi2ExitInitializationMode;
//! - a non-finite Real is refused (fmi2Error naming the variable, the previous value is kept)
//!   and remembered: fmi2ExitInitializationMode and fmi2DoStep refuse to run until a finite
//!   value is set, since some masters ignore the status of fmi2SetReal.
//!
//! VTK output (`vtk.directory` not empty, [`crate::output`]): the series starts at
//! fmi2ExitInitializationMode (tank surface and the first snapshot), each successful fmi2DoStep
//! writes a snapshot when due, and fmi2SetFMUstate rewinds it (or starts one in an instance that
//! had none). An I/O error never fails a call: it is logged once as a warning (even with debug
//! logging off) and the output is switched off for the rest of the instance's life (until
//! fmi2Reset). With the directory empty nothing of it runs.
//!
//! Time handling in fmi2DoStep: the communication point is compared with the FMU's own time
//! within [`time_tolerance`], and the target is computed as *FMU time* + h, so a master that
//! accumulates `t += h` (or passes steps a few ulps off) does not make the FMU drift.

mod advisory;
mod state;
mod step;
mod values;
mod vtk;

pub use step::time_tolerance;

use super::logger::Logger;
use super::state_machine::{FmiFunction, FmiState};
use super::types::{Status, FMI2_CO_SIMULATION};
use super::variables::store::{self, start_values, tank_input, PoseDerivatives};
use super::variables::{Value, VARIABLES};
use super::GUID;
use crate::config::ParameterError;
use crate::output::{OutputSettings, SnapshotSeries};
use crate::simulation::{rest_state_message, SimError, Simulation};
use crate::tank::motion::POSE_CHANNELS;
use std::ffi::{c_int, CString};

/// An FMU instance.
pub struct Instance {
    logger: Logger,
    state: FmiState,
    /// Stored values of inputs and parameters, variable-table order (`None` for outputs).
    values: Vec<Option<Value>>,
    /// Non-finite Reals refused by fmi2SetReal and not yet replaced: (table index, value).
    refused_values: Vec<(usize, f64)>,
    /// Input derivatives for the next communication point (fmi2SetRealInputDerivatives).
    input_derivatives: PoseDerivatives,
    start_time: f64,
    stop_time: Option<f64>,
    /// FMU time: the last communication point reached [s].
    time: f64,
    last_successful_time: f64,
    simulation: Option<Simulation>,
    /// Whether `simulation` was built from the current values (before initialization is
    /// complete, any set makes it stale).
    simulation_is_current: bool,
    /// The VTK snapshot series, when `vtk.directory` is set and writing works.
    output: Option<SnapshotSeries>,
    /// The output failed once (logged) and stays off until fmi2Reset.
    output_failed: bool,
    /// The strings returned by the last fmi2GetString (valid until the next one).
    returned_strings: Vec<CString>,
}

/// Result of a per-element operation: `Err` carries the status already logged.
type Outcome<T> = Result<T, Status>;

impl Instance {
    /// A freshly instantiated instance.
    pub fn new(logger: Logger) -> Self {
        Instance {
            logger,
            state: FmiState::Instantiated,
            values: start_values(),
            refused_values: Vec::new(),
            input_derivatives: [[None; POSE_CHANNELS]; 2],
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            last_successful_time: 0.0,
            simulation: None,
            simulation_is_current: false,
            output: None,
            output_failed: false,
            returned_strings: Vec::new(),
        }
    }

    /// fmi2Instantiate (§2.1.5): an instance, or `None` (logged) for a NULL or empty instance
    /// name, a type other than fmi2CoSimulation, or a GUID other than this binary's.
    pub fn instantiate(
        logger: Logger,
        name: Option<&str>,
        fmu_type: c_int,
        guid: Option<&str>,
    ) -> Option<Self> {
        let why = match (name, guid) {
            (None, _) => "the instance name is NULL".to_string(),
            (Some(""), _) => "the instance name is empty".to_string(),
            (Some(name), _) if fmu_type != FMI2_CO_SIMULATION => format!(
                "instance {name}: fmuType = {fmu_type} is not fmi2CoSimulation ({FMI2_CO_SIMULATION}); TankSlosh is a co-simulation FMU only"
            ),
            (Some(name), None) => format!("instance {name}: the GUID is NULL"),
            (Some(name), Some(g)) if g != GUID => format!(
                "instance {name}: GUID {g} does not match this binary's {GUID} (modelDescription.xml and binary from different builds?)"
            ),
            (Some(name), Some(_)) => {
                logger.debug("logEvents", &format!("fmi2Instantiate: instance {name} created"));
                return Some(Instance::new(logger));
            }
        };
        logger.log(Status::Error, &format!("fmi2Instantiate: {why}"));
        None
    }

    /// The current state.
    pub fn state(&self) -> FmiState {
        self.state
    }

    /// The logger.
    pub fn logger(&self) -> &Logger {
        &self.logger
    }

    /// Logs `function: message` with a status and returns the status.
    fn refuse(&self, function: FmiFunction, status: Status, message: impl AsRef<str>) -> Status {
        self.logger.log(status, &format!("{}: {}", function.name(), message.as_ref()));
        status
    }

    /// Enters the fatal state after a caught panic.
    pub fn enter_fatal(&mut self, function: FmiFunction, panic_message: &str) {
        self.state = FmiState::Fatal;
        self.logger.log(
            Status::Fatal,
            &format!("{}: internal error (panic: {panic_message}); this instance accepts only fmi2FreeInstance now", function.name()),
        );
    }

    /// fmi2SetDebugLogging (§2.1.5).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Status {
        match self.logger.set_debug_logging(on, categories) {
            Ok(()) => Status::Ok,
            Err(unknown) => self.refuse(
                FmiFunction::SetDebugLogging,
                Status::Error,
                format!("unknown log category \"{unknown}\" (see LogCategories in modelDescription.xml)"),
            ),
        }
    }

    /// fmi2SetupExperiment (§2.1.6). The tolerance is ignored (the solver's accuracy is set by
    /// its parameters).
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        let f = FmiFunction::SetupExperiment;
        if !start_time.is_finite() {
            return self.refuse(
                f,
                Status::Error,
                format!("startTime = {start_time} is not finite"),
            );
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return self.refuse(
                    f,
                    Status::Error,
                    format!("stopTime = {stop} must be finite and >= startTime = {start_time}"),
                );
            }
        }
        if let Some(tol) = tolerance {
            self.logger.debug(
                "logEvents",
                &format!("fmi2SetupExperiment: tolerance {tol} ignored (set solver.* parameters)"),
            );
        }
        self.start_time = start_time;
        self.time = start_time;
        self.last_successful_time = start_time;
        self.stop_time = stop_time;
        self.simulation_is_current = false;
        Status::Ok
    }

    /// fmi2EnterInitializationMode (§2.1.6).
    pub fn enter_initialization_mode(&mut self) -> Status {
        self.state = FmiState::InitializationMode;
        Status::Ok
    }

    /// Refuses to compute while a refused non-finite value has not been replaced.
    fn check_no_refused_values(&self, function: FmiFunction) -> Outcome<()> {
        match self.refused_values.first() {
            None => Ok(()),
            Some(&(index, value)) => Err(self.refuse(
                function,
                Status::Error,
                format!(
                    "{} was set to {value}, which fmi2SetReal refused; set a finite value first",
                    VARIABLES[index].name
                ),
            )),
        }
    }

    /// Builds the simulation from the current parameters and inputs unless it is current:
    /// validates the parameters (the message names the variable and its allowed range), then
    /// finds the hydrostatic equilibrium at the initial pose, moving with the initial velocity.
    fn ensure_simulation(&mut self, function: FmiFunction) -> Outcome<()> {
        if self.simulation.is_some() && self.simulation_is_current {
            return Ok(());
        }
        self.check_no_refused_values(function)?;
        let config = store::parameters(&self.values)
            .and_then(|p| p.simulation_config())
            .map_err(|e| self.refuse(function, Status::Error, e.to_string()))?;
        let input = tank_input(&self.values, true, self.input_derivatives);
        let estimate = crate::sizing::estimate(&config.mesh);
        let mesh = format!("mesh {}×{}×{}", config.mesh.nx, config.mesh.ny, config.mesh.nz);
        self.logger.debug("logEvents", &format!("{}: {mesh}: {estimate}", function.name()));
        // a logged warning, not the call's status: the initialization goes on, and strict
        // masters stop at any status but fmi2OK
        if estimate.initialization_s > crate::sizing::INITIALIZATION_WARNING_S {
            self.logger.log(
                Status::Warning,
                &format!(
                    "{}: {mesh}: the initialization is estimated at {:.0} s (more than {} s) and                      a 10 ms step at {:.1} ms: a coarser mesh initializes faster",
                    function.name(),
                    estimate.initialization_s,
                    crate::sizing::INITIALIZATION_WARNING_S,
                    estimate.step_s * 1e3
                ),
            );
        }
        let simulation = Simulation::new(config, self.time, &input).map_err(|e| {
            let why = match &e {
                SimError::InvalidRestState { violation, rule } => {
                    rest_state_message(&advisory::violation_value(violation), *rule)
                }
                _ => e.to_string(),
            };
            self.refuse(
                function,
                Status::Error,
                format!("the simulation could not be initialized: {why}"),
            )
        })?;
        self.logger.debug(
            "logEvents",
            &format!(
                "{}: liquid at rest relative to the tank at t = {} s ({mesh})",
                function.name(),
                self.time,
            ),
        );
        self.simulation = Some(simulation);
        self.simulation_is_current = true;
        Ok(())
    }

    /// fmi2ExitInitializationMode (§2.1.6): the simulation is built here, so outputs are valid
    /// right after. On a refusal the instance stays in initialization mode (parameters can
    /// still be corrected).
    pub fn exit_initialization_mode(&mut self) -> Status {
        let f = FmiFunction::ExitInitializationMode;
        if let Err(status) = self.ensure_simulation(f) {
            return status;
        }
        self.input_derivatives = [[None; POSE_CHANNELS]; 2];
        self.last_successful_time = self.time;
        self.state = FmiState::StepComplete;
        self.output = None;
        self.start_output();
        Status::Ok
    }

    /// fmi2Terminate (§2.1.6).
    pub fn terminate(&mut self) -> Status {
        self.state = FmiState::Terminated;
        Status::Ok
    }

    /// fmi2Reset (§2.1.6): back to the freshly instantiated state (start values, inputs 0, no
    /// experiment). Debug-logging settings are kept.
    pub fn reset(&mut self) -> Status {
        let logger =
            std::mem::replace(&mut self.logger, Logger::new(None, std::ptr::null_mut(), "", false));
        *self = Instance::new(logger);
        self.logger
            .debug("logEvents", "fmi2Reset: back to the instantiated state with start values");
        Status::Ok
    }

    /// The VTK settings of the stored values (`None`: no output).
    fn vtk_settings(&self) -> Result<Option<OutputSettings>, ParameterError> {
        store::parameters(&self.values)?.vtk_settings()
    }

    /// Whether the instance has been initialized (a simulation runs or ran).
    fn is_initialized(&self) -> bool {
        matches!(
            self.state,
            FmiState::StepComplete | FmiState::StepFailed | FmiState::Terminated | FmiState::Error
        )
    }

    /// Logs and refuses a capability this FMU does not have.
    pub fn unsupported(&self, function: FmiFunction, why: &str) -> Status {
        self.refuse(function, Status::Error, format!("not supported: {why}"))
    }

    /// Logs `function: message` as an error and returns fmi2Error (invalid arguments).
    pub fn error(&self, function: FmiFunction, message: &str) -> Status {
        self.refuse(function, Status::Error, message)
    }

    /// Logs and refuses a NULL array with a nonzero count, or a NULL out-pointer.
    pub fn null_argument(&self, function: FmiFunction, what: &str) -> Status {
        self.refuse(function, Status::Error, format!("{what} is NULL"))
    }
}
