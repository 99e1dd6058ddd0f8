"""Bogie, axle and wheel loads of a 4-axle tank car from TankSlosh.fmu's force and moment.

Runs a scene through the FMU (fmpy) and computes, by rigid-body equilibrium of the car body,
the time histories of the two bogie loads, the four axle loads and the eight wheel loads
(left/right of each axle), from the liquid's force AND moment outputs: the load shift of the
liquid (its centroid), but also its dynamic forces (pressure surges on the end walls, the
inertia of the liquid) enter through the moment about the tank origin.

Scenes (``--scene``):

- ``lateral``, ``longitudinal``: the paper's harmonic scenes, as defined in scripts/scenes.py;
- ``braking``: the car runs at ``--speed`` and decelerates, the deceleration ramped smoothly
  (C¹ smoothstep 3u² − 2u³) from 0 to ``--decel`` over ``--ramp`` seconds, then held;
- ``curve``: the uncompensated lateral acceleration of a curve (to the left, +y), ramped the
  same way to ``--lateral-acc`` and held. It is applied as a lateral translation of the tank
  with that acceleration: the car's yaw rate in the curve (V/R_curve, ~0.02 rad/s) and the
  cant are not modelled; the liquid sees the same steady load in the car's frame.

Frames and symbols (all vectors in the car-body frame = the tank frame: x forward along the
track, y to the left, z up; for the scenes here the tank does not rotate, so it is also the
world frame):

    C = (0, 0, 0)          car centre in the rail plane (midway between the bogie centres)
    O = (x_O, 0, h_O)      tank origin (tank centre on its axis), h_O above the rail
    G = (x_G, 0, h_G)      centroid of the tare mass m_T (car body, tank shell, bogies)
    ±a                     bogie centres, a = half the bogie-centre spacing (front bogie 1 at +a)
    ±s/2                   axles within a bogie (s = axle spacing in a bogie)
    ±b                     wheel-rail contact points, b = half the contact-point spacing
    F, M_O                 force of the liquid on the tank and its moment about O (FMU
                           outputs forceTank.*, momentTank.*; equal to force.*, moment.*
                           for a tank that does not rotate)
    g = (0, 0, −g)         gravity; a = acceleration of the car body (from the scene or the
                           master), the same for every point of the (translating) car
    F_e at r_e             further external forces on the car body (e.g. the coupler force at
                           buffer height in scripts/train_braking.py)

Quasi-static equilibrium of the car body (d'Alembert: the tare's inertia −m_T a acts at G;
the liquid's inertia is inside F and M_O, which the FMU computes dynamically). The rails
carry the wheel loads Q (vertical) at the contact points in the rail plane, and all
horizontal reactions (braking, guiding) act in the rail plane, so they have no pitch or roll
moment about C. With the resultant of the applied loads

    R   = F + m_T (g − a) + Σ F_e
    M_C = M_O + r_O × F + r_G × m_T (g − a) + Σ r_e × F_e       (moment about C)

the balances are

    vertical:  ΣQ          = −R_z                         (at rest: (m_T + m_L) g)
    pitch:     a (P1 − P2) =  M_C,y                       (moment about the y axis through C)
    roll:      b Σ(Q_left − Q_right) = −M_C,x             (moment about the x axis through C)

so that the bogie loads are

    P1,2 = −R_z / 2  ±  M_C,y / (2a)                      (1 = front, x = +a)

Braking (a_x < 0) loads the front bogie: the forward inertia at height h gives M_C,y > 0.
A leftward force at height (M_C,x < 0) loads the left wheels.

Assumptions (say so when you quote the numbers):

- rigid car body (no bending, no torsion), rigidly carrying the tank;
- statically determinate two-bogie support: each bogie is a support point at ±a for the
  vertical force; the pitch balance therefore fixes P1 and P2 uniquely;
- the roll moment is shared equally by the two bogies (torsionally rigid body on two bogies
  of equal roll stiffness, which is what makes the roll split determinate);
- each bogie's load is shared equally by its two axles: the bogie's own pitch (the
  longitudinal force entering at the centre pivot above the rail, ~0.75 m, taken out at the
  rails, which shifts load between the axles of one bogie by F_x,bogie · h_pivot / s) and the
  bogie's own inertia are NOT included; the axle loads shown are P_i / 2;
- the horizontal support forces act in the rail plane (brake forces at the wheel–rail
  contact, lateral guidance at the contact); an external force at another height (the
  coupler) must be passed as F_e;
- the tare's inertia is −m_T a at G (the car's own acceleration in braking and curving; for
  the paper's harmonic scenes the car oscillates with the tank);
- quasi-static suspension: no body bounce/pitch/roll dynamics, no suspension deflection
  (the loads are those a stiffly suspended body transmits).

Ratios printed (static = t = 0, where every scene starts from rest relative to the tank):

    bogie-load transfer      ΔP/P_static = max_t max_i |P_i(t) − P_i(0)| / P_i(0)
                             (the change of either bogie's load, including the common change
                             of the vertical force, e.g. the liquid's vertical inertia in the
                             lateral scene), and the front–rear part alone,
                             max_t |Δ(P1 − P2)/2| / P_static
    wheel-unloading ratio    ΔQ/Q        = max_t max_wheels (Q(0) − Q(t)) / Q(0)

Defaults: typical values for a 4-axle bogie tank wagon for the paper's tank (2.8 m diameter,
12 m cylinder). They are typical, not from one drawing; change them on the command line.

- tare mass 24 t: usual tare of 4-axle tank wagons of 60–95 m³ (two Y25 bogies of ~4.5 t
  each, underframe, tank shell); the half-full water load of the FMU's default tank is
  ~37 t, so the car (61 t) is well within the 22.5 t axle-load class (line category D of
  EN 15528, 90 t on 4 axles);
- tare centroid 1.5 m above rail: the empty tank shell and underframe (bogies low at ~0.5 m,
  shell at ~2.4 m);
- tank axis (tank origin) 2.4 m above rail: a 2.8 m tank resting on a frame at ~1.0 m, top
  at 3.8 m, within the UIC loading gauge;
- bogie-centre spacing 9.5 m: the usual 9–10 m for a 12 m tank (length over buffers ~15 m);
- axle spacing in a bogie 1.8 m: the wheelbase of the standard Y25 freight bogie;
- track gauge 1.435 m (standard gauge); wheel–rail contact-point spacing 2b = gauge + 0.065 m
  = 1.5 m (the nominal 1500 mm of EN 14363 for standard gauge).

Usage:

    .venv/bin/python scripts/axle_load.py --scene longitudinal
    .venv/bin/python scripts/axle_load.py --scene braking --decel 1.0 --param mesh.nx=4
    .venv/bin/python scripts/axle_load.py --scene curve --lateral-acc 0.65 --stop-time 10
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import dataclass
from typing import Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import scenes  # noqa: E402

G_STD = 9.81  # [m/s²] the FMU's default gravity

#: The FMU outputs the load computation needs (tank frame = car frame).
LOAD_OUTPUTS = scenes.FORCE_TANK + scenes.MOMENT_TANK + scenes.CENTROID_TANK + \
    scenes.FORCE + scenes.MOMENT + scenes.CENTROID + ["liquid.mass", "liquid.volumeError"]


# --------------------------------------------------------------------------------------------
# The car
# --------------------------------------------------------------------------------------------

@dataclass
class TankCar:
    """A 4-axle bogie tank car (defaults: typical values, see the module docstring).

    Lengths in m, masses in kg. x positions are from the car centre (midway between the bogie
    centres), heights from the rail plane."""

    tare_mass: float = 24000.0  # m_T
    tare_height: float = 1.5  # h_G, tare centroid above rail
    tare_x: float = 0.0  # x_G, tare centroid ahead of the car centre
    tank_height: float = 2.4  # h_O, tank origin (axis) above rail
    tank_x: float = 0.0  # x_O, tank origin ahead of the car centre
    bogie_spacing: float = 9.5  # 2a
    axle_spacing: float = 1.8  # s
    gauge: float = 1.435  # track gauge
    contact_spacing: Optional[float] = None  # 2b; None: gauge + 0.065 m
    gravity: float = G_STD

    @property
    def a(self) -> float:
        return 0.5 * self.bogie_spacing

    @property
    def b(self) -> float:
        return 0.5 * (self.contact_spacing if self.contact_spacing is not None else self.gauge + 0.065)

    @property
    def r_tank(self) -> np.ndarray:
        return np.array([self.tank_x, 0.0, self.tank_height])

    @property
    def r_tare(self) -> np.ndarray:
        return np.array([self.tare_x, 0.0, self.tare_height])


#: Wheel names: bogie 1 (front, +x) axles 1 (front) and 2, bogie 2 axles 3 and 4; L/R.
AXLES = ("axle1", "axle2", "axle3", "axle4")
WHEELS = tuple(f"{ax}.{side}" for ax in AXLES for side in ("L", "R"))


def _rows(v, n: int) -> np.ndarray:
    """(3,) or (n, 3) -> (n, 3)."""
    v = np.asarray(v, dtype=float)
    return np.broadcast_to(v, (n, 3)).astype(float) if v.ndim == 1 else v


def car_loads(car: TankCar, force, moment, acceleration=(0.0, 0.0, 0.0), gravity=None,
              external: Sequence[Tuple[np.ndarray, np.ndarray]] = (),
              tare_inertia: bool = True) -> Dict[str, np.ndarray]:
    """Bogie, axle and wheel loads by the equilibrium of the module docstring.

    force, moment: (n, 3) liquid force on the tank [N] and its moment about the tank origin
                   [N·m], car frame
    acceleration:  (3,) or (n, 3) acceleration of the car body [m/s²], car frame
    gravity:       (3,) or (n, 3) gravity vector in the car frame (default (0, 0, −g))
    external:      (point (3,), force (n, 3) or (3,)) pairs: further forces on the car body,
                   point relative to C (e.g. the coupler at buffer height)
    tare_inertia:  include −m_T a at the tare centroid

    Returns arrays of length n: ``P1``, ``P2`` (bogie loads), ``axle1..4``, ``axleN.L/R``
    (wheel loads), ``Rx``, ``Ry`` (horizontal force the rails carry), ``sumQ``, and the
    moments ``MCx``, ``MCy`` about C [N, N·m]."""
    F = np.atleast_2d(np.asarray(force, dtype=float))
    n = F.shape[0]
    M = _rows(moment, n)
    acc = _rows(acceleration, n)
    gvec = _rows((0.0, 0.0, -car.gravity) if gravity is None else gravity, n)
    tare = car.tare_mass * (gvec - (acc if tare_inertia else 0.0))  # weight + inertia at G
    R = F + tare
    MC = M + np.cross(car.r_tank, F) + np.cross(car.r_tare, tare)
    for point, fe in external:
        fe = _rows(fe, n)
        R = R + fe
        MC = MC + np.cross(np.asarray(point, dtype=float), fe)
    sumQ = -R[:, 2]
    P1 = 0.5 * sumQ + MC[:, 1] / (2.0 * car.a)
    P2 = 0.5 * sumQ - MC[:, 1] / (2.0 * car.a)
    # roll moment shared equally by the bogies: per bogie, b (L − R) = −M_C,x / 2
    dlr = -MC[:, 0] / (2.0 * car.b)  # (left − right) wheel-load sum difference of one bogie
    out: Dict[str, np.ndarray] = {"sumQ": sumQ, "P1": P1, "P2": P2, "Rx": -R[:, 0], "Ry": -R[:, 1],
                                  "MCx": MC[:, 0], "MCy": MC[:, 1]}
    for k, (ax, P) in enumerate(zip(AXLES, (P1, P1, P2, P2))):
        out[ax] = 0.5 * P  # each bogie's load shared equally by its two axles
        out[ax + ".L"] = 0.25 * P + 0.25 * dlr  # (P/2 + dlr/2) per side of the bogie, / 2 axles
        out[ax + ".R"] = 0.25 * P - 0.25 * dlr
    return out


def rigid_liquid(mass: float, centroid_tank, acceleration, gravity=(0.0, 0.0, -G_STD)):
    """Force and moment about the tank origin of a frozen liquid load: a rigid mass at the
    given centroid (tank frame), accelerated with the car: F = m (g − a), M_O = c × F."""
    acc = np.atleast_2d(np.asarray(acceleration, dtype=float))
    F = mass * (np.asarray(gravity, dtype=float) - acc)
    M = np.cross(np.asarray(centroid_tank, dtype=float), F)
    return F, M


def transfer_ratios(loads: Mapping[str, np.ndarray], i0: int = 0) -> Dict[str, float]:
    """Peak bogie-load change ΔP/P_static (either bogie, against its own static load), the
    front–rear transfer alone |Δ(P1 − P2)/2| / P_static (P_static the mean static bogie load),
    and the wheel-unloading ratio ΔQ/Q (static: sample i0)."""
    out: Dict[str, float] = {}
    best, where = 0.0, (None, 0)
    for name in ("P1", "P2"):
        P = loads[name]
        r = np.abs(P - P[i0]) / P[i0]
        k = int(np.argmax(r))
        if r[k] > best:
            best, where = float(r[k]), (name, k)
    out["dP/P"] = best
    out["dP/P.bogie"] = where[0]
    out["dP/P.index"] = where[1]
    # front–rear transfer alone (the antisymmetric part, without the common vertical change)
    half = 0.5 * (loads["P1"] - loads["P2"])
    p_static = 0.5 * (loads["P1"][i0] + loads["P2"][i0])
    r = np.abs(half - half[i0]) / p_static
    out["transfer"] = float(np.max(r))
    out["transfer.index"] = int(np.argmax(r))
    best, where = -np.inf, (None, 0)
    for name in WHEELS:
        Q = loads[name]
        r = (Q[i0] - Q) / Q[i0]
        k = int(np.argmax(r))
        if r[k] > best:
            best, where = float(r[k]), (name, k)
    out["dQ/Q"] = best
    out["dQ/Q.wheel"] = where[0]
    out["dQ/Q.index"] = where[1]
    return out


# --------------------------------------------------------------------------------------------
# Scenes (the paper's from scenes.py, and two of this module)
# --------------------------------------------------------------------------------------------

def smoothstep_profile(amplitude: float, ramp: float):
    """Acceleration a(t) = amplitude · s(t/ramp), s(u) = 3u² − 2u³ on [0, 1], 1 after; and its
    first and second integrals (from 0). Returns a function t -> (∫∫a, ∫a, a)."""

    def f(t: np.ndarray):
        t = np.asarray(t, dtype=float)
        if ramp <= 0.0:
            return 0.5 * amplitude * t ** 2, amplitude * t, np.full_like(t, amplitude)
        u = np.clip(t / ramp, 0.0, 1.0)
        tail = np.maximum(t - ramp, 0.0)
        acc = amplitude * (3 * u ** 2 - 2 * u ** 3)
        vel = amplitude * (ramp * (u ** 3 - 0.5 * u ** 4) + tail)
        pos = amplitude * (ramp ** 2 * (0.25 * u ** 4 - 0.1 * u ** 5) + ramp * 0.5 * tail + 0.5 * tail ** 2)
        return pos, vel, acc

    return f


def longitudinal_acc_motion(acc: float, speed: float, ramp: float):
    """tank.x(t) = speed·t + ∫∫a, a ramped smoothly (smoothstep) from 0 to ``acc`` over ``ramp``."""
    prof = smoothstep_profile(acc, ramp)

    def motion(t):
        pose, vel = np.zeros((6, t.size)), np.zeros((6, t.size))
        x, v, _ = prof(t)
        pose[0] = speed * t + x
        vel[0] = speed + v
        return pose, vel

    return motion


def longitudinal_acc_scene(acc: float, speed: float = 0.0, ramp: float = 3.0, stop_time: float = 15.0,
                           step: float = 0.01, name: str = "acceleration") -> scenes.Scene:
    """The car runs at ``speed`` [m/s] along +x and accelerates (acc > 0) or brakes (acc < 0):
    acceleration ramped smoothly to ``acc`` [m/s²] over ``ramp`` [s], then held."""
    return scenes.Scene(name=name, stop_time=stop_time, step=step,
                        motion=longitudinal_acc_motion(acc, speed, ramp),
                        description=f"{name}: {speed:g} m/s, acceleration ramped to {acc:g} m/s² in {ramp:g} s",
                        source="scripts/axle_load.py")


def braking_scene(decel: float = 1.5, speed: float = 25.0, ramp: float = 3.0, stop_time: float = 15.0,
                  step: float = 0.01) -> scenes.Scene:
    """The car runs at ``speed`` [m/s] along +x and brakes: deceleration ramped smoothly to
    ``decel`` [m/s²] over ``ramp`` [s], then held (the car must not reach standstill)."""
    if decel > 0 and speed - decel * (max(stop_time - ramp, 0.0) + 0.5 * min(ramp, stop_time)) <= 0.0:
        t_stop = ramp / 2 + speed / decel
        raise ValueError(f"the car stops at t ≈ {t_stop:.1f} s: shorten the run or raise the speed")
    sc = longitudinal_acc_scene(-decel, speed, ramp, stop_time, step, name="braking")
    return sc.with_(description=f"braking: {speed:g} m/s, deceleration ramped to {decel:g} m/s² in {ramp:g} s")


def curve_scene(lateral_acc: float = 0.65, ramp: float = 3.0, stop_time: float = 10.0,
                step: float = 0.01) -> scenes.Scene:
    """Uncompensated lateral acceleration of a curve to the left (+y) [m/s²], ramped smoothly
    over ``ramp`` [s] and held, as a lateral translation of the tank (no yaw, no cant).
    0.65 m/s² ≈ g · 100 mm / 1500 mm, i.e. 100 mm cant deficiency."""
    prof = smoothstep_profile(lateral_acc, ramp)

    def motion(t):
        pose, vel = np.zeros((6, t.size)), np.zeros((6, t.size))
        y, v, _ = prof(t)
        pose[1] = y
        vel[1] = v
        return pose, vel

    return scenes.Scene(name="curve", stop_time=stop_time, step=step, motion=motion,
                        description=f"curve: lateral acceleration ramped to {lateral_acc:g} m/s² in {ramp:g} s",
                        source="scripts/axle_load.py")


def scene_acceleration(sc: scenes.Scene, t: np.ndarray, dt: float = 1e-4) -> np.ndarray:
    """World acceleration of the tank origin (n, 3), by central differences of the scene's
    velocity law (exact to O(dt²) for the smooth laws here)."""
    vp = sc.velocity(t + dt)[:3]
    vm = sc.velocity(t - dt)[:3]
    return ((vp - vm) / (2 * dt)).T


def euler_matrix(roll, pitch, yaw) -> np.ndarray:
    """A = R_z(yaw) R_y(pitch) R_x(roll) (tank to world), shape (n, 3, 3)."""
    roll, pitch, yaw = (np.atleast_1d(np.asarray(q, dtype=float)) for q in (roll, pitch, yaw))
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    A = np.empty((roll.size, 3, 3))
    A[:, 0, 0] = cy * cp
    A[:, 0, 1] = cy * sp * sr - sy * cr
    A[:, 0, 2] = cy * sp * cr + sy * sr
    A[:, 1, 0] = sy * cp
    A[:, 1, 1] = sy * sp * sr + cy * cr
    A[:, 1, 2] = sy * sp * cr - cy * sr
    A[:, 2, 0] = -sp
    A[:, 2, 1] = cp * sr
    A[:, 2, 2] = cp * cr
    return A


def make_scene(name: str, args=None) -> scenes.Scene:
    """A scene by name, with the CLI's options (decel, speed, ramp, lateral_acc, stop_time)."""
    stop = getattr(args, "stop_time", None)
    if name in scenes.SCENES:
        return scenes.scene(name, stop_time=stop) if stop else scenes.scene(name)
    if name == "braking":
        kw = {}
        for k in ("decel", "speed", "ramp"):
            if getattr(args, k, None) is not None:
                kw[k] = getattr(args, k)
        return braking_scene(stop_time=stop or 15.0, **kw)
    if name == "curve":
        kw = {}
        if getattr(args, "lateral_acc", None) is not None:
            kw["lateral_acc"] = args.lateral_acc
        if getattr(args, "ramp", None) is not None:
            kw["ramp"] = args.ramp
        return curve_scene(stop_time=stop or 10.0, **kw)
    raise KeyError(f"unknown scene {name!r}; known: {', '.join(SCENE_NAMES)}")


SCENE_NAMES = tuple(scenes.SCENES) + ("braking", "curve")


# --------------------------------------------------------------------------------------------
# Running a scene and computing the loads
# --------------------------------------------------------------------------------------------

DEFAULT_PARAMETERS = {"motion.velocityInputs": True}


def loads_from_result(car: TankCar, result: np.ndarray, sc: scenes.Scene,
                      tare_inertia: bool = True) -> Dict[str, np.ndarray]:
    """The loads of a recorded FMU run of scene ``sc`` (outputs LOAD_OUTPUTS)."""
    t = np.asarray(result["time"], dtype=float)
    F = np.column_stack([result[c] for c in scenes.FORCE_TANK])
    M = np.column_stack([result[c] for c in scenes.MOMENT_TANK])
    pose = sc.pose(t)
    A = euler_matrix(pose[3], pose[4], pose[5])  # tank -> world
    At = np.transpose(A, (0, 2, 1))
    acc = np.einsum("nij,nj->ni", At, scene_acceleration(sc, t))
    grav = np.einsum("nij,j->ni", At, np.array([0.0, 0.0, -car.gravity]))
    out = car_loads(car, F, M, acceleration=acc, gravity=grav, tare_inertia=tare_inertia)
    out["time"] = t
    out["acc.x"], out["acc.y"], out["acc.z"] = acc.T
    return out


def run(fmu_path: str, sc: scenes.Scene, car: Optional[TankCar] = None,
        parameters: Optional[Mapping] = None, progress: bool = False):
    """Runs the scene through the FMU and returns (result, loads, loads_liquid_only)."""
    car = car or TankCar()
    params = dict(DEFAULT_PARAMETERS)
    params.update(parameters or {})
    if "gravity" in params:
        car.gravity = float(params["gravity"])
    result = scenes.run_scene(fmu_path, sc, parameters=params, output=LOAD_OUTPUTS, progress=progress)
    return result, loads_from_result(car, result, sc), loads_from_result(car, result, sc, tare_inertia=False)


def loads_table(loads: Mapping[str, np.ndarray], result: np.ndarray) -> np.ndarray:
    """CSV columns: time, accelerations, bogie/axle/wheel loads, then the FMU outputs."""
    names = ["acc.x", "acc.y", "acc.z", "sumQ", "P1", "P2", *AXLES, *WHEELS, "Rx", "Ry", "MCx", "MCy"]
    extra = [n for n in result.dtype.names if n != "time"]
    cols = [loads[n] for n in names] + [np.asarray(result[n], dtype=float) for n in extra]
    return scenes.result_array(names + extra, zip(loads["time"], *cols))


def plot(path: str, loads: Mapping[str, np.ndarray], title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = loads["time"]
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for name, lab in (("P1", "bogie 1 (front)"), ("P2", "bogie 2 (rear)")):
        ax[0].plot(t, loads[name] / 1e3, label=lab)
    ax[0].set_ylabel("bogie load [kN]")
    for name in AXLES:
        ax[1].plot(t, loads[name] / 1e3, label=name)
    ax[1].set_ylabel("axle load [kN]")
    for name in ("axle1.L", "axle1.R", "axle4.L", "axle4.R"):
        ax[2].plot(t, loads[name] / 1e3, label=name)
    ax[2].set_ylabel("wheel load [kN]")
    ax[2].set_xlabel("time [s]")
    for a in ax:
        a.grid(True, alpha=0.4)
        a.legend(fontsize=8, ncol=4)
    ax[0].set_title(title, fontsize=10)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def moving_average(y: np.ndarray, n: int) -> np.ndarray:
    """Centred moving average over n samples (the ends padded with the end values)."""
    y = np.asarray(y, dtype=float)
    if n <= 1:
        return y.copy()
    pad = np.concatenate([np.full(n // 2, y[0]), y, np.full(n - 1 - n // 2, y[-1])])
    return np.convolve(pad, np.ones(n) / n, mode="valid")


def add_car_arguments(p: argparse.ArgumentParser) -> None:
    d = TankCar()
    g = p.add_argument_group("tank car (typical 4-axle tank wagon; see the module docstring)")
    g.add_argument("--tare-mass", type=float, default=d.tare_mass,
                   help="tare mass [kg] (default %(default)g: usual for 4-axle tank wagons; with ~37 t of "
                        "water the car stays in the 22.5 t axle-load class, EN 15528 line category D)")
    g.add_argument("--tare-height", type=float, default=d.tare_height,
                   help="tare centroid above rail [m] (default %(default)g, typical empty tank wagon)")
    g.add_argument("--tare-x", type=float, default=d.tare_x,
                   help="tare centroid ahead of the car centre [m] (default %(default)g)")
    g.add_argument("--tank-height", type=float, default=d.tank_height,
                   help="tank origin (axis) above rail [m] (default %(default)g: 2.8 m tank on a ~1 m frame)")
    g.add_argument("--tank-x", type=float, default=d.tank_x,
                   help="tank origin ahead of the car centre [m] (default %(default)g)")
    g.add_argument("--bogie-spacing", type=float, default=d.bogie_spacing,
                   help="bogie-centre spacing [m] (default %(default)g: typical 9–10 m for a 12 m tank)")
    g.add_argument("--axle-spacing", type=float, default=d.axle_spacing,
                   help="axle spacing in a bogie [m] (default %(default)g: Y25 bogie wheelbase)")
    g.add_argument("--gauge", type=float, default=d.gauge,
                   help="track gauge [m] (default %(default)g, standard gauge)")
    g.add_argument("--contact-spacing", type=float, default=None,
                   help="wheel-rail contact-point spacing 2b [m] (default gauge + 0.065 = 1.5 m, EN 14363's "
                        "nominal value for standard gauge)")


def car_from_args(args) -> TankCar:
    return TankCar(tare_mass=args.tare_mass, tare_height=args.tare_height, tare_x=args.tare_x,
                   tank_height=args.tank_height, tank_x=args.tank_x, bogie_spacing=args.bogie_spacing,
                   axle_spacing=args.axle_spacing, gauge=args.gauge, contact_spacing=args.contact_spacing)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description="Bogie, axle and wheel loads of a 4-axle tank car with TankSlosh.fmu's liquid force "
                    "and moment (equations: the module docstring). Prints the peak bogie-load transfer "
                    "ΔP/P and wheel-unloading ratio ΔQ/Q; writes CSV and PNG.",
        epilog="Car defaults: typical values for a 4-axle tank wagon, sources in the module docstring.")
    p.add_argument("--scene", choices=SCENE_NAMES, default="longitudinal",
                   help="lateral/longitudinal: the paper's (scripts/scenes.py); braking; curve "
                        "(default %(default)s)")
    p.add_argument("--stop-time", type=float, default=None,
                   help="run length [s] (default: the scene's; braking 15, curve 10)")
    p.add_argument("--decel", type=float, default=None, help="braking deceleration [m/s²] (default 1.5)")
    p.add_argument("--speed", type=float, default=None, help="braking: initial speed [m/s] (default 25)")
    p.add_argument("--ramp", type=float, default=None,
                   help="braking/curve: ramp time of the acceleration [s] (default 3; UIC 540 P-position "
                        "brake build-up is 3–5 s; a curve transition takes a few seconds)")
    p.add_argument("--lateral-acc", type=float, default=None,
                   help="curve: uncompensated lateral acceleration [m/s²] (default 0.65 ≈ 100 mm cant "
                        "deficiency)")
    add_car_arguments(p)
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="FMU parameter (repeatable), e.g. --param mesh.nx=4 (motion.velocityInputs=true is "
                        "set by default)")
    p.add_argument("--fmu", default=None, help="the FMU (default: $TANKSLOSH_FMU or target/fmu/TankSlosh.fmu)")
    p.add_argument("--out", default=os.path.join(scenes.REPO_ROOT, "out"), help="output folder (default %(default)s)")
    p.add_argument("--smooth", type=float, default=0.5,
                   help="also print the peaks of the loads smoothed by a centred moving average of this "
                        "length [s] (0: off); the FMU's force carries some 5–20 Hz content; default %(default)g)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)

    fmu = args.fmu or scenes.default_fmu_path()
    try:
        sc = make_scene(args.scene, args)
    except ValueError as e:
        p.error(str(e))
    car = car_from_args(args)
    params = scenes.parse_params(args.param)
    t0 = time.time()
    result, loads, liquid_only = run(fmu, sc, car, params, progress=not args.no_progress)
    wall = time.time() - t0
    r = transfer_ratios(loads)
    rl = transfer_ratios(liquid_only)
    t = loads["time"]
    m_l = float(result["liquid.mass"][0])
    lines = [
        f"scene: {sc.title}",
        f"car: tare {car.tare_mass / 1e3:g} t at {car.tare_height:g} m, tank origin at {car.tank_height:g} m, "
        f"bogie centres {car.bogie_spacing:g} m, axles {car.axle_spacing:g} m, contact spacing {2 * car.b:g} m",
        f"liquid mass {m_l / 1e3:.2f} t; static bogie loads P1 {loads['P1'][0] / 1e3:.1f} kN, "
        f"P2 {loads['P2'][0] / 1e3:.1f} kN; static wheel load {loads['axle1.L'][0] / 1e3:.2f} kN",
        f"peak bogie-load transfer ΔP/P_static = {100 * r['dP/P']:.2f} % ({r['dP/P.bogie']} at t = "
        f"{t[r['dP/P.index']]:.2f} s); liquid alone (no tare inertia): {100 * rl['dP/P']:.2f} %",
        f"  front–rear part |Δ(P1 − P2)/2|/P_static = {100 * r['transfer']:.2f} % (t = {t[r['transfer.index']]:.2f} s); "
        f"liquid alone: {100 * rl['transfer']:.2f} %",
        f"peak wheel unloading ΔQ/Q = {100 * r['dQ/Q']:.2f} % ({r['dQ/Q.wheel']} at t = {t[r['dQ/Q.index']]:.2f} s); "
        f"liquid alone: {100 * rl['dQ/Q']:.2f} %",
    ]
    if args.smooth > 0:
        n = max(1, int(round(args.smooth / sc.step)))
        rs = transfer_ratios({k: (moving_average(v, n) if k != "time" else v) for k, v in loads.items()})
        lines.append(f"smoothed over {args.smooth:g} s: ΔP/P_static = {100 * rs['dP/P']:.2f} %, front–rear part "
                     f"{100 * rs['transfer']:.2f} %, ΔQ/Q = {100 * rs['dQ/Q']:.2f} %")
    lines += [
        f"max |liquid.volumeError| {np.max(np.abs(result['liquid.volumeError'])):.2e}; "
        f"run {wall:.1f} s wall for {sc.stop_time:g} s simulated",
    ]
    print("\n".join(lines))
    csv = os.path.join(args.out, f"axle_{sc.name}.csv")
    png = os.path.join(args.out, f"axle_{sc.name}.png")
    scenes.write_csv(csv, loads_table(loads, result))
    plot(png, loads, f"{sc.title}: ΔP/P = {100 * r['dP/P']:.1f} %, ΔQ/Q = {100 * r['dQ/Q']:.1f} %")
    with open(os.path.join(args.out, f"axle_{sc.name}.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {csv}, {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
