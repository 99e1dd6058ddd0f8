"""Accurate sloshing through the FMU (issue "Accurate sloshing"): with the FMU's DEFAULT mesh,
quadrature and (J − 1) rule, the first transverse and longitudinal sloshing frequencies,
the sloshing masses and the quasi-static load shift match linear potential flow and statics,
and a ten times stiffer penalty does not lock.

Reference values and estimators: tankslosh.sloshing (values copied from the project's method
notes §6, with their source there). Tolerances are the issue's: frequencies 2 %, sloshing
masses 10 %, lateral quasi-static shift 3 %, longitudinal 5 %, locking 1 %, damping ratio of
the first transverse mode below 2 %.

Setup: R = 1.4 m, L = 12 m, flat heads (the FMU's defaults), frictionless (default).
Free sloshing: a 2 cm quintic-smoothstep displacement of the tank in half a period, then
still for 5 (transverse) or 4 (longitudinal) periods; the centroid is fitted with a damped
sinusoid. Quasi-static: the acceleration ramped over 2.5 periods and held, the tank-frame
centroid averaged over two whole periods.
"""

import math

import pytest

from tankslosh import sloshing

DEFAULTS = {}  # the FMU's default mesh and solver: nothing overridden
STIFF = {"liquid.bulkModulus": 1.0e7}  # ten times the default penalty

_cache = {}


def transverse(fmu_path, h_over_d, extra=None):
    key = ("T", h_over_d, tuple(sorted((extra or {}).items())))
    if key not in _cache:
        params = dict(DEFAULTS, **{"fill.height": h_over_d * 2 * sloshing.R}, **(extra or {}))
        _cache[key] = sloshing.free_sloshing(fmu_path, "y", params, sloshing.transverse_frequency(h_over_d))
    return _cache[key]


def longitudinal(fmu_path, extra=None):
    key = ("L", tuple(sorted((extra or {}).items())))
    if key not in _cache:
        params = dict(DEFAULTS, **(extra or {}))
        _cache[key] = sloshing.free_sloshing(fmu_path, "x", params, sloshing.LONGITUDINAL_FREQUENCY_HALF, periods=4)
    return _cache[key]


@pytest.mark.parametrize("h_over_d", [0.5, 0.3, 0.7])
def test_transverse_frequency(fmu_path, h_over_d):
    run = transverse(fmu_path, h_over_d)
    expected = sloshing.transverse_frequency(h_over_d)
    err = run.frequency / expected - 1
    print(f"h/D {h_over_d}: {run.frequency:.4f} Hz against {expected:.4f} Hz ({100 * err:+.2f} %)")
    assert run.fit.rms_residual < 0.1, "the centroid is not a single damped sinusoid"
    assert abs(err) < 0.02


def test_longitudinal_frequency(fmu_path):
    run = longitudinal(fmu_path)
    err = run.frequency / sloshing.LONGITUDINAL_FREQUENCY_HALF - 1
    print(f"longitudinal: {run.frequency:.4f} Hz ({100 * err:+.2f} %)")
    assert abs(err) < 0.02


def test_sloshing_masses(fmu_path):
    t = transverse(fmu_path, 0.5).sloshing_mass_fraction
    x = longitudinal(fmu_path).sloshing_mass_fraction
    print(f"sloshing mass fractions: transverse {t:.3f} (0.569), longitudinal {x:.3f} (0.786)")
    assert abs(t / sloshing.TRANSVERSE_SLOSHING_MASS_HALF - 1) < 0.10
    assert abs(x / sloshing.LONGITUDINAL_SLOSHING_MASS_HALF - 1) < 0.10


def test_transverse_damping_is_small(fmu_path):
    zeta = transverse(fmu_path, 0.5).damping_ratio
    print(f"damping ratio of the first transverse mode: {zeta:.5f}")
    assert -0.002 < zeta < 0.02


@pytest.mark.parametrize("h_over_d", [0.5, 0.3])
def test_lateral_quasi_static_shift(fmu_path, h_over_d):
    h = h_over_d * 2 * sloshing.R
    accel = 0.1 * sloshing.G
    run = sloshing.quasi_static(fmu_path, "y", accel, dict(DEFAULTS, **{"fill.height": h}),
                                1 / sloshing.transverse_frequency(h_over_d))
    dy, dz = sloshing.lateral_shift(h, accel)
    print(f"h/D {h_over_d}: Δy {run.shift[1]:.5f} m ({dy:.5f}), Δz {run.shift[2]:.5f} m ({dz:.5f})")
    assert abs(run.shift[1] / dy - 1) < 0.03
    # Δz: the right sign and size (it is a twentieth of Δy; 10 %)
    assert run.shift[2] > 0 and abs(run.shift[2] / dz - 1) < 0.10


def test_longitudinal_quasi_static_shift(fmu_path):
    accel = 0.04 * sloshing.G
    run = sloshing.quasi_static(fmu_path, "x", accel, DEFAULTS, 1 / sloshing.LONGITUDINAL_FREQUENCY_HALF)
    dx = sloshing.longitudinal_shift(sloshing.R, accel)  # half full: h = R
    print(f"Δx {run.shift[0]:.4f} m against 10.91 tan θ = {dx:.4f} m")
    assert abs(run.shift[0] / dx - 1) < 0.05


def test_no_locking_with_a_ten_times_stiffer_penalty(fmu_path):
    ft, ft_stiff = transverse(fmu_path, 0.5).frequency, transverse(fmu_path, 0.5, STIFF).frequency
    fl, fl_stiff = longitudinal(fmu_path).frequency, longitudinal(fmu_path, STIFF).frequency
    print(f"k × 10: transverse {ft:.4f} → {ft_stiff:.4f} Hz, longitudinal {fl:.4f} → {fl_stiff:.4f} Hz")
    assert abs(ft_stiff / ft - 1) < 0.01
    assert abs(fl_stiff / fl - 1) < 0.01
    assert math.isfinite(ft_stiff) and math.isfinite(fl_stiff)
