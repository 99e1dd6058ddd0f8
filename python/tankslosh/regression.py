"""The regression of the paper's two scenes: the run settings, the run and where its references
are. One source for tests/test_paper_scenes.py (which compares) and scripts/make_reference.py
(which regenerates tests/reference/), so that the test and its references cannot drift apart.
"""

from __future__ import annotations

import os

from .fmu import REPO_ROOT, run_scene
from .motion import scene
from .variables import CENTROID, CENTROID_TANK, FORCE, FORCE_TANK, MOMENT

# --- Run settings of the regression (edit here, then rerun scripts/make_reference.py)  ---------
#: FMU parameters of the regression runs (explicit, so that a change of the FMU's defaults
#: does not silently change what is compared; the rest are the FMU's defaults, recorded in the
#: reference's .json). Coarsen the mesh here if the runs are too slow for CI.
PARAMETERS = {"mesh.nx": 1, "mesh.ny": 3, "mesh.nz": 2}
#: Run length per scene [s]; None = the paper's full duration (4 s, 20 s). Shorten for CI if needed.
STOP_TIME = {"lateral": None, "longitudinal": None}
#: Communication step [s] (= output interval); None = the scene's (10 ms).
STEP = None
#: Keep every REFERENCE_EVERY-th output row in the reference CSV (10 ms · 5 = 50 ms: 40
#: samples per period of the lateral scene, 200 of the longitudinal one).
REFERENCE_EVERY = 5
#: Tolerance, see the module docstring of tests/test_paper_scenes.py.
RTOL = 1e-3
FLOOR = 1e-2
#: Compared columns (world and tank frame).
COLUMNS = CENTROID + CENTROID_TANK + FORCE + FORCE_TANK + MOMENT
# -----------------------------------------------------------------------------------------------

#: Where the references live: tests/reference/ of the checkout.
REFERENCE_DIR = os.path.join(REPO_ROOT or os.getcwd(), "tests", "reference")


def run_settings(name):
    """The scene and communication step of the regression run of one paper scene."""
    sc = scene(name)
    if STOP_TIME.get(name) is not None:
        sc = sc.with_(stop_time=STOP_TIME[name])
    step = sc.step if STEP is None else STEP
    return sc, step


def effective_parameters(model_description, overrides):
    """Every parameter's value in the run: the FMU's start values, updated by ``overrides``."""
    values = {}
    for v in model_description.modelVariables:
        if v.causality != "parameter" or v.start is None:
            continue
        if v.type == "Real":
            values[v.name] = float(v.start)
        elif v.type in ("Integer", "Enumeration"):
            values[v.name] = int(v.start)
        elif v.type == "Boolean":
            values[v.name] = str(v.start).lower() in ("true", "1")
        else:
            values[v.name] = v.start
    values.update(overrides)
    return values


def run(fmu_path, name, **simulate_kwargs):
    """The regression run of one paper scene: the compared columns, every REFERENCE_EVERY-th row
    (``simulate_kwargs`` go to fmpy.simulate_fmu, e.g. ``logger``)."""
    sc, step = run_settings(name)
    result = run_scene(fmu_path, sc, parameters=PARAMETERS, step=step, output=COLUMNS, **simulate_kwargs)
    return result[::REFERENCE_EVERY] if REFERENCE_EVERY > 1 else result


def reference_paths(name):
    """The reference CSV and its settings JSON of one scene."""
    return (os.path.join(REFERENCE_DIR, f"{name}.csv"), os.path.join(REFERENCE_DIR, f"{name}.json"))
