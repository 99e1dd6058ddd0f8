//! Stepping and status (FMI 2.0 standard §4.2.2, §4.2.3).

use super::{advisory, Instance, Outcome};
use crate::fmi::state_machine::{FmiFunction, FmiState};
use crate::fmi::types::{Status, StatusKind};
use crate::fmi::variables::store::{self, tank_input};
use crate::simulation::SimError;
use crate::tank::motion::POSE_CHANNELS;

/// Tolerance for comparing a communication point `t` with the FMU time, and a step's end
/// with the stop time: 1e-9·max(1, |t|) plus four ulps of the step h.
pub fn time_tolerance(t: f64, h: f64) -> f64 {
    1e-9 * t.abs().max(1.0) + 4.0 * f64::EPSILON * h.abs()
}

/// How to go on after a discarded step (the calls legal in state stepFailed, FMI 2.0 §4.2.4).
pub const RECOVERY: &str = "To go on: restore a state saved before with fmi2SetFMUstate (or fmi2DeSerializeFMUstate) and repeat the step with smoother inputs or a smaller communication step, or call fmi2Reset and start over; fmi2DoStep and fmi2SetReal are not allowed in state stepFailed";
/// How to go on after an fmi2Error that left the instance in state error.
pub const AFTER_ERROR: &str =
    "To go on: call fmi2Reset (or restore a saved state with fmi2SetFMUstate)";

impl Instance {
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
        let with_velocities = store::parameters(&self.values).is_ok_and(|p| p.velocity_inputs);
        let input = tank_input(&self.values, with_velocities, self.input_derivatives);
        let Some(simulation) = self.simulation.as_mut() else {
            self.state = FmiState::Error;
            return self.refuse(f, Status::Error, "no simulation (internal inconsistency)");
        };
        let result = simulation.set_input(&input).and_then(|()| simulation.advance_to(target));
        let warnings = simulation.take_warnings();
        self.input_derivatives = [[None; POSE_CHANNELS]; 2];
        for w in &warnings {
            let w = advisory::advisory(w);
            self.logger.log(Status::Warning, &format!("{}: t = {} s: {w}", f.name(), self.time));
        }
        match result {
            Ok(()) => {
                self.time = target;
                self.last_successful_time = target;
                self.write_output_if_due();
                if warnings.is_empty() {
                    Status::Ok
                } else {
                    Status::Warning
                }
            }
            Err(
                e @ (SimError::NonFinite { .. }
                | SimError::NewtonFailed { .. }
                | SimError::TooManySteps { .. }
                | SimError::Invalid(_)),
            ) => {
                self.state = FmiState::StepFailed;
                self.last_successful_time = self.time;
                let why = match &e {
                    SimError::Invalid(v) => {
                        format!("{}; the last good state is kept", advisory::violation(v))
                    }
                    _ => e.to_string(),
                };
                self.refuse(
                    f,
                    Status::Discard,
                    format!(
                        "step from t = {} s to {target} s discarded: {why} (at t = {} s). {RECOVERY}",
                        self.time, self.time
                    ),
                )
            }
            // Refused before anything changed (a non-finite input; a step too short to move the
            // time, e.g. h = 1e-300): fmi2Error, and the instance stays usable (stepComplete).
            Err(e @ (SimError::Input { .. } | SimError::TimeNotAhead { .. })) => {
                self.refuse(f, Status::Error, e.to_string())
            }
            Err(e) => {
                self.state = FmiState::Error;
                self.refuse(f, Status::Error, format!("{e}. {AFTER_ERROR}"))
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
}
