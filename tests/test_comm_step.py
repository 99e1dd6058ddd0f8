"""The tank's motion inside a communication step is smooth: the paper's lateral sine
(tank.y = 0.1 m · sin(2π · 0.5 Hz · t), 4 s) gives the same lateral force at communication
steps of 10 ms and 1 ms (issue 3, item 4): no spikes at communication points.

Measure: both runs are compared on the common 10 ms grid,
    e = RMS(force.y[1 ms] − force.y[10 ms]) / RMS(force.y[10 ms])  <  1 %.
Both runs use the same input table, sampled every 1 ms (a divisor of both steps), so the FMU
sees exact samples of the sine at every communication point.

Two ways a master gives the motion (both tested):
- velocityInputs = True: poses and world velocities at every communication point; the liquid
  starts moving with the tank's initial velocity (2π f A = 0.314 m/s at t = 0), so the whole
  run is compared.
- velocityInputs = False (poses only, the default): the FMU reconstructs the path from the
  pose samples. In the first communication steps it has too few samples to extrapolate from
  (one sample: it holds the pose), so the path there departs from the sine, by an amount that
  depends on h by construction, and the liquid gets a start-up pressure transient that decays
  with the bulk-viscosity time c/k = 0.01 s. The comparison therefore starts at SKIP_POSE_ONLY
  (50 such times later): a spike at communication points would recur at every step and still
  show.
"""

import numpy as np
import pytest

import scenes

# --- Run settings (coarsen or shorten here if the runs are too slow for CI) --------------------
PARAMETERS = {"mesh.nx": 2, "mesh.ny": 2, "mesh.nz": 2}
STOP_TIME = 4.0  # [s]; the paper's 4 s
COARSE, FINE = 0.01, 0.001  # communication steps [s]
TOLERANCE = 0.01  # RMS of the difference / RMS of the force
SKIP_POSE_ONLY = 0.5  # [s] of start-up not compared with poses-only inputs (see the docstring)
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
