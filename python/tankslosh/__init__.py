"""TankSlosh from Python: drive TankSlosh.fmu (liquid sloshing in railway tank cars, FMI 2.0
co-simulation) along prescribed tank motions and turn its force and moment into axle loads.

>>> import tankslosh as ts
>>> fmu = ts.locate_fmu()                       # built by scripts/build_fmu.sh, or pass a path
>>> sc = ts.motion.braking(decel=1.5, speed=25.0, stop_time=20.0)
>>> result = ts.run_scene(fmu, sc, parameters={"motion.velocityInputs": True})
>>> ts.to_dataframe(result)["force.x"].abs().max()

Modules:

- :mod:`tankslosh.motion`: every motion law (the paper's scenes, braking and buffing, curve
  entry with cant, track irregularity, steps and pulses, your own) as pose, velocity and
  acceleration functions of time;
- :mod:`tankslosh.fmu`: the FMU wrapper (locator, input tables, runs, stepping instances by
  variable name, results as numpy structured arrays or pandas DataFrames);
- :mod:`tankslosh.sloshing`: frequency and damping from a record, sloshing mass, quasi-static
  shift, reference values of potential flow;
- :mod:`tankslosh.loads`: bogie, axle and wheel loads of a 4-axle tank car for any motion,
  front–rear and left–right transfer;
- :mod:`tankslosh.train`: the two-way coupled example of a wagon braked by a locomotive;
- :mod:`tankslosh.sweep`: parameter studies on dask.distributed;
- :mod:`tankslosh.render`: pictures of the liquid from the FMU's VTK output;
- :mod:`tankslosh.perf`: what the report generators in scripts/ share;
- :mod:`tankslosh.variables`: the FMU's variable names.
"""

from . import motion, variables
from .fmu import (REPO_ROOT, Progress, SceneStepper, Slave, default_fmu_path, drive, extract, guarded_run,
                  input_table, locate_fmu, parse_params, read_csv, result_array, run_scene, run_scene_slave,
                  summary, time_grid, to_dataframe, write_csv)
from .motion import PAPER_SCENES, SCENES, Scene, scene
from .variables import (AXES, CENTROID, CENTROID_TANK, FORCE, FORCE_MEAN, FORCE_TANK, INPUTS, LIQUID,
                        MODEL_IDENTIFIER, MOMENT, MOMENT_TANK, OUTPUTS, POSE_INPUTS, SMOOTH_NEWTON,
                        VEHICLE_BAND_OPTION,
                        VELOCITY_INPUTS)

__all__ = [
    "motion", "variables", "REPO_ROOT", "Progress", "SceneStepper", "Slave", "default_fmu_path", "drive",
    "extract", "guarded_run", "input_table", "locate_fmu", "parse_params", "read_csv", "result_array",
    "run_scene", "run_scene_slave", "summary", "time_grid", "to_dataframe", "write_csv", "PAPER_SCENES",
    "SCENES", "Scene", "scene", "AXES", "CENTROID", "CENTROID_TANK", "FORCE", "FORCE_MEAN", "FORCE_TANK",
    "INPUTS", "LIQUID", "MODEL_IDENTIFIER", "MOMENT", "MOMENT_TANK", "OUTPUTS", "POSE_INPUTS",
    "SMOOTH_NEWTON", "VEHICLE_BAND_OPTION", "VELOCITY_INPUTS",
]
