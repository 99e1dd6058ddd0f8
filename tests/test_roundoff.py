"""Round-off must not grow: two runs whose inputs differ by far less than any measurement
(what happens when a master accumulates t += h and interpolates its input table there)
must stay together.

- An input perturbation of 1e-12 relative on a small multi-axis excitation (every pose
  channel a few per cent of its scale, 10 ms steps) stays below 1e-9 relative in every force,
  moment and centroid output over 1,000 steps.
- ``fmpy.simulate_fmu`` with an input table equals a Slave loop setting the same samples at
  the same communication points to 1e-9.

Today the default model misses the first, so it is a strict expected failure (a pass fails
the suite, so that the marker goes when the model is fixed). What makes it grow
(docs/decisions.md, 2026-12-24): the default Newton iteration's two shortcuts, a
single-precision solve (each correction rounded to 24 bits) and Broyden's secant updates
(which divide by the last correction), make each step a rough function of its inputs; with
both off (``solver.singlePrecision``, ``solver.secantUpdates``) the perturbation stays at
round-off for 8 s, which a test below holds, and then grows during the wall impacts of the
last 1.5 s.
"""

import math

import numpy as np
import pytest

import tankslosh
from tankslosh import motion

STEPS = 1000
DT = 0.01
EPS = 1e-12
OUTPUTS = [f"{q}.{a}" for q in ("force", "moment", "centroid") for a in "xyz"]
#: Amplitude [m or rad] and frequency [Hz] of each pose channel (x, y, z, roll, pitch, yaw).
CHANNELS = ((0.02, 0.31), (0.02, 0.47), (0.005, 1.7), (0.01, 0.53), (0.005, 0.23), (0.005, 0.19))

KNOWN_SHORT = pytest.mark.xfail(
    strict=True,
    reason="perturbations grow in the default model: its single-precision solves and secant "
           "updates, then the wall impacts (docs/decisions.md, 2026-12-24)")


def excitation(scale: float = 1.0) -> tankslosh.Scene:
    """The small multi-axis excitation, every channel multiplied by `scale`."""
    def law(k):
        amp, f = CHANNELS[k]
        w = 2.0 * math.pi * f

        def channel(t):
            a = scale * amp
            return a * np.sin(w * t), a * w * np.cos(w * t), -a * w * w * np.sin(w * t)

        return channel

    return tankslosh.Scene(f"multi-axis x{scale!r}", STEPS * DT, DT,
                           motion.from_channels({k: law(k) for k in range(6)}))


def relative_differences(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The largest relative difference over the outputs up to each communication point."""
    worst = np.zeros(len(a))
    for name in OUTPUTS:
        scale = max(np.abs(a[name]).max(), 1e-300)
        worst = np.maximum(worst, np.abs(a[name] - b[name]) / scale)
    return np.maximum.accumulate(worst)


def largest_relative_difference(a: np.ndarray, b: np.ndarray) -> float:
    return float(relative_differences(a, b)[-1])


@KNOWN_SHORT
def test_input_perturbation_of_1e12_stays_below_1e9(fmu_path):
    base = tankslosh.run_scene_slave(fmu_path, excitation(), output=OUTPUTS)
    perturbed = tankslosh.run_scene_slave(fmu_path, excitation(1.0 + EPS), output=OUTPUTS)
    assert largest_relative_difference(base, perturbed) < 1e-9


def test_smooth_newton_keeps_the_perturbation_at_round_off_until_the_impacts(fmu_path):
    """With single precision and secant updates off, the 1e-12 perturbation stays below 1e-9
    over the first 800 steps (measured: 1.1e-10; the default model: 3.3e-5 by then) and below
    1e-7 over all 1,000 (measured: 3.2e-8; the default: 1.0e-3). What remains grows from 8.5 s
    on, while the liquid hits the walls: the exact discrete map's own transient growth there
    (docs/decisions.md, 2026-12-24), which the target above still waits for."""
    base = tankslosh.run_scene_slave(fmu_path, excitation(), parameters=tankslosh.SMOOTH_NEWTON,
                                     output=OUTPUTS)
    perturbed = tankslosh.run_scene_slave(fmu_path, excitation(1.0 + EPS),
                                          parameters=tankslosh.SMOOTH_NEWTON, output=OUTPUTS)
    growth = relative_differences(base, perturbed)
    assert len(growth) == STEPS + 1
    assert growth[800] < 1e-9, f"{growth[800]:.2e} after 800 steps"
    assert growth[-1] < 1e-7, f"{growth[-1]:.2e} after {STEPS} steps"


def test_simulate_fmu_equals_a_slave_loop_over_the_same_samples(fmu_path):
    sc = excitation()
    table = tankslosh.run_scene(fmu_path, sc, output=OUTPUTS)
    loop = tankslosh.run_scene_slave(fmu_path, sc, output=OUTPUTS)
    assert largest_relative_difference(table, loop) < 1e-9


def test_identical_inputs_give_identical_outputs(fmu_path):
    """The comparison itself, and determinism: the same inputs twice, to the bit."""
    sc = excitation().with_(stop_time=1.0)
    a = tankslosh.run_scene_slave(fmu_path, sc, output=OUTPUTS)
    b = tankslosh.run_scene_slave(fmu_path, sc, output=OUTPUTS)
    assert largest_relative_difference(a, b) == 0.0
    shifted = b.copy()
    shifted["force.y"][-1] *= 1.0 + 1e-6
    assert largest_relative_difference(a, shifted) > 1e-7
