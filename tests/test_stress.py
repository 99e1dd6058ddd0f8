"""Quick stress tests of numerical stability through the FMU (issue "Fast", item 4). The long
versions are scripts/stress.py (reported in docs/performance.md, "Stability").

Each run steps the FMU with fmpy's FMU2Slave (tankslosh's ``guarded_run``): every
fmi2DoStep status is seen, a refused step must be an fmi2Discard with a logged message, and
every output is checked to be finite at every communication point. Default configuration
(mesh 1×3×2, implicit) unless stated. The whole file runs in well under 3 minutes.
"""

import math

import numpy as np
import pytest

import tankslosh as scenes
from tankslosh import motion, sloshing

REST_TIME = 30.0  # s at rest
RAMP_G = 0.3  # lateral acceleration [g], ramped over RAMP_TIME and held
RAMP_TIME = 3.0
RAMP_STOP = 4.0
SHORT = 1.0  # s of the lateral scene for the fill and contact-stiffness runs
RANDOM_TIME = 5.0
#: Every output and the FMU's internal step count (the long steps at rest are checked by it).
RECORD = scenes.OUTPUTS + ["solver.steps"]


def run(unzipdir, sc, params=None, step=None, record_every=1):
    """A guarded run. Regression: the static solve of fmi2ExitInitializationMode used to stall
    for extreme fills (h/D 0.05, 0.95) because its Newton matrix left out the shear
    stabilization that alone holds the soft vortical modes; an initialization failure now
    fails the test like any other."""
    r = scenes.guarded_run(unzipdir, sc, params or {}, step=step, record=RECORD, progress=False,
                           record_every=record_every)
    assert r["status"] != "init failed", f"initialization failed for {params}: {r['messages'][-1:]}"
    return r


def assert_clean(r, allow_discard=False):
    """Finite outputs throughout; status OK, or (when allowed) an fmi2Discard with a message."""
    assert r["finite"], f"non-finite output at t = {r['nonfinite_at']} s"
    if allow_discard and r["status"] == "discard":
        assert r["messages"] and r["messages"][-1].strip(), "fmi2Discard without a logged message"
    else:
        assert r["status"] == "ok", f"{r['status']}: {r.get('error')} {r['messages']}"


@pytest.mark.parametrize("step", [0.01, 0.5], ids=["10ms", "500ms-adaptive"])
def test_rest_no_drift_no_energy_growth(unzipdir, step):
    # 0.5 s communication steps: the settled liquid takes the FMU's long steps at rest
    # (10 × solver.maxStep), which must stay as still and as energy-tight as the short ones
    r = run(unzipdir, motion.at_rest(REST_TIME, step), record_every=10 if step < 0.1 else 1)
    assert_clean(r)
    if step > 0.1:
        steps = r["result"]["solver.steps"][-1]
        assert steps < 0.2 * REST_TIME / 0.01, f"{steps} internal steps: the long steps at rest were not taken"

    res = r["result"]
    assert res["time"][-1] == pytest.approx(REST_TIME)
    c = np.stack([res[n] for n in scenes.CENTROID_TANK])
    drift = np.linalg.norm(c - c[:, :1], axis=0).max()
    e = res["liquid.kineticEnergy"] + res["liquid.potentialEnergy"]
    second_half = res["time"] >= REST_TIME / 2
    print(f"drift {1000 * drift:.4f} mm, E(end) - E(0) = {e[-1] - e[0]:.3g} J, max KE {res['liquid.kineticEnergy'].max():.3g} J")
    assert drift < 1e-3
    # the energy may only fall (damping) or stay: 1 mJ of slack on |E| ~ 1e5 J for round-off
    assert e[second_half].max() <= e[0] + 1e-3 + 1e-9 * abs(e[0])
    assert res["liquid.kineticEnergy"][second_half].max() < 1.0  # J: no spontaneous motion


def test_lateral_ramp_0p3g(unzipdir):
    sc = motion.acceleration_ramp("tank.y", RAMP_G * sloshing.G, RAMP_TIME, RAMP_STOP)
    r = run(unzipdir, sc)
    assert_clean(r, allow_discard=True)
    if r["status"] == "ok":
        res = r["result"]
        dy = res["centroidTank.y"] - res["centroidTank.y"][0]
        expected = sloshing.lateral_shift(sloshing.R, RAMP_G * sloshing.G)[0]  # < 0: against the acceleration
        late = res["time"] >= RAMP_TIME
        print(f"mean Δy after the ramp {dy[late].mean():.4f} m, quasi-static {expected:.4f} m")
        assert expected < 0
        # sloshing rides on the quasi-static shift: its mean is within 40 % of it
        assert 0.6 * abs(expected) < -dy[late].mean() < 1.4 * abs(expected)


@pytest.mark.parametrize("h_over_d", [0.05, 0.95])
def test_extreme_fills(unzipdir, h_over_d):
    h = h_over_d * 2 * sloshing.R
    r = run(unzipdir, scenes.scene("lateral", stop_time=SHORT), {"fill.height": h})
    assert_clean(r)
    res = r["result"]
    assert res["time"][-1] == pytest.approx(SHORT)
    # the liquid's mass is the circular segment's: ρ L R² (α − sin α cos α)
    a = sloshing.fill_half_angle(h)
    mass = 1000.0 * sloshing.L * sloshing.R ** 2 * (a - math.sin(a) * math.cos(a))
    print(f"h/D {h_over_d}: mass {res['liquid.mass'][0]:.1f} kg (segment {mass:.1f}), min J {res['liquid.minJacobian'].min():.4f}")
    assert res["liquid.mass"][0] == pytest.approx(mass, rel=0.02)
    assert res["liquid.minJacobian"].min() > 0.5


def test_contact_stiffness_decades(unzipdir):
    pen = {}
    for k in (1e10, 1e7):
        r = run(unzipdir, scenes.scene("lateral", stop_time=SHORT), {"contact.stiffness": k})
        assert_clean(r)
        pen[k] = r["result"]["contact.maxPenetration"][1:].max()
    print(f"max penetration: K = 1e7: {1000 * pen[1e7]:.3f} mm, K = 1e10: {1000 * pen[1e10]:.4f} mm")
    # p = K δ^1.5: a thousand times stiffer contact penetrates about 100 times less
    assert 0 < pen[1e10] < pen[1e7] / 20


def test_random_smooth_inputs(unzipdir):
    sc = motion.random_motion(11, RANDOM_TIME)
    r = run(unzipdir, sc)
    assert_clean(r, allow_discard=True)
    res = r["result"]
    assert np.all(np.isfinite(res["liquid.kineticEnergy"]))
    if r["status"] == "ok":
        assert res["time"][-1] == pytest.approx(RANDOM_TIME)
        assert res["liquid.minJacobian"].min() > 0.5
        # |a| ≤ 2 m/s²: the centroid stays well inside the 1.4 m tank section
        assert np.abs(res["centroidTank.y"]).max() < 1.0
