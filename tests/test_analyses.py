"""The analyses on records with known answers (no FMU): frequency and damping of a synthetic
damped sine, and the axle and wheel loads of a rigid liquid load, for which the equilibrium of
the car body has a closed form, under braking, a lateral acceleration and a user's own rotating
motion (tankslosh.loads for any Scene), with the front–rear and left–right transfer apart.
"""

import math

import numpy as np
import pytest

from tankslosh import loads, motion, sloshing
from tankslosh.variables import CENTROID_TANK, FORCE_TANK, MOMENT_TANK


@pytest.mark.parametrize("f,zeta,noise", [(0.49, 0.002, 0.0), (0.1348, 0.03, 0.0), (1.7, 0.08, 0.01)])
def test_frequency_and_damping_of_a_damped_sine(f, zeta, noise):
    t = np.arange(0.0, 6.0 / f, 0.01)
    w = 2 * math.pi * f
    wd = w * math.sqrt(1 - zeta ** 2)
    rng = np.random.default_rng(1)
    y = 0.03 * np.exp(-zeta * w * t) * np.cos(wd * t + 0.4) + 0.2 + noise * 0.03 * rng.standard_normal(t.size)
    fit = sloshing.frequency_damping(t, y)
    tol = 1e-6 if noise == 0 else 2e-3
    assert fit.frequency == pytest.approx(f, rel=tol)
    assert fit.zeta == pytest.approx(zeta, rel=10 * tol, abs=tol)
    assert fit.amplitude == pytest.approx(0.03, rel=10 * tol)


def rigid_record(sc, t, mass, centroid, gravity=motion.G_STD):
    """What the FMU would output for a frozen liquid: F = m (g − a), M_O = c × F, in the tank
    frame, as a result array with the columns loads_from_result reads."""
    pose, _, acc = sc.evaluate(t)
    A = motion.euler_matrix(pose[3], pose[4], pose[5])
    At = np.transpose(A, (0, 2, 1))
    g_tank = np.einsum("nij,j->ni", At, np.array([0.0, 0.0, -gravity]))
    a_tank = np.einsum("nij,nj->ni", At, acc[:3].T)
    F = mass * (g_tank - a_tank)
    M = np.cross(np.asarray(centroid), F)
    cols = {**{c: F[:, i] for i, c in enumerate(FORCE_TANK)}, **{c: M[:, i] for i, c in enumerate(MOMENT_TANK)},
            **{c: np.full(t.size, centroid[i]) for i, c in enumerate(CENTROID_TANK)}}
    res = np.zeros(t.size, dtype=[("time", float)] + [(c, float) for c in cols])
    res["time"] = t
    for c, v in cols.items():
        res[c] = v
    return res, g_tank, a_tank


CAR = loads.TankCar()
M_L = 37000.0
C_L = (0.0, 0.0, -0.5)  # liquid centroid 0.5 m below the tank axis


def closed_form(a_tank, g_tank):
    """Bogie loads and the roll term of the rigid car + liquid, per sample."""
    m = CAR.tare_mass + M_L
    h = (CAR.tare_mass * CAR.tare_height + M_L * (CAR.tank_height + C_L[2])) / m  # common centroid height
    f = m * (g_tank - a_tank)  # resultant of weight and inertia
    total = -f[:, 2]
    pitch = -f[:, 0] * h  # M_C,y of a force f at height h on the car's axis: (r × f)_y = z f_x ... sign below
    p1 = 0.5 * total - pitch / (2 * CAR.a)
    p2 = 0.5 * total + pitch / (2 * CAR.a)
    lr = h * f[:, 1] / CAR.b  # ΣQ_L − ΣQ_R = −M_C,x / b with M_C,x = −h f_y
    return total, p1, p2, lr


@pytest.mark.parametrize("sc", [
    motion.braking(decel=1.5, speed=20.0, ramp=2.0, stop_time=20.0),
    motion.acceleration_ramp("tank.y", 0.65, 2.0, 6.0),
    motion.curve_entry(speed=20.0, radius=250.0, cant=0.12, transition=2.0, t0=0.5, stop_time=6.0),
], ids=["braking to a stop", "lateral acceleration", "curve with cant (rotating)"])
def test_loads_of_a_rigid_load_match_the_closed_form(sc):
    t = np.arange(0.0, sc.stop_time + 1e-9, 0.05)
    res, g_tank, a_tank = rigid_record(sc, t, M_L, C_L)
    out = loads.loads_from_result(CAR, res, sc)
    total, p1, p2, lr = closed_form(a_tank, g_tank)
    np.testing.assert_allclose(out["sumQ"], total, rtol=1e-12)
    np.testing.assert_allclose(out["P1"], p1, rtol=1e-9)
    np.testing.assert_allclose(out["P2"], p2, rtol=1e-9)
    left = sum(out[w] for w in loads.WHEELS if w.endswith(".L"))
    right = sum(out[w] for w in loads.WHEELS if w.endswith(".R"))
    np.testing.assert_allclose(left - right, lr, rtol=1e-9, atol=1e-6 * total[0])
    np.testing.assert_allclose(sum(out[a] for a in loads.AXLES), total, rtol=1e-12)

    r = loads.transfer_ratios(out)
    half = 0.5 * (p1 - p2)
    assert r["front_rear"] == pytest.approx(np.max(np.abs(half - half[0])) / (0.5 * total[0]), rel=1e-9)
    assert r["left_right"] == pytest.approx(np.max(np.abs(0.5 * (lr - lr[0]))) / (0.5 * total[0]), rel=1e-9, abs=1e-12)
    if sc.name == "braking":
        assert r["front_rear"] > 0.05 and r["left_right"] < 1e-12  # pitch only
        stop = motion.stopping_time(1.5, 20.0, 2.0)
        held = t > stop + 0.1
        np.testing.assert_allclose(out["P1"][held], out["P1"][0], rtol=1e-12)  # rigid load: static at standstill
    elif sc.name == "curve":
        # roll mostly; the transition's yaw acceleration moves the rolled-in tank origin
        # along the track a little (α × r), a small pitch part
        assert r["left_right"] > 0.05 and r["front_rear"] < 0.01
    else:
        assert r["left_right"] > 0.05 and r["front_rear"] < 1e-9  # roll only


def test_the_users_own_motion():
    """A user's law (a constant lateral acceleration, written by hand) gives the loads of the
    same law from the library."""
    acc = 0.8
    mine = motion.Scene("mine", 3.0, 0.01, motion.custom(
        lambda t: np.vstack([np.zeros(t.size), 0.5 * acc * t ** 2, np.zeros((4, t.size))]),
        lambda t: np.vstack([np.zeros(t.size), acc * t, np.zeros((4, t.size))]),
        lambda t: np.vstack([np.zeros(t.size), np.full(t.size, acc), np.zeros((4, t.size))])))
    lib = motion.acceleration_ramp("tank.y", acc, 0.0, 3.0)
    t = np.linspace(0.0, 3.0, 31)
    a = loads.loads_from_result(CAR, rigid_record(mine, t, M_L, C_L)[0], mine)
    b = loads.loads_from_result(CAR, rigid_record(lib, t, M_L, C_L)[0], lib)
    for key in ("P1", "P2", "axle1.L", "axle4.R"):
        np.testing.assert_array_equal(a[key][1:], b[key][1:])
