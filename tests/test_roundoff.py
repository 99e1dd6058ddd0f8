"""Round-off must not grow: two runs whose inputs differ by far less than any measurement
(what happens when a master accumulates t += h and interpolates its input table there)
must stay together.

- An input perturbation of 1e-12 relative on a small multi-axis excitation (every pose
  channel a few per cent of its scale, 10 ms steps) stays below 1e-9 relative in every force,
  moment and centroid output over 1,000 steps.
- ``fmpy.simulate_fmu`` with an input table equals a Slave loop setting the same samples at
  the same communication points to 1e-9.

Today the default model misses the first: a perturbation grows (docs/decisions.md,
2026-12-18: the Newton tolerance puts ~1e-7 into each run, and an unstable discrete mode
amplifies asymmetries), so it is a strict expected failure — a pass fails the suite, so that
the marker goes when the model is fixed.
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
    reason="perturbations grow in the default model (docs/decisions.md, 2026-12-18)")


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


def largest_relative_difference(a: np.ndarray, b: np.ndarray) -> float:
    worst = 0.0
    for name in OUTPUTS:
        scale = max(np.abs(a[name]).max(), 1e-300)
        worst = max(worst, float(np.abs(a[name] - b[name]).max() / scale))
    return worst


@KNOWN_SHORT
def test_input_perturbation_of_1e12_stays_below_1e9(fmu_path):
    base = tankslosh.run_scene_slave(fmu_path, excitation(), output=OUTPUTS)
    perturbed = tankslosh.run_scene_slave(fmu_path, excitation(1.0 + EPS), output=OUTPUTS)
    assert largest_relative_difference(base, perturbed) < 1e-9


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
