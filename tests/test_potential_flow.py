"""Tests of the linear potential-flow sloshing reference (python/tankslosh/potential_flow.py).

Run with the module importable, e.g.

    PYTHONPATH=python/tankslosh .venv/bin/python -m pytest tests/test_potential_flow.py

(or with the tankslosh package installed; on a busy machine OPENBLAS_NUM_THREADS=1 keeps the
many small dense solves fast). Check values: classical linear potential-flow
results for the horizontal circular cylinder (Budiansky 1960, J. Aerospace Sci. 27, 161-173;
McIver 1989, J. Fluid Mech. 201, 243-257; Faltinsen & Timokha 2009, Sloshing, Cambridge
University Press); the longitudinal ones are first digits of a 3D finite-element solve.
Closed forms: the rectangular tank, lambda = kappa tanh(kappa h); the shallow parabolic
channel, lambda_1 = 2 h / b^2 (Lamb), i.e. omega_1^2 R / g -> 1 for a nearly empty circle;
long longitudinal waves, omega^2 = g k^2 A / (2 b).
"""

import json
import math
import os

import numpy as np
import pytest

try:
    from tankslosh import potential_flow as pf
except ImportError:
    try:
        import potential_flow as pf
    except ImportError:
        pytest.fail("potential_flow is not importable: run pytest with "
                    "PYTHONPATH=python/tankslosh (or install the tankslosh package)",
                    pytrace=False)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REFERENCE = os.path.join(ROOT, "tests", "reference", "potential_flow_modes.json")
R, L, G = 1.4, 12.0, pf.G

# Half full, R = 1.4 m: antisymmetric modes 1-8.
HALF_FREQ = [0.4905, 0.9086, 1.1781, 1.3955, 1.5830, 1.7505, 1.9032, 2.0445]
HALF_MU = [0.56916, 0.01780, 0.00405, 0.00154, 0.00075, 0.00042, 0.00026, 0.00017]
# First antisymmetric omega^2 R / g at h/D = 0.1 ... 0.9.
FIRST_LAMBDA = [1.0438, 1.0970, 1.1627, 1.2460, 1.3557, 1.5075, 1.7346, 2.1237, 3.0214]
# Longitudinal, half full, L = 12 m (3D FEM, first digits).
LONG_FREQ = [0.1348, 0.3654, 0.5310, 0.6534]
LONG_MU = [0.786, 0.071, 0.020, 0.008]


def rel(a, b):
    return abs(a - b) / abs(b)


# ------------------------------------------------------------------------------------------
# The solver itself against closed forms


@pytest.mark.parametrize("k", [0.0, 0.7])
def test_rectangle_closed_form(k):
    """Rectangular tank |y| <= b, depth h: psi = cos/sin(kappa_m (y + b)) cosh(q (z + h)),
    kappa_m = m pi / (2 b), q^2 = kappa_m^2 + k^2, lambda = q tanh(q h); laterally (k = 0,
    m odd) mu_m = 2 tanh(kappa h) / (kappa^3 b^2 h)."""
    b, h = 1.0, 0.6
    st = pf.Steklov(pf.rectangle_mesh(b, h, 32, 16))
    lam, v, parity, _ = st.modes(k)
    kappa = np.arange(8) * math.pi / (2 * b)
    q = np.sqrt(kappa**2 + k**2)
    exact = q * np.tanh(q * h)
    start = 1 if k == 0.0 else 0  # the constant mode, lambda = 0
    assert abs(lam[0] - exact[0]) < 1e-10
    assert np.all(np.abs(lam[start:5] / exact[start:5] - 1) < 1e-4)
    assert np.all(np.abs(parity[:8] - (-1.0) ** np.arange(8)) < 1e-10)
    stacked = st.dtn(np.array([k, 2.0]))  # a batch of wavenumbers: the same matrices
    assert np.allclose(stacked[0], st.dtn(k), rtol=0, atol=1e-12)
    assert np.allclose(stacked[1], st.dtn(2.0), rtol=0, atol=1e-12)
    if k == 0.0:
        mu = lam * (v.T @ (st.mass @ st.y)) ** 2 / (2 * b * h)
        ko = kappa[1::2][:3]
        assert np.allclose(mu[1:6:2], 2 * np.tanh(ko * h) / (ko**3 * b**2 * h), rtol=2e-4)
        assert np.all(mu[0:6:2] < 1e-14)


def test_rectangle_convergence():
    """Errors of the rectangle's eigenvalues fall at least like h^3 with the mesh size."""
    b, h = 1.0, 0.6
    kappa = np.array([1, 3]) * math.pi / (2 * b)
    exact = kappa * np.tanh(kappa * h)
    errs = []
    for n in (8, 16, 32):
        lam = pf.Steklov(pf.rectangle_mesh(b, h, n, n // 2)).modes(0.0)[0]
        errs.append(np.abs(lam[[1, 3]] - exact) / exact)
    errs = np.array(errs)
    assert np.all(errs[0] / errs[1] > 8) and np.all(errs[1] / errs[2] > 6)


def test_generalized_eigh():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(6, 6))
    s = a + a.T
    m = a @ a.T + 6 * np.eye(6)
    lam, v = pf.generalized_eigh(s, m)
    assert np.allclose(s @ v, m @ v * lam, atol=1e-12)
    assert np.allclose(v.T @ m @ v, np.eye(6), atol=1e-12)


def test_mesh_is_a_triangulation_of_the_segment():
    """The P2 mesh covers the segment: its area (sum of the element masses) tends to A, no
    node lies outside the circle, the free surface is the chord, symmetric in y."""
    for fill in (0.1, 0.5, 0.95):
        for n, tol in ((24, 5e-5), (96, 2e-6)):  # quadratic arcs for the circle
            mesh, seg = pf.segment_mesh(fill, R, n)
            _, me = pf.element_matrices(mesh.nodes[mesh.tris])
            assert rel(me.sum(), seg.area) < tol
        y = mesh.nodes[mesh.fs, 0]
        assert np.allclose(y, -y[::-1], atol=1e-12) and rel(y[-1], seg.half_width) < 1e-14
        assert np.allclose(mesh.nodes[mesh.fs, 1], seg.zs, atol=1e-14)
        assert np.all(np.linalg.norm(mesh.nodes, axis=1) <= R * (1 + 1e-12))


# ------------------------------------------------------------------------------------------
# Lateral modes


def test_half_full_lateral_check_values():
    lam_r, parity, _ = pf.lateral_spectrum(0.5, R)
    assert abs(lam_r[0]) < 1e-9 and parity[0] == 1  # the constant mode
    odd, even = lam_r[parity < 0], lam_r[(parity > 0) & (lam_r > 1e-6)]
    assert abs(odd[0] - 1.3557) < 1e-4
    assert abs(even[0] - 3.0331) < 1e-4
    assert abs(odd[1] - 4.6510) < 2e-4
    ms = pf.modes(0.5, "lateral", R)
    for f, f_ref in zip(ms.freq_hz[:8], HALF_FREQ):
        assert rel(f, f_ref) < 2e-4, (f, f_ref)
    assert abs(ms.mass_fraction[0] - HALF_MU[0]) < 1e-5
    for i, (mu, mu_ref) in enumerate(zip(ms.mass_fraction[:8], HALF_MU)):
        assert abs(mu - mu_ref) < 5e-6, (mu, mu_ref)  # half a unit of the last digit
        assert i >= 4 or rel(mu, mu_ref) < 0.01


@pytest.mark.parametrize("fill,lam_ref", list(zip(np.arange(1, 10) / 10, FIRST_LAMBDA)))
def test_first_lateral_mode_over_fill(fill, lam_ref):
    ms = pf.modes(fill, "lateral", R)
    assert abs(ms.lam[0] * R - lam_ref) < 1e-4


def test_lateral_sums():
    """Sum of all mu_n (about 0.5945; converged: 0.59472), the truncation (<= 1e-4), and the
    quasi-static sum rule sum mu_n g / omega_n^2 = 2 b^3 / (3 A), the centroid pendulum
    hinged on the axis (4 R / (3 pi) at half fill); the first mode's pendulum 1.033 m."""
    ms = pf.modes(0.5, "lateral", R)
    seg = pf.segment(0.5, R)
    assert abs(ms.total - 0.5945) < 5e-4 and abs(ms.total - 0.59472) < 2e-5
    assert 0 < ms.truncation <= 1e-4
    assert abs(ms.total - ms.mass_fraction.sum() - ms.truncation) < 1e-15
    assert rel(seg.centroid_depth, 4 * R / (3 * math.pi)) < 1e-14
    assert rel(ms.static, seg.centroid_depth) < 1e-12
    assert rel(np.sum(ms.mass_fraction * ms.pendulum_length), seg.centroid_depth) < 1e-5
    lam_r, parity, mu = pf.lateral_spectrum(0.5, R)
    pos = lam_r > 1e-9
    assert rel(np.sum(mu[pos] * R / lam_r[pos]), seg.centroid_depth) < 1e-9  # all modes
    assert abs(ms.pendulum_length[0] - 1.033) < 5e-4


def test_lateral_symmetry():
    """Discrete modes are exactly even or odd in y, even ones carry no lateral mass, parities
    alternate at low order."""
    for fill in (0.3, 0.8):
        lam_r, parity, mu = pf.lateral_spectrum(fill, R, 48)
        _, _, par_raw, _ = pf._solver(fill, R, 48)[0].modes(0.0)
        assert np.all(np.abs(np.abs(par_raw[:40]) - 1) < 1e-8)
        assert np.all(mu[:40][parity[:40] > 0] < 1e-12)
        assert list(parity[:6]) == [1, -1, 1, -1, 1, -1]


@pytest.mark.parametrize("fill", [0.5, 0.95])
def test_lateral_mesh_convergence(fill):
    """Eigenvalues converge with the mesh: each halving of the mesh size cuts the change of
    the first, third and eighth antisymmetric eigenvalue by a clear factor, and the
    finest-mesh change is below 2e-5 (first) and 3e-3 (eighth)."""
    vals = []
    for n in (24, 48, 96):
        lam_r, parity, _ = pf.lateral_spectrum(fill, R, n)
        vals.append(lam_r[parity < 0][[0, 2, 7]])
    vals = np.array(vals)
    d1, d2 = np.abs(vals[1] - vals[0]), np.abs(vals[2] - vals[1])
    assert np.all(d2 < d1 / 3)
    assert d2[0] / vals[2, 0] < 2e-5 and d2[2] / vals[2, 2] < 3e-3


def test_shallow_limit():
    """Nearly empty: the shallow parabolic channel, omega_1^2 R / g -> 1 and mu_1 -> 1."""
    devs = []
    for fill in (0.04, 0.02, 0.01):
        ms = pf.modes(fill, "lateral", R, n_fs=48)
        devs.append(ms.lam[0] * R - 1)
        assert ms.mass_fraction[0] > 1 - fill
    assert 0 < devs[2] < 0.005 and devs[2] < devs[1] < devs[0]
    assert abs(devs[1] / devs[2] - 2) < 0.05  # linear in the fill


def test_modal_mass_against_forced_response():
    """The modal masses' derivation: the harmonic forced problem, solved directly on the
    free-surface DOFs as (S - lam M) phi = lam U M y (lam = omega^2/g; total potential
    U y + phi), gives F/(m a) = 1 + y^T S phi / (U A); it must equal the modal sum."""
    st, seg = pf._solver(0.5, R, pf.N_FS_LATERAL)
    s = st.dtn(0.0)
    ms = pf.modes(0.5, "lateral", R)
    for f in (0.2, 0.45, 0.7, 1.3, 3.0):
        lam = (2 * math.pi * f) ** 2 / G
        phi = np.linalg.solve(s - lam * st.mass, lam * (st.mass @ st.y))
        direct = abs(1 + st.y @ s @ phi / seg.area)
        modal = pf.transmissibility(0.5, "lateral", f, R)
        assert abs(direct - modal) < 2e-4 * max(1.0, direct), (f, direct, modal)


# ------------------------------------------------------------------------------------------
# Longitudinal modes


def test_half_full_longitudinal_check_values():
    ms = pf.modes(0.5, "longitudinal", R, L)
    first = [i for i in range(len(ms.omega)) if ms.n[i] == 0][:4]
    assert list(ms.j[first]) == [1, 2, 3, 4] and first == [0, 1, 2, 3]
    for f, f_ref in zip(ms.freq_hz[:4], LONG_FREQ):
        assert rel(f, f_ref) < 2e-3, (f, f_ref)
    assert rel(ms.mass_fraction[0], LONG_MU[0]) < 0.01
    assert rel(ms.mass_fraction[1], LONG_MU[1]) < 0.01
    assert abs(ms.mass_fraction[2] - LONG_MU[2]) < 1e-3
    assert abs(ms.mass_fraction[3] - LONG_MU[3]) < 5e-4


def test_longitudinal_sums_and_convergence():
    ms = pf.modes(0.5, "longitudinal", R, L)
    seg = pf.segment(0.5, R)
    assert 0 < ms.truncation <= 1e-4
    assert ms.mass_fraction.sum() < ms.total < 1
    assert rel(ms.static, seg.half_width * L**2 / (6 * seg.area)) < 1e-14
    assert rel(np.sum(ms.mass_fraction / ms.lam), ms.static) < 1e-6
    coarse = pf.modes(0.5, "longitudinal", R, L, n_fs=16)
    assert np.allclose(coarse.freq_hz[:4], ms.freq_hz[:4], rtol=1e-5)
    assert np.allclose(coarse.mass_fraction[:4], ms.mass_fraction[:4], rtol=1e-4)
    assert abs(coarse.total - ms.total) < 3e-5


def test_long_wave_limit():
    """A long tank: omega^2 -> g k^2 A / (2 b) and mu_1 -> 8 / pi^2 (all the liquid
    sloshes in the long-wave limit, 1/(2j-1)^2 shares)."""
    length = 150.0
    ms = pf.modes(0.5, "longitudinal", R, length, n_fs=16, tol=3e-3)
    seg = pf.segment(0.5, R)
    k = math.pi / length
    assert rel(ms.lam[0], k**2 * seg.area / (2 * seg.half_width)) < 3e-4
    assert rel(ms.mass_fraction[0], 8 / math.pi**2) < 3e-4


# ------------------------------------------------------------------------------------------
# All directions, responses


@pytest.mark.parametrize("fill", pf.TABLE_FILLS)
@pytest.mark.parametrize("direction", ["lateral", "longitudinal"])
def test_masses_positive_below_one(fill, direction):
    ms = pf.modes(fill, direction, R, L)
    assert np.all(ms.mass_fraction > 0) and np.all(np.diff(ms.omega) >= 0)
    assert ms.mass_fraction.sum() <= ms.total < 1
    assert ms.truncation <= 1e-4


def test_vertical_is_rigid():
    t = np.linspace(0, 5, 11)
    assert np.all(pf.transmissibility(0.5, "vertical", np.array([0.1, 1.0, 3.0])) == 1.0)
    assert np.all(pf.step_response(0.5, "vertical", t) == 1.0)
    assert np.allclose(pf.step_response(0.5, "vertical", t, ramp_time=2.0),
                       np.minimum(t, 2.0) / 2.0)


def test_transmissibility_limits():
    ms = pf.modes(0.5, "lateral", R)
    assert abs(pf.transmissibility(0.5, "lateral", 1e-4) - 1) < 1e-6
    high = pf.transmissibility(0.5, "lateral", 1e4)
    assert abs(high - (1 - ms.mass_fraction.sum())) < 1e-6
    assert pf.transmissibility(0.5, "lateral", ms.freq_hz[0] * 0.999) > 50
    f = np.array([0.1, 0.3, 0.6])
    w = 2 * math.pi * f
    expected = np.abs(1 - np.sum(ms.mass_fraction * w[:, None] ** 2
                                 / (w[:, None] ** 2 - ms.omega**2), axis=1))
    assert np.allclose(pf.transmissibility(0.5, "lateral", f), expected, rtol=1e-14)


def _oscillators(mu, omega, accel, t_end, dt):
    """Spring-mass model integrated by RK4: x_n'' + omega_n^2 x_n = -a(t), force per m
    a_final = a + sum mu_n x_n'' (the rigid part and the modal masses)."""
    n = int(round(t_end / dt))
    x = np.zeros_like(omega)
    v = np.zeros_like(omega)

    def rhs(t, x, v):
        return v, -omega**2 * x - accel(t)

    out = [0.0]
    for i in range(n):
        t = i * dt
        k1 = rhs(t, x, v)
        k2 = rhs(t + dt / 2, x + dt / 2 * k1[0], v + dt / 2 * k1[1])
        k3 = rhs(t + dt / 2, x + dt / 2 * k2[0], v + dt / 2 * k2[1])
        k4 = rhs(t + dt, x + dt * k3[0], v + dt * k3[1])
        x = x + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v = v + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        a = accel(t + dt)
        out.append(a + np.sum(mu * (-omega**2 * x - a)))
    return np.arange(n + 1) * dt, np.array(out)


@pytest.mark.parametrize("direction", ["lateral", "longitudinal"])
def test_step_and_ramp_response(direction):
    ms = pf.modes(0.8, direction, R, L)
    t = np.linspace(0, 6, 7)
    step = pf.step_response(0.8, direction, t)
    assert abs(step[0] - (1 - ms.mass_fraction.sum())) < 1e-14
    assert np.allclose(step, 1 - np.sum(ms.mass_fraction * np.cos(ms.omega * t[:, None]),
                                        axis=1), rtol=1e-14)
    assert pf.step_response(0.8, direction, -1.0) == 0.0
    ramp = 1.5
    tt, ref = _oscillators(ms.mass_fraction, ms.omega, lambda s: min(s / ramp, 1.0), 6.0, 1e-3)
    got = pf.step_response(0.8, direction, tt, ramp_time=ramp)
    assert np.max(np.abs(got - ref)) < 1e-6
    # a very short ramp is a step
    short = pf.step_response(0.8, direction, t[1:], ramp_time=1e-6)
    assert np.allclose(short, step[1:], atol=1e-4)


def test_bad_arguments():
    with pytest.raises(ValueError):
        pf.modes(1.0, "lateral")
    with pytest.raises(ValueError):
        pf.modes(0.5, "sideways")
    with pytest.raises(ValueError):
        pf.step_response(0.5, "lateral", 1.0, ramp_time=-1.0)


# ------------------------------------------------------------------------------------------
# The reference table


def test_reference_table_matches_solver():
    """tests/reference/potential_flow_modes.json (scripts/potential_flow_table.py) is what
    the solver gives now."""
    with open(REFERENCE) as fh:
        ref = json.load(fh)
    fills = [row["fill"] for row in ref["fills"]]
    assert fills == list(pf.TABLE_FILLS)
    now = pf.mode_table(fills, ref["radius_m"], ref["length_m"], ref["n_fs_lateral"],
                        ref["n_fs_longitudinal"], ref["tol"])
    assert now.keys() == ref.keys() - {"source"}
    for a, b in zip(now["fills"], ref["fills"]):
        for direction in ("lateral", "longitudinal"):
            x, y = a[direction], b[direction]
            assert x["j"] == y["j"] and x["n"] == y["n"]
            assert np.allclose(x["freq_hz"], y["freq_hz"], rtol=1e-9, atol=0)
            assert np.allclose(x["mass_fraction"], y["mass_fraction"], rtol=1e-6, atol=1e-9)
            assert abs(x["total_mass_fraction"] - y["total_mass_fraction"]) < 1e-10
