//! One FMU instance: the FMI layer's values, mode and time around a [`Simulation`], with the
//! semantics of the FMI 2.0 calls (standard §2.1 and §4.2) as safe Rust.
//!
//! The C exports (`exports.rs`) convert raw arguments to slices and call these methods; every
//! method logs its own refusals and returns the FMI status. Per-call state checks (the §4.2.4
//! table) are done before, by the guard; the per-variable rules are here:
//!
//! - inputs may be set in the instantiated state, in initialization mode and after each step;
//! - fixed parameters only before fmi2ExitInitializationMode;
//! - a non-finite Real is refused (fmi2Error naming the variable, the previous value is kept)
//!   and remembered: fmi2ExitInitializationMode and fmi2DoStep refuse to run until a finite
//!   value is set, since some masters ignore the status of fmi2SetReal.
//!
//! VTK output (`output.directory` not empty, [`crate::output`]): the series starts at
//! fmi2ExitInitializationMode (tank surface and the first snapshot), each successful fmi2DoStep
//! writes a snapshot when due, and fmi2SetFMUstate rewinds it (or starts one in an instance that
//! had none). An I/O error never fails a call: it is logged once as a warning (even with debug
//! logging off) and the output is switched off for the rest of the instance's life (until
//! fmi2Reset). With the directory empty nothing of it runs.
//!
//! Time handling in fmi2DoStep: the communication point is compared with the FMU's own time
//! within [`time_tolerance`], and the target is computed as *FMU time* + h, so a master that
//! accumulates `t += h` (or passes steps a few ulps off) does not make the FMU drift.

use super::logger::Logger;
use super::snapshot::FmuSnapshot;
use super::state_machine::{FmiFunction, FmiState};
use super::types::{Status, StatusKind};
use super::variables::{
    config_from_values, find, find_any_type, output_settings, start_values, tank_input,
    velocity_inputs_enabled, Causality, Role, Value, Variable, VariableType, VARIABLES,
};
use crate::output::SnapshotSeries;
use crate::simulation::{SimError, Simulation};
use crate::tank::motion::POSE_CHANNELS;
use std::ffi::{c_char, CString};

/// Tolerance for comparing a communication point `t` with the FMU time, and a step's end
/// with the stop time: 1e-9·max(1, |t|) plus four ulps of the step h.
pub fn time_tolerance(t: f64, h: f64) -> f64 {
    1e-9 * t.abs().max(1.0) + 4.0 * f64::EPSILON * h.abs()
}

/// Input derivatives of the six pose channels, `[order − 1][channel]`.
type PoseDerivatives = [[Option<f64>; POSE_CHANNELS]; 2];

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
    /// The VTK snapshot series, when `output.directory` is set and writing works.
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
        let config = config_from_values(&self.values)
            .map_err(|e| self.refuse(function, Status::Error, e.to_string()))?;
        output_settings(&self.values)
            .map_err(|e| self.refuse(function, Status::Error, e.to_string()))?;
        let input = tank_input(&self.values, true, self.input_derivatives);
        let simulation = Simulation::new(config, self.time, &input).map_err(|e| {
            self.refuse(
                function,
                Status::Error,
                format!("the simulation could not be initialized: {e}"),
            )
        })?;
        self.logger.debug(
            "logEvents",
            &format!(
                "{}: liquid at rest relative to the tank at t = {} s",
                function.name(),
                self.time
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

    /// Starts the VTK snapshot series if `output.directory` is set (and the output has not
    /// failed before): directory, tank surface, the snapshot of the current time.
    fn start_output(&mut self) {
        if self.output_failed {
            return;
        }
        let (Ok(Some(settings)), Some(simulation)) =
            (output_settings(&self.values), self.simulation.as_ref())
        else {
            return;
        };
        let directory = settings.directory.display().to_string();
        match SnapshotSeries::start(settings, simulation) {
            Ok(series) => {
                self.logger.debug(
                    "logEvents",
                    &format!(
                        "VTK output to {directory}: tank.vtu, liquid.pvd, snapshot at t = {} s",
                        simulation.time()
                    ),
                );
                self.output = Some(series);
            }
            Err(e) => self.output_error(&directory, &e),
        }
    }

    /// Logs an output failure once and switches the output off.
    fn output_error(&mut self, directory: &str, error: &std::io::Error) {
        self.output = None;
        if !self.output_failed {
            self.output_failed = true;
            self.logger.log_always(
                Status::Warning,
                &format!(
                    "output.directory = \"{directory}\": cannot write the VTK output ({error}); VTK output is off for the rest of this run (the simulation continues)"
                ),
            );
        }
    }

    /// After a successful step: a snapshot when one is due.
    fn write_output_if_due(&mut self) {
        let (Some(series), Some(simulation)) = (self.output.as_mut(), self.simulation.as_ref())
        else {
            return;
        };
        if let Err(e) = series.after_step(simulation) {
            let directory = series.settings().directory.display().to_string();
            self.output_error(&directory, &e);
        }
    }

    /// After fmi2SetFMUstate: rewinds the series to the restored time, or starts one (a fresh
    /// instance restored from a state) when the output is set; none before initialization.
    fn restore_output(&mut self) {
        let initialized = matches!(
            self.state,
            FmiState::StepComplete | FmiState::StepFailed | FmiState::Terminated | FmiState::Error
        );
        let settings = output_settings(&self.values).ok().flatten();
        if !initialized || settings.is_none() || self.output_failed {
            self.output = None;
            return;
        }
        match (self.output.as_mut(), self.simulation.as_ref()) {
            (Some(series), Some(simulation)) if Some(series.settings()) == settings.as_ref() => {
                if let Err(e) = series.rewind(simulation) {
                    let directory = series.settings().directory.display().to_string();
                    self.output_error(&directory, &e);
                }
            }
            _ => self.start_output(),
        }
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

    /// Looks a value reference up for a type, with a message naming the problem.
    fn variable(
        &self,
        function: FmiFunction,
        variable_type: VariableType,
        vr: u32,
    ) -> Outcome<(usize, &'static Variable)> {
        find(variable_type, vr).ok_or_else(|| {
            let why = match find_any_type(vr) {
                Some(v) => format!(
                    "value reference {vr} is {} of type {}, not {}",
                    v.name,
                    v.variable_type.xml_name(),
                    variable_type.xml_name()
                ),
                None => format!(
                    "unknown value reference {vr} (no {} variable has it)",
                    variable_type.xml_name()
                ),
            };
            self.refuse(function, Status::Error, why)
        })
    }

    /// The value of one variable (fmi2GetReal/Integer/Boolean, §2.1.7). Outputs come from the
    /// simulation; in initialization mode it is built on demand (calculated initial values).
    /// A non-finite output is refused, never returned.
    pub fn get_value(
        &mut self,
        function: FmiFunction,
        variable_type: VariableType,
        vr: u32,
    ) -> Outcome<Value> {
        let (index, variable) = self.variable(function, variable_type, vr)?;
        let Role::Output(quantity) = variable.role else {
            return self.values[index].clone().ok_or_else(|| {
                self.refuse(
                    function,
                    Status::Error,
                    format!("{} has no stored value", variable.name),
                )
            });
        };
        if self.state == FmiState::InitializationMode {
            self.ensure_simulation(function)?;
        }
        let Some(simulation) = &self.simulation else {
            return Err(self.refuse(
                function,
                Status::Error,
                format!("{} is not available: the simulation was never initialized", variable.name),
            ));
        };
        let value = quantity.read(simulation.outputs());
        match value {
            Value::Real(x) if !x.is_finite() => Err(self.refuse(
                function,
                Status::Error,
                format!("output {} = {x} is not finite; refusing to return it", variable.name),
            )),
            v => Ok(v),
        }
    }

    /// Sets one variable (fmi2SetReal/Integer/Boolean, §2.1.7, with the rules of the module
    /// doc).
    pub fn set_value(
        &mut self,
        function: FmiFunction,
        variable_type: VariableType,
        vr: u32,
        value: Value,
    ) -> Outcome<()> {
        let (index, variable) = self.variable(function, variable_type, vr)?;
        match variable.causality {
            Causality::Output | Causality::Local => {
                return Err(self.refuse(function, Status::Error, format!("{} is an output and cannot be set", variable.name)))
            }
            Causality::Parameter if !matches!(self.state, FmiState::Instantiated | FmiState::InitializationMode) => {
                return Err(self.refuse(
                    function,
                    Status::Error,
                    format!(
                        "{} is a fixed parameter: it can only be set before fmi2ExitInitializationMode (state {})",
                        variable.name, self.state
                    ),
                ))
            }
            _ => {}
        }
        if let Value::Real(x) = value {
            if !x.is_finite() {
                self.refused_values.retain(|(i, _)| *i != index);
                self.refused_values.push((index, x));
                return Err(self.refuse(
                    function,
                    Status::Error,
                    format!(
                        "{} = {x} is not finite: refused, the previous value is kept",
                        variable.name
                    ),
                ));
            }
        }
        self.refused_values.retain(|(i, _)| *i != index);
        self.values[index] = Some(value);
        if matches!(self.state, FmiState::Instantiated | FmiState::InitializationMode) {
            self.simulation_is_current = false;
        }
        Ok(())
    }

    /// fmi2SetRealInputDerivatives (§4.2.1): derivatives of order 1 or 2 of the six pose inputs,
    /// used at the next communication point only.
    pub fn set_input_derivative(&mut self, vr: u32, order: i32, value: f64) -> Outcome<()> {
        let f = FmiFunction::SetRealInputDerivatives;
        let (_, variable) = self.variable(f, VariableType::Real, vr)?;
        let channel = match variable.role {
            Role::Input(channel) => channel.pose_channel(),
            _ => None,
        };
        let Some(channel) = channel else {
            return Err(self.refuse(
                f,
                Status::Error,
                format!(
                    "{}: derivatives are accepted for the pose inputs tank.x ... tank.yaw only",
                    variable.name
                ),
            ));
        };
        if !(1..=2).contains(&order) {
            return Err(self.refuse(
                f,
                Status::Error,
                format!("{}: derivative order {order} is not 1 or 2", variable.name),
            ));
        }
        if !value.is_finite() {
            return Err(self.refuse(
                f,
                Status::Error,
                format!("derivative of order {order} of {} = {value} is not finite", variable.name),
            ));
        }
        self.input_derivatives[(order - 1) as usize][channel] = Some(value);
        if matches!(self.state, FmiState::Instantiated | FmiState::InitializationMode) {
            self.simulation_is_current = false;
        }
        Ok(())
    }

    /// Keeps C copies of the strings returned by one fmi2GetString call (the previous call's
    /// are freed) and returns their pointers, valid until the next fmi2GetString. A NUL inside
    /// a string (possible only from a deserialized state) ends it there.
    pub fn hold_strings(&mut self, texts: Vec<String>) -> Vec<*const c_char> {
        self.returned_strings = texts
            .into_iter()
            .map(|t| {
                let cut = t.split('\0').next().unwrap_or("").to_string();
                CString::new(cut).unwrap_or_default()
            })
            .collect();
        self.returned_strings.iter().map(|s| s.as_ptr()).collect()
    }

    /// The VTK snapshot series, if the output is on.
    pub fn output(&self) -> Option<&SnapshotSeries> {
        self.output.as_ref()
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

    /// fmi2DoStep (§4.2.2): checks the arguments, passes the inputs, advances to FMU time + h.
    pub fn do_step(&mut self, current_communication_point: f64, step_size: f64) -> Status {
        let f = FmiFunction::DoStep;
        let (t, h) = (current_communication_point, step_size);
        if let Err(status) = self.check_no_refused_values(f) {
            return status;
        }
        if !t.is_finite() || !h.is_finite() || h <= 0.0 {
            return self.refuse(
                f,
                Status::Error,
                format!("communicationStepSize = {h} must be finite and > 0 (at t = {t})"),
            );
        }
        let tolerance = time_tolerance(self.time, h);
        if (t - self.time).abs() > tolerance {
            return self.refuse(
                f,
                Status::Error,
                format!(
                    "currentCommunicationPoint = {t} s does not match the FMU time {} s",
                    self.time
                ),
            );
        }
        let mut target = self.time + h;
        if let Some(stop) = self.stop_time {
            let tolerance = time_tolerance(stop, h);
            if target > stop + tolerance {
                return self.refuse(
                    f,
                    Status::Error,
                    format!("the step to t = {target} s goes past stopTime = {stop} s"),
                );
            }
            if (target - stop).abs() <= tolerance {
                target = stop;
            }
        }
        let with_velocities = velocity_inputs_enabled(&self.values);
        let input = tank_input(&self.values, with_velocities, self.input_derivatives);
        let Some(simulation) = self.simulation.as_mut() else {
            self.state = FmiState::Error;
            return self.refuse(f, Status::Error, "no simulation (internal inconsistency)");
        };
        let result = simulation.set_input(&input).and_then(|()| simulation.advance_to(target));
        self.input_derivatives = [[None; POSE_CHANNELS]; 2];
        match result {
            Ok(()) => {
                self.time = target;
                self.last_successful_time = target;
                self.write_output_if_due();
                Status::Ok
            }
            Err(
                e @ (SimError::NonFinite { .. }
                | SimError::NewtonFailed { .. }
                | SimError::TooManySteps { .. }),
            ) => {
                self.state = FmiState::StepFailed;
                self.last_successful_time = self.time;
                self.refuse(
                    f,
                    Status::Discard,
                    format!("step from t = {} s to {target} s discarded: {e}", self.time),
                )
            }
            // Refused before anything changed (a non-finite input; a step too short to move the
            // time, e.g. h = 1e-300): fmi2Error, and the instance stays usable (stepComplete).
            Err(e @ (SimError::Input { .. } | SimError::TimeNotAhead { .. })) => {
                self.refuse(f, Status::Error, e.to_string())
            }
            Err(e) => {
                self.state = FmiState::Error;
                self.refuse(f, Status::Error, e.to_string())
            }
        }
    }

    /// fmi2GetStatus (§4.2.3): fmi2DoStepStatus is fmi2OK (steps are synchronous).
    pub fn get_status(&self, kind: StatusKind) -> Outcome<Status> {
        match kind {
            StatusKind::DoStepStatus => Ok(Status::Ok),
            other => Err(self.status_unavailable(FmiFunction::GetStatus, other)),
        }
    }

    /// fmi2GetRealStatus: fmi2LastSuccessfulTime.
    pub fn get_real_status(&self, kind: StatusKind) -> Outcome<f64> {
        match kind {
            StatusKind::LastSuccessfulTime => Ok(self.last_successful_time),
            other => Err(self.status_unavailable(FmiFunction::GetRealStatus, other)),
        }
    }

    /// fmi2GetBooleanStatus: fmi2Terminated is false (a discarded step is no wish to stop).
    pub fn get_boolean_status(&self, kind: StatusKind) -> Outcome<bool> {
        match kind {
            StatusKind::Terminated => Ok(false),
            other => Err(self.status_unavailable(FmiFunction::GetBooleanStatus, other)),
        }
    }

    /// The status kinds with no meaning for a function: fmi2Discard, as §4.2.3 prescribes.
    pub fn status_unavailable(&self, function: FmiFunction, kind: StatusKind) -> Status {
        self.refuse(
            function,
            Status::Discard,
            format!("status {kind:?} is not available from this function"),
        )
    }

    /// fmi2GetFMUstate (§2.1.8): a snapshot of the FMI layer and, once initialized, of the
    /// simulation.
    pub fn snapshot(&self) -> FmuSnapshot {
        let initialized = matches!(
            self.state,
            FmiState::StepComplete | FmiState::StepFailed | FmiState::Terminated | FmiState::Error
        );
        FmuSnapshot {
            mode: self.state,
            time: self.time,
            last_successful_time: self.last_successful_time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            values: self.values.clone(),
            input_derivatives: self.input_derivatives,
            simulation: if initialized {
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
            let config = match config_from_values(&snapshot.values) {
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
/// `wrong_length_arrays_in_a_running_state_are_refused_not_fatal` in tests/fmi_robustness.rs).
fn check_state_shape(
    simulation: &Simulation,
    state: &crate::simulation::SimulationState,
) -> Result<(), String> {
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
