//! A series of liquid snapshots in one directory, written while a simulation runs.
//!
//! Files (all in `directory`, created if missing):
//!
//! | file                  | when                                                   |
//! |-----------------------|--------------------------------------------------------|
//! | `tank.vtu`            | once, when the series starts: the tank's inner surface, tank frame |
//! | `liquid_NNNNNN.vtu`   | snapshot number NNNNNN (0, 1, …): the sampled liquid, tank frame |
//! | `liquid.pvd`          | rewritten after every snapshot: every snapshot with its time |
//!
//! Snapshot times: the start time t0, then the first communication point at or after each
//! multiple t0 + k·interval (a communication point passing several multiples at once writes
//! one snapshot). With a communication step that divides the interval the snapshots fall
//! exactly on the multiples. Because `liquid.pvd` is rewritten (atomically) after every
//! snapshot, a run that stops early still leaves a readable series.
//!
//! A rewind (fmi2SetFMUstate to an earlier time) drops the entries after the restored time;
//! the next snapshots overwrite their files.

use super::sample::{LiquidSampler, SampledLiquid};
use super::vtk;
use crate::simulation::Simulation;
use std::io;
use std::path::PathBuf;

/// Name of the collection file.
pub const COLLECTION_FILE: &str = "liquid.pvd";
/// Name of the tank surface file.
pub const TANK_FILE: &str = "tank.vtu";

/// What to write and how often.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputSettings {
    /// Output directory; relative paths are relative to the process's working directory.
    pub directory: PathBuf,
    /// Time between snapshots \[s\] (> 0).
    pub interval: f64,
    /// Samples per element edge.
    pub points_per_edge: usize,
}

/// The file name of snapshot `index`.
pub fn snapshot_file(index: usize) -> String {
    format!("liquid_{index:06}.vtu")
}

/// A running snapshot series.
pub struct SnapshotSeries {
    settings: OutputSettings,
    sampler: LiquidSampler,
    start_time: f64,
    /// The next multiple k of the interval after t0 to write at.
    next_multiple: u64,
    /// (time, file) of every snapshot written, in time order.
    entries: Vec<(f64, String)>,
    /// Reused sampling buffers.
    buffer: SampledLiquid,
}

impl SnapshotSeries {
    /// Starts a series: creates the directory, writes `tank.vtu` and the snapshot of the
    /// simulation's current time (t0), and the collection.
    pub fn start(settings: OutputSettings, simulation: &Simulation) -> io::Result<Self> {
        std::fs::create_dir_all(&settings.directory)?;
        vtk::write_tank_file(&settings.directory.join(TANK_FILE), &simulation.model().shape)?;
        let sampler = LiquidSampler::new(simulation.model(), settings.points_per_edge);
        let mut series = SnapshotSeries {
            settings,
            sampler,
            start_time: simulation.time(),
            next_multiple: 1,
            entries: Vec::new(),
            buffer: SampledLiquid::default(),
        };
        series.write_snapshot(simulation)?;
        Ok(series)
    }

    /// The settings.
    pub fn settings(&self) -> &OutputSettings {
        &self.settings
    }

    /// The sampler.
    pub fn sampler(&self) -> &LiquidSampler {
        &self.sampler
    }

    /// (time, file) of every snapshot in the collection.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    fn tolerance(&self, t: f64) -> f64 {
        1e-9 * t.abs().max(1.0) + 1e-6 * self.settings.interval
    }

    /// How many whole intervals after t0 time t is (with a small tolerance).
    fn multiples_at(&self, t: f64) -> u64 {
        let k = ((t - self.start_time + self.tolerance(t)) / self.settings.interval).floor();
        if k > 0.0 {
            k as u64
        } else {
            0
        }
    }

    /// Writes a snapshot if the simulation's time has reached the next multiple of the
    /// interval. Returns whether one was written.
    pub fn after_step(&mut self, simulation: &Simulation) -> io::Result<bool> {
        let t = simulation.time();
        let due = self.start_time + self.next_multiple as f64 * self.settings.interval;
        if t + self.tolerance(t) < due {
            return Ok(false);
        }
        self.write_snapshot(simulation)?;
        Ok(true)
    }

    /// After a restore to the simulation's (earlier or later) time: drops the entries after
    /// it and schedules the next snapshot at the next multiple.
    pub fn rewind(&mut self, simulation: &Simulation) -> io::Result<()> {
        let t = simulation.time();
        let tolerance = self.tolerance(t);
        self.entries.retain(|(time, _)| *time <= t + tolerance);
        self.next_multiple = self.multiples_at(t) + 1;
        vtk::write_collection_file(&self.settings.directory.join(COLLECTION_FILE), &self.entries)
    }

    /// Writes the snapshot of the simulation's current time now, and the collection.
    pub fn write_snapshot(&mut self, simulation: &Simulation) -> io::Result<()> {
        let (x, v) = simulation.coordinates();
        self.sampler.sample_into(
            simulation.model(),
            x,
            v,
            &simulation.tank(),
            simulation.config().liquid.bulk_modulus,
            simulation.time(),
            &mut self.buffer,
        );
        let file = snapshot_file(self.entries.len());
        vtk::write_liquid_file(&self.settings.directory.join(&file), &self.sampler, &self.buffer)?;
        self.entries.push((simulation.time(), file));
        self.next_multiple = self.multiples_at(simulation.time()) + 1;
        vtk::write_collection_file(&self.settings.directory.join(COLLECTION_FILE), &self.entries)
    }

    /// The last sampled liquid (that of the last snapshot written).
    pub fn last_sample(&self) -> &SampledLiquid {
        &self.buffer
    }
}
