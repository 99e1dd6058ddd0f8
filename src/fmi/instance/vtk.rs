//! VTK snapshots of a running instance ([`crate::output`]; see the module doc of [`super`]).

use super::Instance;
use crate::fmi::types::Status;
use crate::output::SnapshotSeries;

impl Instance {
    /// Starts the VTK snapshot series if `vtk.directory` is set (and the output has not
    /// failed before): directory, tank surface, the snapshot of the current time.
    pub(super) fn start_output(&mut self) {
        if self.output_failed {
            return;
        }
        let (Ok(Some(settings)), Some(simulation)) =
            (self.vtk_settings(), self.simulation.as_ref())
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
    pub(super) fn output_error(&mut self, directory: &str, error: &std::io::Error) {
        self.output = None;
        if !self.output_failed {
            self.output_failed = true;
            self.logger.log_always(
                Status::Warning,
                &format!(
                    "vtk.directory = \"{directory}\": cannot write the VTK output ({error}); VTK output is off for the rest of this run (the simulation continues)"
                ),
            );
        }
    }

    /// After a successful step: a snapshot when one is due.
    pub(super) fn write_output_if_due(&mut self) {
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
    pub(super) fn restore_output(&mut self) {
        let settings = self.vtk_settings().ok().flatten();
        if !self.is_initialized() || settings.is_none() || self.output_failed {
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

    /// The VTK snapshot series, if the output is on.
    pub fn output(&self) -> Option<&SnapshotSeries> {
        self.output.as_ref()
    }
}
