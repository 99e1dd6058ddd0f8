"""Regression: the paper's two scenes (tankslosh.motion: lateral 0.5 Hz, 0.1 m, 4 s;
longitudinal 0.1 Hz, 1 m, 20 s) run through ``fmpy.simulate_fmu`` with an input table and
match the reference CSVs in tests/reference/, which scripts/make_reference.py writes with the
settings of tankslosh.regression (it imports them from there too: one source).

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

The run must not raise a single warning of the FMU's validity guards or input checks (issue 17):
the scenes are the model's home ground, and a guard that fires there is set too tight.

When a change of the results is intended, regenerate the references
(``.venv/bin/python scripts/make_reference.py``) and say why in the commit.
"""

import json
import os

import numpy as np
import pytest

import tankslosh as ts
from tankslosh.regression import (COLUMNS, FLOOR, PARAMETERS, REFERENCE_EVERY, RTOL, effective_parameters,
                                  reference_paths, run, run_settings)

@pytest.mark.parametrize("name", ts.PAPER_SCENES)
def test_paper_scene_matches_reference(fmu_path, model_description, name):
    csv_path, meta_path = reference_paths(name)
    if not (os.path.isfile(csv_path) and os.path.isfile(meta_path)):
        pytest.fail(f"reference missing: run scripts/make_reference.py ({csv_path})", pytrace=False)
    with open(meta_path) as f:
        meta = json.load(f)
    sc, step = run_settings(name)
    # parameters added to the FMU after the reference was made are not compared: at their
    # defaults they must leave the run unchanged, which the comparison below checks
    now = effective_parameters(model_description, PARAMETERS)
    recorded_names = set(meta.get("parameters") or {})
    settings = {
        "stop_time": sc.stop_time,
        "step": step,
        "reference_every": REFERENCE_EVERY,
        "parameters": {k: v for k, v in now.items() if k in recorded_names},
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

    ref = ts.read_csv(csv_path)
    warnings = []

    def logger(env, instance, status, category, message):
        if status >= 1:  # fmi2Warning or worse: a guard or consistency warning
            warnings.append(message.decode(errors="replace") if isinstance(message, bytes) else str(message))

    got = run(fmu_path, name, logger=logger)
    assert not warnings, f"scene {name}: the FMU warned: {warnings}"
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
