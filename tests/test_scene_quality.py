"""The paper's scenes as a vehicle model uses their force (issue 15, items 2 and 3): smooth
where the physics is smooth, symmetric where the motion is, independent of the communication
step, converged in the mesh, and the liquid inside the tank. Every run goes through
``fmpy.simulate_fmu`` (``tankslosh.run_scene``) with the default configuration; "twice as
fine" is 2×6×4 against the default 1×3×2.

The longitudinal scene (1 m, 0.1 Hz, 20 s):
- smooth: the part of force.x's spectrum above 2 Hz carries < 3 % of its RMS (about its mean);
- symmetric: peak |force.y| and |moment.x| below 1 % of peak |force.x| and |moment.y|;
- well posed: 5 ms against 10 ms communication steps within 3 % RMS of force.x;
- converged: twice as fine within 10 % RMS of force.x and 3 % of the centroid's swing;
- penetration (``contact.maxPenetration``) below 5 mm throughout.
The lateral scene (0.1 m, 0.5 Hz, 4 s): 10 ms against 1 ms communication steps within 1 % RMS
of force.y; twice as fine within 5 % RMS of force.y.

Differences are RMS over the coarser run's communication points (the finer run interpolated
there), relative to the RMS of the coarser run's force about its mean. The default penalty
liquid misses all but the moment's symmetry: those tests are strict expected failures, with
the values measured on 2026-12-24 in their reasons (the default after convergence by
prediction, the option before it; docs/decisions.md), so that a pass fails
the suite and the marker must go.
"""

import numpy as np
import pytest

import tankslosh

OUTPUTS = ["force.x", "force.y", "moment.x", "moment.y", "centroid.x", "contact.maxPenetration"]
TWICE_AS_FINE = {"mesh.nx": 2, "mesh.ny": 6, "mesh.nz": 4}


def short(measured: str):
    return pytest.mark.xfail(strict=True, reason=f"the default penalty liquid: {measured} "
                                                 "(docs/decisions.md, 2026-12-24)")


def run(fmu_path, name, parameters=None, **changes):
    result = tankslosh.run_scene(fmu_path, tankslosh.scene(name, **changes),
                                 parameters=parameters or {}, output=OUTPUTS)
    return {k: np.asarray(result[k], dtype=float) for k in ["time", *OUTPUTS]}


def rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def relative_rms_difference(coarse, fine, key) -> float:
    """RMS of fine − coarse at the coarse run's points, over the RMS of the coarse run's
    `key` about its mean."""
    other = np.interp(coarse["time"], fine["time"], fine[key])
    signal = coarse[key]
    return rms(other - signal) / rms(signal - signal.mean())


def share_above(t, signal, frequency) -> float:
    """The RMS of `signal`'s spectral components above `frequency` over its RMS about the
    mean (Parseval on the discrete spectrum)."""
    spectrum = np.abs(np.fft.rfft(signal - signal.mean())) ** 2
    f = np.fft.rfftfreq(len(signal), t[1] - t[0])
    return float(np.sqrt(spectrum[f > frequency].sum() / spectrum[1:].sum()))


@pytest.fixture(scope="module")
def longitudinal(fmu_path):
    return run(fmu_path, "longitudinal")


@pytest.fixture(scope="module")
def lateral(fmu_path):
    return run(fmu_path, "lateral")


def test_the_measures_see_what_they_measure():
    """A 0.1 Hz sine with 1 % of 5 Hz on it, sampled every 10 ms: 1 % above 2 Hz, and an
    interpolated copy with a 2 % offset is 2 %·√2 ≈ 2.8 % RMS away."""
    t = np.arange(0.0, 20.0, 0.01)
    signal = np.sin(2 * np.pi * 0.1 * t) + 0.01 * np.sin(2 * np.pi * 5.0 * t)
    assert share_above(t, signal, 2.0) == pytest.approx(0.01, rel=1e-3)
    coarse = {"time": t, "f": signal}
    fine = {"time": t[::2], "f": signal[::2] + 0.02}
    assert relative_rms_difference(coarse, fine, "f") == pytest.approx(0.02 * np.sqrt(2), rel=0.02)


@short("23 % of force.x's RMS above 2 Hz (the option: 15 %)")
def test_longitudinal_force_is_smooth(longitudinal):
    share = share_above(longitudinal["time"], longitudinal["force.x"], 2.0)
    assert share < 0.03, f"{share:.1%} of force.x's RMS above 2 Hz"


@short("peak |force.y| 46 % of peak |force.x| (the option: 57 %)")
def test_longitudinal_lateral_force_is_symmetric(longitudinal):
    ratio = np.abs(longitudinal["force.y"]).max() / np.abs(longitudinal["force.x"]).max()
    assert ratio < 0.01, f"peak |force.y| is {ratio:.1%} of peak |force.x|"


def test_longitudinal_roll_moment_is_symmetric(longitudinal):
    ratio = np.abs(longitudinal["moment.x"]).max() / np.abs(longitudinal["moment.y"]).max()
    assert ratio < 0.01, f"peak |moment.x| is {ratio:.1%} of peak |moment.y|"


@short("5 ms against 10 ms: 30 % RMS of force.x (the option: 19 %)")
def test_longitudinal_force_is_independent_of_the_communication_step(fmu_path, longitudinal):
    finer = run(fmu_path, "longitudinal", step=0.005)
    difference = relative_rms_difference(longitudinal, finer, "force.x")
    assert difference < 0.03, f"5 ms against 10 ms: {difference:.1%} RMS of force.x"


@pytest.fixture(scope="module")
def longitudinal_twice_as_fine(fmu_path):
    return run(fmu_path, "longitudinal", TWICE_AS_FINE)


@short("twice as fine: 35 % RMS of force.x (the option: 33 %)")
def test_longitudinal_force_is_converged_in_the_mesh(longitudinal, longitudinal_twice_as_fine):
    difference = relative_rms_difference(longitudinal, longitudinal_twice_as_fine, "force.x")
    assert difference < 0.10, f"twice as fine: {difference:.1%} RMS of force.x"


@short("twice as fine: the centroid 12 % of its swing apart (the option: 13 %)")
def test_longitudinal_centroid_is_converged_in_the_mesh(longitudinal, longitudinal_twice_as_fine):
    fine = np.interp(longitudinal["time"], longitudinal_twice_as_fine["time"],
                     longitudinal_twice_as_fine["centroid.x"])
    swing = np.ptp(longitudinal["centroid.x"])
    apart = np.abs(fine - longitudinal["centroid.x"]).max() / swing
    assert apart < 0.03, f"twice as fine: the centroid {apart:.1%} of its swing apart"


@short("406 mm (the option: 179 mm)")
def test_longitudinal_liquid_stays_in_the_tank(longitudinal):
    deepest = longitudinal["contact.maxPenetration"].max()
    assert deepest < 5e-3, f"penetration up to {1e3 * deepest:.1f} mm"


@short("10 ms against 1 ms: 3.9 % RMS of force.y (the option: 1.4 %)")
def test_lateral_force_is_independent_of_the_communication_step(fmu_path, lateral):
    finer = run(fmu_path, "lateral", step=0.001)
    difference = relative_rms_difference(lateral, finer, "force.y")
    assert difference < 0.01, f"10 ms against 1 ms: {difference:.1%} RMS of force.y"


@short("twice as fine: 12 % RMS of force.y (the option: 9.6 %)")
def test_lateral_force_is_converged_in_the_mesh(fmu_path, lateral):
    fine = run(fmu_path, "lateral", TWICE_AS_FINE)
    difference = relative_rms_difference(lateral, fine, "force.y")
    assert difference < 0.05, f"twice as fine: {difference:.1%} RMS of force.y"
