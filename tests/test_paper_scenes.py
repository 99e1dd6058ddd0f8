"""Regression: the paper's two scenes (scripts/scenes.py: lateral 0.5 Hz, 0.1 m, 4 s;
longitudinal 0.1 Hz, 1 m, 20 s) run through ``fmpy.simulate_fmu`` with an input table and
match the reference CSVs in tests/reference/, which scripts/make_reference.py writes with the
settings at the top of this file (it imports them from here: one source).

Tolerance. Every compared column c must satisfy

    max_t |c(t) − c_ref(t)|  ≤  RTOL · scale(c_ref),
    scale = max(peak-to-peak of c_ref over the run, FLOOR · max_t |c_ref(t)|),

with RTOL = 1e-3 (0.1 %) and FLOOR = 1e-2. Why: the reference comes from the same model, so
the only legitimate differences are floating-point ones (another CPU's FMA use, another libm,
another compiler version), which stay near round-off (≲ 1e-9 relative) over these smooth,
forced 4 s and 20 s responses; a change of the physics or the numerics (mesh, quadrature, the
(J − 1) rule, contact law, integrator, the input reconstruction) moves the peaks by 1 % or
more. 0.1 % of the signal's swing lies between the two by a factor of about 10 on the side of
real changes and 10⁶ on the side of round-off. The floor keeps nearly constant columns
(force.z ≈ −m g, centroid.z) from getting a tolerance of nothing: their tolerance is 1e-5 of
their magnitude (about 4 N of 3.6e5 N, 6 µm of 0.59 m).

When a change of the results is intended, regenerate the references
(``.venv/bin/python scripts/make_reference.py``) and say why in the commit.
"""

import json
import os

import numpy as np
import pytest

import scenes

# --- Run settings of the regression (edit here, then rerun scripts/make_reference.py) ---------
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
#: Tolerance, see the module docstring.
RTOL = 1e-3
FLOOR = 1e-2
#: Compared columns (world and tank frame).
COLUMNS = scenes.CENTROID + scenes.CENTROID_TANK + scenes.FORCE + scenes.FORCE_TANK + scenes.MOMENT
# -----------------------------------------------------------------------------------------------

REFERENCE_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "reference")


def run_settings(name):
    """The scene and communication step of the regression run of one paper scene."""
    sc = scenes.scene(name)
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


def run(fmu_path, name):
    sc, step = run_settings(name)
    result = scenes.run_scene(fmu_path, sc, parameters=PARAMETERS, step=step, output=COLUMNS)
    return result[::REFERENCE_EVERY] if REFERENCE_EVERY > 1 else result


def reference_paths(name):
    return (os.path.join(REFERENCE_DIR, f"{name}.csv"), os.path.join(REFERENCE_DIR, f"{name}.json"))


@pytest.mark.parametrize("name", scenes.PAPER_SCENES)
def test_paper_scene_matches_reference(fmu_path, model_description, name):
    csv_path, meta_path = reference_paths(name)
    if not (os.path.isfile(csv_path) and os.path.isfile(meta_path)):
        pytest.fail(f"reference missing: run scripts/make_reference.py ({csv_path})", pytrace=False)
    with open(meta_path) as f:
        meta = json.load(f)
    sc, step = run_settings(name)
    settings = {
        "stop_time": sc.stop_time,
        "step": step,
        "reference_every": REFERENCE_EVERY,
        "parameters": effective_parameters(model_description, PARAMETERS),
    }
    recorded = {k: meta.get(k) for k in settings}
    if recorded != settings:
        diff = {k: (recorded[k], settings[k]) for k in settings if recorded[k] != settings[k]}
        if "parameters" in diff:
            a, b = diff.pop("parameters")
            a = a or {}
            diff["parameters"] = {k: (a.get(k), b.get(k)) for k in set(a) | set(b) if a.get(k) != b.get(k)}
        pytest.fail(f"reference {meta_path} was made with other settings (reference, now): {diff}; "
                    "run scripts/make_reference.py", pytrace=False)

    ref = scenes.read_csv(csv_path)
    got = run(fmu_path, name)
    assert got.size == ref.size, f"{got.size} output rows, the reference has {ref.size}"
    np.testing.assert_allclose(got["time"], ref["time"], rtol=0, atol=1e-9)

    failures = []
    for col in COLUMNS:
        assert col in ref.dtype.names, f"reference lacks {col}: run scripts/make_reference.py"
        r, g = ref[col], got[col]
        assert np.all(np.isfinite(g)), f"{col}: non-finite output"
        scale = max(np.ptp(r), FLOOR * np.max(np.abs(r)))
        err = np.max(np.abs(g - r))
        if not err <= RTOL * scale:
            i = int(np.argmax(np.abs(g - r)))
            failures.append(f"{col}: max error {err:.4g} at t = {ref['time'][i]:.3f} s "
                            f"(got {g[i]:.6g}, reference {r[i]:.6g}); tolerance {RTOL * scale:.4g}")
    assert not failures, f"scene {name} differs from {csv_path}:\n" + "\n".join(failures)
