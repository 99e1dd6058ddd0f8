"""The tank's motion inside a communication step is smooth: the paper's lateral sine
(tank.y = 0.1 m · sin(2π · 0.5 Hz · t), 4 s) gives the same lateral force at communication
steps of 10 ms and 1 ms: no spikes at communication points.

Measure: both runs are compared on the common 10 ms grid,
    e = RMS(force.y[1 ms] − force.y[10 ms]) / RMS(force.y[10 ms])  <  1 %.
Both runs use the same input table, sampled every 1 ms (a divisor of both steps), so the FMU
sees exact samples of the sine at every communication point.

Two ways a master gives the motion (both tested, both compared over the whole run):
- velocityInputs = True: poses and world velocities at every communication point;
- velocityInputs = False (poses only, the default): the FMU reconstructs the path from the
  pose samples (quartic extrapolation, see src/tank/motion.rs); the velocity columns of the
  table still give the initial velocity at initialization (2π f A = 0.314 m/s at t = 0).
Measured on 2026-12-14: 0.05 % (poses only). Before the fix of the lost initial velocity
(regression test in src/tank/motion.rs) this was 34 %.
"""

import numpy as np
import pytest

import tankslosh as scenes

# --- Run settings (coarsen or shorten here if the runs are too slow for CI) --------------------
# The internal step is pinned to the fine communication step in BOTH runs (solver.maxStep), so
# that the two runs integrate on the same internal time grid and differ only in how the FMU
# reconstructs the tank's motion between communication points: that is what this test is
# about. (The integrator's own step-size error is a separate matter, measured by
# scripts/benchmark.py.) The coarsest mesh keeps the 2 × 4000 internal steps quick.
PARAMETERS = {"mesh.nx": 1, "mesh.ny": 1, "mesh.nz": 1, "solver.maxStep": 0.001}
STOP_TIME = 4.0  # [s]; the paper's 4 s
COARSE, FINE = 0.01, 0.001  # communication steps [s]
TOLERANCE = 0.01  # RMS of the difference / RMS of the force
SKIP_POSE_ONLY = 0.0  # [s] of start-up not compared with poses-only inputs (none needed)
# -----------------------------------------------------------------------------------------------


def lateral_force(fmu_path, step, velocity_inputs):
    sc = scenes.scene("lateral", stop_time=STOP_TIME)
    params = dict(PARAMETERS, **{"motion.velocityInputs": velocity_inputs})
    return scenes.run_scene(fmu_path, sc, parameters=params, step=step, input_dt=FINE, output=["force.y"])


@pytest.mark.parametrize("velocity_inputs", [True, False], ids=["velocity-inputs", "poses-only"])
def test_lateral_force_independent_of_communication_step(fmu_path, velocity_inputs):
    coarse = lateral_force(fmu_path, COARSE, velocity_inputs)
    fine = lateral_force(fmu_path, FINE, velocity_inputs)
    ratio = int(round(COARSE / FINE))
    fine_on_coarse = fine[::ratio]
    assert fine_on_coarse.size == coarse.size
    np.testing.assert_allclose(fine_on_coarse["time"], coarse["time"], rtol=0, atol=1e-9)

    keep = coarse["time"] >= (0.0 if velocity_inputs else SKIP_POSE_ONLY) - 1e-9
    fc = np.asarray(coarse["force.y"][keep], dtype=float)
    ff = np.asarray(fine_on_coarse["force.y"][keep], dtype=float)
    assert np.all(np.isfinite(fc)) and np.all(np.isfinite(ff))
    rms = float(np.sqrt(np.mean(fc ** 2)))
    assert rms > 0, "no lateral force at all"
    err = float(np.sqrt(np.mean((ff - fc) ** 2))) / rms
    worst = int(np.argmax(np.abs(ff - fc)))
    assert err < TOLERANCE, (
        f"force.y at h = {FINE} s against h = {COARSE} s: RMS difference {100 * err:.2f} % of the RMS force "
        f"{rms:.4g} N (limit {100 * TOLERANCE:g} %); largest difference {ff[worst] - fc[worst]:.4g} N "
        f"at t = {coarse['time'][keep][worst]:.3f} s")
