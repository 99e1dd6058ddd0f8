"""Axle loads from the FMU's force and moment (tankslosh.loads) and the two-way coupled
braking example (tankslosh.train).

1. At rest: the axle (and wheel) loads sum to the total weight (tare + liquid), and the bogie
   split follows the lever arms of the tare and liquid centroids (tank moved forward on the
   car, tare centroid moved back).
2. Quasi-static longitudinal 0.04 g: the bogie-load transfer computed by the script from the
   FMU's force and moment equals the closed form within 2 % (derivation in the test).
3. The coupled example runs, and the momentum of car + liquid changes by the impulse of the
   coupler force.

Meshes are the coarsest that show the physics (the longitudinal mode needs two elements along
the tank); run lengths are constants below. The whole file takes ~40 s on 2 cores.
"""

import math

import numpy as np
import pytest

from tankslosh import loads as al
from tankslosh import motion
from tankslosh import train as tb

# --- Run settings ------------------------------------------------------------------------------
REST_PARAMETERS = {"mesh.nx": 1, "mesh.ny": 1, "mesh.nz": 1}
LONG_PARAMETERS = {"mesh.nx": 2, "mesh.ny": 1, "mesh.nz": 1}
REST_TIME = 1.0  # [s]
QS_ACC = 0.04 * al.G_STD  # [m/s²] the quasi-static longitudinal acceleration
QS_RAMP = 15.0  # [s] ramp of the acceleration (about two sloshing periods)
QS_SETTLE = 3.0  # [s] after the ramp, before the averaging window
T1 = 1.0 / tb.F1_REFERENCE  # [s] reference first longitudinal sloshing period (7.42 s)
QS_TOLERANCE = 0.02
COUPLED_TIME, COUPLED_RAMP, COUPLED_DECEL = 5.0, 1.0, 1.0  # [s], [s], [m/s²]
MOMENTUM_TOLERANCE = 1e-3  # of the coupler impulse, see test_coupled_momentum_balance
# -----------------------------------------------------------------------------------------------


def test_loads_at_rest_sum_to_weight_and_follow_the_centroids(fmu_path):
    """Liquid at rest, the tank origin 1 m ahead of the car centre and the tare centroid 0.5 m
    behind it. Vertical balance: ΣQ = (m_T + m_L) g. Pitch balance about the car centre:
        P1 = [m_L g (a + x_O + c_x) + m_T g (a + x_G)] / (2a),   P2 = total − P1,
    with c_x the liquid centroid in the tank frame (centroidTank.x, ≈ 0): the script gets the
    split from the FMU's moment output, the check from its centroid output. No roll moment:
    left and right wheels carry the same load."""
    car = al.TankCar(tank_x=1.0, tare_x=-0.5)
    sc = motion.at_rest(REST_TIME)
    result, loads, _ = al.run(fmu_path, sc, car, REST_PARAMETERS)
    g = car.gravity
    m_l = float(result["liquid.mass"][0])
    assert 3.0e4 < m_l < 4.0e4, m_l  # half-full 2.8 m × 12 m tank of water ≈ 37 t
    total = (car.tare_mass + m_l) * g
    axles = sum(loads[a] for a in al.AXLES)
    wheels = sum(loads[w] for w in al.WHEELS)
    np.testing.assert_allclose(axles, total, rtol=1e-6)
    np.testing.assert_allclose(wheels, total, rtol=1e-6)
    np.testing.assert_allclose(loads["P1"] + loads["P2"], total, rtol=1e-6)
    a = car.a
    cx = np.asarray(result["centroidTank.x"], dtype=float)
    assert np.max(np.abs(cx)) < 1e-3
    p1 = (m_l * g * (a + car.tank_x + cx) + car.tare_mass * g * (a + car.tare_x)) / (2 * a)
    np.testing.assert_allclose(loads["P1"], p1, rtol=1e-6)
    np.testing.assert_allclose(loads["P2"], total - p1, rtol=1e-6)
    assert np.all(loads["P1"] > loads["P2"])
    for ax in al.AXLES:
        np.testing.assert_allclose(loads[ax + ".L"], loads[ax + ".R"], rtol=1e-9, atol=1e-6 * total)
    r = al.transfer_ratios(loads)
    assert r["dP/P"] < 1e-5 and r["dQ/Q"] < 1e-5


def test_quasi_static_longitudinal_transfer_matches_closed_form(fmu_path):
    """Car accelerating forward at a = 0.04 g (smoothstep ramp over QS_RAMP, then held).

    Closed form. In the accelerating car the liquid is at rest under the apparent gravity
    g − a = (−a, 0, −g): the force of the liquid on the tank is F = m_L (−a, 0, −g), acting
    through the liquid centroid, which has moved back by
        Δx = −(I_s / V) tan θ,  tan θ = a / g,
    I_s = 2R L³/12 the second moment of the free-surface rectangle (2R × L) about its
    transverse axis, V = π R² L / 2:  I_s / V = L² / (3π R) = 10.91 m for L = 12 m, R = 1.4 m
    (flat ends, half full), and has risen by ½ (I_s / V) tan² θ (second order, 0.2 % here).
    The liquid centroid at rest is 4R/(3π) below the axis, i.e. at h_L = h_O − 4R/(3π) above
    the rail. Moment about the car centre C in the rail plane (pitch, y axis):
        M_C,y = −m_L a (h_L + Δz) + m_L g (x_O + Δx) − m_T a h_G + m_T g x_G,
    so, with x_O = x_G = 0, the change from rest is
        ΔM_C,y = −a [m_L (h_L + Δz + 10.91) + m_T h_G],
    and the bogie-load transfer (P1 = ΣQ/2 + M_C,y / 2a)
        ΔP1 / P_static = ΔM_C,y / (2a) / ((m_L + m_T) g / 2)     (< 0: the front unloads).
    m_L is the FMU's liquid.mass (the mesh's, within 1 % of π R² L ρ / 2).

    The FMU's value: a smooth ramp over ~2 sloshing periods leaves a small residual sloshing
    (±7 % of the centroid shift) at the first-mode period; the bogie load is averaged over one
    reference period T1 = 1/0.1348 Hz, which cancels that oscillation (a period mismatch of a
    few % leaves < 0.1 % of its amplitude)."""
    car = al.TankCar()
    stop = round(QS_RAMP + QS_SETTLE + T1 + 0.05, 2)
    sc = motion.acceleration_ramp("tank.x", QS_ACC, QS_RAMP, stop)
    result, loads, _ = al.run(fmu_path, sc, car, LONG_PARAMETERS)
    t = loads["time"]
    window = (t >= QS_RAMP + QS_SETTLE) & (t < QS_RAMP + QS_SETTLE + T1)
    p_static = loads["P1"][0]
    measured = (np.mean(loads["P1"][window]) - p_static) / p_static

    g, a = car.gravity, QS_ACC
    m_l, m_t = float(result["liquid.mass"][0]), car.tare_mass
    R, L = 1.4, 12.0
    shift = L ** 2 / (3 * math.pi * R)  # I_s / V = 10.91 m
    assert abs(shift - 10.91) < 0.01
    tan_t = a / g
    dz = 0.5 * shift * tan_t ** 2
    h_l = car.tank_height - 4 * R / (3 * math.pi)
    dM = -a * (m_l * (h_l + dz + shift) + m_t * car.tare_height)
    analytic = dM / (2 * car.a) / ((m_l + m_t) * g / 2)
    assert analytic < -0.05  # a noticeable transfer: about −7 % (front bogie unloads)
    print(f"quasi-static transfer {100 * measured:.4f} % vs closed form {100 * analytic:.4f} %")
    assert abs(measured / analytic - 1) < QS_TOLERANCE, (
        f"bogie-load transfer {100 * measured:.3f} % vs closed form {100 * analytic:.3f} %")
    # the rear bogie takes what the front loses, the total stays the weight
    np.testing.assert_allclose(loads["P1"] + loads["P2"], (m_l + m_t) * g, rtol=1e-4)
    # the quasi-static liquid force is m_L (−a, 0, −g)
    fx = np.mean(np.asarray(result["forceTank.x"], dtype=float)[window])
    assert abs(fx / (-m_l * a) - 1) < 0.01


@pytest.mark.parametrize("hunt_crossley", [0.0, 50.0])
def test_coupled_momentum_balance(fmu_path, hunt_crossley):
    """The coupled example (locomotive braking through the coupler, wagon + FMU) runs to the
    end, and the total momentum of car + liquid changes by the impulse of the coupler force:
        m_T (v(t) − v0) + m_L (ċ_x(t) − ċ_x(0)) = Σ h F_c,n ,
    ċ_x from second-order finite differences of centroid.x (the FMU's centroid is the mass
    centroid, so m_L ċ_x is the liquid's momentum exactly).

    Tolerance, 0.1 % of the impulse (≈ 290 N·s here). The car's momentum update is exact by
    construction (m_T Δv = h (F_c,n + F̄_{n+1}) with the FMU's step-mean force forceMean.x);
    what remains is the finite-difference error of ċ_x, O(h²). A feedback off by one step
    (the liquid force of the wrong step, or a step lost) would show as ~h·F_x ≈ 600 N·s and
    fail; so would a liquid that does not conserve momentum with the tank.

    Run also with Hunt–Crossley contact damping χ = 50 s/m: regression for the trapezoid of
    the instantaneous force.x, which then missed 1.5e5 N·s in 6 s (impacts inside a step)."""
    train = tb.Train(decel=COUPLED_DECEL, ramp=COUPLED_RAMP)
    car = al.TankCar()
    params = dict(LONG_PARAMETERS, **{"contact.huntCrossley": hunt_crossley})
    res = tb.simulate(fmu_path, train, car, COUPLED_TIME, 0.01, params)
    t = res["time"]
    assert t[-1] == pytest.approx(COUPLED_TIME)
    for name in ("wagon.x", "wagon.v", "coupler.F", "force.x", "centroid.x"):
        assert np.all(np.isfinite(res[name])), name
    assert res["wagon.v"][-1] < train.speed - 0.5 * COUPLED_DECEL * COUPLED_TIME  # it did brake
    assert np.min(res["coupler.F"]) < -0.5 * COUPLED_DECEL * (car.tare_mass + res["liquid.mass"][0])
    mb = tb.momentum_balance(res, car.tare_mass)
    assert mb["P_liquid"][0] / res["liquid.mass"][0] == pytest.approx(train.speed, rel=1e-6)
    impulse = mb["impulse"][-1]
    err = np.max(np.abs(mb["dP"] - mb["impulse"]))
    assert err < MOMENTUM_TOLERANCE * abs(impulse), (
        f"momentum balance off by {err:.4g} N·s (impulse {impulse:.4g} N·s)")
    # the liquid took part: its momentum change is a large share of the total
    assert abs(mb["P_liquid"][-1] - mb["P_liquid"][0]) > 0.3 * abs(impulse)

    # the frozen comparison: same train, rigid load, no FMU
    frozen = tb.simulate(None, train, car, COUPLED_TIME, 0.01, liquid_mass=float(res["liquid.mass"][0]))
    s, loads_s, loads_f = tb.analyse(res, frozen, train, car, 0.01)
    assert s["Fc.peak.slosh"] < s["Fc.peak.frozen"] < 0  # the sloshing surge compresses the buffers more
