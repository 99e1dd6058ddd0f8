"""The FMU's force in the band a vehicle model excites (0.5–20 Hz), against an incompressible
liquid in a rigid tank: small harmonic translations along z, y and x at fills h/D 0.3, 0.5,
0.7 (flat heads), steady |F_dyn| / (m a) from the FMU's force output through fmpy.

Targets: vertical within 2 % of 1; lateral and longitudinal within 3 % of linear potential
flow (tankslosh.potential_flow) outside ±5 % bands around its sloshing frequencies; a 3 m/s²
amplitude within 2 % of the 0.5 m/s² answer. The measured table is in docs/accuracy.md
(scripts/transmissibility.py).

The default (penalty) liquid does not meet these targets yet: its compression and wall-contact
modes lie at 3–12 Hz (docs/decisions.md, 2026-12-18). Each target test is therefore marked
as an expected failure, strictly: it fails the suite the day the model meets the target, so
that the marker is removed then.
"""

import pytest

import tankslosh
from tankslosh import transmissibility as tr

#: Frequencies [Hz] per axis: vertically the band from 0.5 to 20 Hz; horizontally from above
#: the modes that carry the mass, where potential flow has no anti-resonance (between the
#: modes its response passes through zero, and a relative error means nothing there).
FREQUENCIES = {
    "z": (0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0),
    "y": (2.5, 3.0, 5.0, 8.0, 12.0, 20.0),
    "x": (3.0, 5.0, 8.0, 12.0, 20.0),
}
TOLERANCE = {"z": 0.02, "y": 0.03, "x": 0.03}

KNOWN_SHORT = pytest.mark.xfail(
    strict=True,
    reason="the default penalty liquid misses the target: its compression and contact modes "
           "at 3-12 Hz, and the mesh's share of the higher sloshing modes (docs/accuracy.md, "
           "Transmissibility; docs/decisions.md, 2026-12-18)")


def errors(fmu_path, axis, fill, frequencies, acceleration=0.5, parameters=None):
    """(frequency, measured, reference, relative error) of each case (further FMU
    parameters by name)."""
    rows = []
    for f in frequencies:
        case = tr.HarmonicCase(axis, f, acceleration, fill, parameters=parameters or {})
        assert not tr.near_resonance(case), f"{f} Hz lies in a sloshing band at h/D {fill}"
        got = tr.run(fmu_path, case).ratio
        ref = tr.reference(case)
        rows.append((f, got, ref, got / ref - 1.0))
    return rows


def check(rows, tol):
    bad = [r for r in rows if not abs(r[3]) <= tol]
    assert not bad, "outside ±{:.0%}: ".format(tol) + ", ".join(
        f"{f:g} Hz {got:.4f} vs {ref:.4f} ({err:+.1%})" for f, got, ref, err in bad)


@KNOWN_SHORT
@pytest.mark.parametrize("fill", [0.3, 0.5, 0.7])
@pytest.mark.parametrize("axis", ["z", "y", "x"])
def test_transmissibility_matches_the_incompressible_liquid(fmu_path, axis, fill):
    freqs = FREQUENCIES[axis] if fill == 0.5 else FREQUENCIES[axis][1::2]
    check(errors(fmu_path, axis, fill, freqs), TOLERANCE[axis])


@pytest.mark.parametrize("axis", [pytest.param("z", marks=KNOWN_SHORT), "y"])
def test_large_amplitude_does_not_change_the_answer(fmu_path, axis):
    small = tr.run(fmu_path, tr.HarmonicCase(axis, 5.0, 0.5)).ratio
    large = tr.run(fmu_path, tr.HarmonicCase(axis, 5.0, 3.0)).ratio
    assert abs(large / small - 1.0) <= 0.02, (small, large)


@pytest.mark.parametrize("axis, frequencies", [("z", (3.0, 20.0)), ("y", (2.5, 8.0))])
def test_dilatation_moments_meet_the_band_targets_at_half_fill(fmu_path, axis, frequencies):
    """The vehicle-band option (not the default) keeps what it buys."""
    rows = errors(fmu_path, axis, 0.5, frequencies, parameters=tankslosh.VEHICLE_BAND_OPTION)
    check(rows, TOLERANCE[axis])


def test_fit_recovers_a_known_amplitude_beside_a_free_mode():
    """The fit itself: a drive component of amplitude 0.4 beside a free mode, an offset and a
    drift, sampled as the runs sample them."""
    import numpy as np

    t = np.arange(3.0, 5.0, 0.002)
    f = (7.0 + 0.01 * t + 0.4 * np.sin(2 * np.pi * 5.0 * t + 0.3)
         + 0.2 * np.cos(2 * np.pi * 0.4905 * t))
    assert tr.fit_amplitude(t, f, 5.0, [0.4905]) == pytest.approx(0.4, rel=1e-9)
    # without the free mode in the basis the estimate is off: the term matters
    assert abs(tr.fit_amplitude(t, f, 5.0) - 0.4) > 1e-6


def test_vertical_reference_is_rigid_and_lateral_tends_to_the_rigid_share():
    assert tr.reference(tr.HarmonicCase("z", 5.0)) == 1.0
    high = tr.reference(tr.HarmonicCase("y", 20.0))
    assert 0.40 < high < 0.41  # 1 - Σμ_n at half fill
    assert tr.near_resonance(tr.HarmonicCase("y", 0.50))
    assert not tr.near_resonance(tr.HarmonicCase("y", 3.0))
