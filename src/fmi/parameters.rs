//! The FMU's parameter set: the simulation's configuration and the FMI layer's own settings.
//! Every parameter row of the variable table ([`super::variables`]) binds to one field here, so
//! a new parameter is a field (with its default and check) and one table row.

use crate::config::{ParameterError, SimulationConfig};
use crate::output::sample::POINTS_PER_EDGE_RANGE;
use crate::output::OutputSettings;

/// The VTK snapshot settings (`vtk.*`), see [`crate::output`].
#[derive(Clone, Debug, PartialEq)]
pub struct VtkParameters {
    /// Output directory; empty (the default) = no output.
    pub directory: String,
    /// Time between snapshots \[s\], default 0.1.
    pub interval: f64,
    /// Samples per element edge, default 6: it keeps the sampled volume within about 0.3 % of
    /// the liquid's on the default mesh (5 straight segments per curved element edge).
    pub points_per_edge: usize,
}

/// Every parameter of the FMU.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameters {
    /// The simulation's configuration (its defaults are the start values).
    pub simulation: SimulationConfig,
    /// Fill as a fraction of the tank's volume, heads included (`fill.volumeFraction`): when
    /// not 0 it sets the fill height instead of `fill.height`; default 0 (not used).
    pub fill_volume_fraction: f64,
    /// Whether `tank.v*`/`tank.w*` are passed to the simulation at every communication point
    /// (they always are at initialization); default false.
    pub velocity_inputs: bool,
    pub vtk: VtkParameters,
}

impl Default for Parameters {
    fn default() -> Self {
        Parameters {
            simulation: SimulationConfig::default(),
            fill_volume_fraction: 0.0,
            velocity_inputs: false,
            vtk: VtkParameters { directory: String::new(), interval: 0.1, points_per_edge: 6 },
        }
    }
}

impl Parameters {
    /// The checked configuration: the first invalid parameter is returned with its allowed
    /// range (the simulation's parameters first, then the FMI layer's).
    /// The fill height comes from `fill.volumeFraction` when it is not 0.
    pub fn simulation_config(&self) -> Result<SimulationConfig, ParameterError> {
        let mut config = self.simulation.clone();
        let fraction = self.fill_volume_fraction;
        if fraction != 0.0 {
            if !(fraction > 0.0 && fraction < 1.0) {
                return Err(ParameterError {
                    name: "fill.volumeFraction",
                    value: fraction,
                    allowed: "0 < fill.volumeFraction < 1, or 0 to use fill.height".to_string(),
                });
            }
            // The tank is checked first: the height of a fraction needs a valid tank.
            SimulationConfig { fill_height: config.tank.radius, ..config.clone() }.validate()?;
            config.fill_height = config.tank.fill_height_for_volume_fraction(fraction);
        }
        config.validate()?;
        self.vtk_settings()?;
        Ok(config)
    }

    /// The VTK output settings: `None` when the directory is empty (no output). The interval
    /// and the points per edge are checked whether or not the output is on, like every
    /// parameter.
    pub fn vtk_settings(&self) -> Result<Option<OutputSettings>, ParameterError> {
        let VtkParameters { directory, interval, points_per_edge } = &self.vtk;
        if !(*interval > 0.0 && interval.is_finite()) {
            return Err(ParameterError {
                name: "vtk.interval",
                value: *interval,
                allowed: "vtk.interval > 0 s".to_string(),
            });
        }
        let range = POINTS_PER_EDGE_RANGE;
        if !range.contains(points_per_edge) {
            return Err(ParameterError {
                name: "vtk.pointsPerEdge",
                value: *points_per_edge as f64,
                allowed: format!("vtk.pointsPerEdge in {}..{}", range.start(), range.end()),
            });
        }
        Ok((!directory.is_empty()).then(|| OutputSettings {
            directory: directory.into(),
            interval: *interval,
            points_per_edge: *points_per_edge,
        }))
    }
}
