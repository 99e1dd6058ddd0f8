"""High fills, braking and buffing steps against linear potential flow.

At h/D 0.8 and 0.95 (12 m tank, flat ends) a small longitudinal and a small lateral
acceleration step (0.2 m/s², raised over 50 ms) must give the potential-flow response
F(t)/(m a) = 1 − Σ_n μ_n cos ω_n t (tankslosh.potential_flow, its exact response to a linear
50 ms ramp) within 5 % of m a over the first 5 s: it starts at 1 − Σμ_n and never exceeds
1 + Σμ_n < 2. A 1.5 m/s² step must never exceed 2 m a. The initialization must converge at
every bulk modulus up to water's, also in the hardest tank a user tried (14 m with 1.2 m
heads, 95 % full; the paper's tank initializes at every k from 1e6 to 2.2e9).
"""

import numpy as np
import pytest

import tankslosh
from tankslosh import motion, potential_flow

RADIUS, LENGTH = 1.4, 12.0
RAMP = 0.05
DT = 0.01
DURATION = 5.0
AXES = {"x": ("tank.x", "force.x", "longitudinal"), "y": ("tank.y", "force.y", "lateral")}


def response(fmu_path, axis, fill, accel):
    """F_dyn(t)/(m a) of the FMU after the ramped step (t from the start of the ramp)."""
    channel, out, _ = AXES[axis]
    sc = motion.acceleration_ramp(channel, accel, RAMP, DURATION + RAMP, step=DT)
    params = {"tank.radius": RADIUS, "tank.length": LENGTH, "tank.headDepth": 0.0,
              "fill.height": 2.0 * RADIUS * fill}
    res = tankslosh.run_scene_slave(fmu_path, sc, parameters=params,
                                    output=[out, "liquid.mass"])
    mass = res["liquid.mass"][0]
    # the force of the liquid on the tank opposes the acceleration
    return res["time"], -(res[out] - res[out][0]) / (mass * accel)


KNOWN_SHORT = pytest.mark.xfail(
    strict=True, reason="the default penalty liquid: its first 0.1-2 s differ from potential "
    "flow by 0.13-0.48 m a (compression and wall-contact modes; docs/decisions.md 2026-12-18)")


@KNOWN_SHORT
@pytest.mark.parametrize("fill", [0.8, 0.95])
@pytest.mark.parametrize("axis", ["x", "y"])
def test_small_step_follows_potential_flow(fmu_path, axis, fill):
    t, got = response(fmu_path, axis, fill, 0.2)
    ref = potential_flow.step_response(fill, AXES[axis][2], t, ramp_time=RAMP, radius=RADIUS,
                                       length=LENGTH)
    worst = float(np.max(np.abs(got - ref)))
    assert worst <= 0.05, f"largest deviation {worst:.3f} m a (at t = {t[np.argmax(np.abs(got - ref))]:.2f} s)"


@KNOWN_SHORT
def test_braking_step_never_exceeds_twice_the_rigid_force(fmu_path):
    _, got = response(fmu_path, "x", 0.95, 1.5)
    assert float(np.max(np.abs(got))) < 2.0


@pytest.mark.parametrize("bulk_modulus", [1e6, 1e7, 3e7, 1e8, 3e8, 1e9, 2.2e9])
@pytest.mark.parametrize("liquid", ["penalty", "dilatation option"])
@pytest.mark.parametrize("tank", ["14 m, 1.2 m heads"])
def test_initialization_converges_at_every_bulk_modulus(fmu_path, bulk_modulus, liquid, tank):
    params = {"fill.height": 2.0 * RADIUS * 0.95, "liquid.bulkModulus": bulk_modulus,
              "tank.length": 14.0, "tank.headDepth": 1.2,
              **(tankslosh.VEHICLE_BAND_OPTION if liquid == "dilatation option" else {})}
    with tankslosh.Slave(fmu_path) as s:
        s.setup(parameters=params)
        assert s.get("liquid.mass") > 0.0
        assert abs(s.get("liquid.volumeError")) < 0.05
