"""Bogie, axle and wheel loads of a 4-axle tank car from TankSlosh.fmu's force and moment.

Runs a scene through the FMU (fmpy) and computes, by rigid-body equilibrium of the car body,
the time histories of the two bogie loads, the four axle loads and the eight wheel loads
(left/right of each axle), from the liquid's force AND moment outputs: the load shift of the
liquid (its centroid), but also its dynamic forces (pressure surges on the end walls, the
inertia of the liquid) enter through the moment about the tank origin.

Scenes (``--scene``):

- ``lateral``, ``longitudinal``: the paper's harmonic scenes (:data:`tankslosh.motion.SCENES`);
- ``braking``: the car runs at ``--speed`` and decelerates, the deceleration ramped smoothly
  (C¹ smoothstep 3u² − 2u³) from 0 to ``--decel`` over ``--ramp`` seconds, held until the car
  stops, and the car then stands (the surge after standstill is in the run);
- ``buffing``: a buffing impact, the car slowed by ``--delta-v`` in 0.3 s;
- ``curve``: entry into a curve to the left with cant (``--cant``, default 100 mm) through a
  transition of ``--ramp`` s at ``--speed``: heading, centripetal acceleration and the roll of
  the cant (:func:`tankslosh.motion.curve_entry`); the radius is ``--radius``, or the one that
  gives the uncompensated lateral acceleration ``--lateral-acc`` (default 0.65 m/s²);
- ``irregularity``: lateral and vertical track irregularity (ERRI B176, ``--quality``,
  ``--seed``) at ``--speed``;
- ``--motion MODULE:FUNCTION`` (or ``FILE.py:FUNCTION``): the user's own scene; in Python,
  :func:`run` and :func:`loads_from_result` take any :class:`~tankslosh.motion.Scene`.

Frames and symbols (all vectors in the car-body frame = the tank frame: x forward along the
track, y to the left, z up; when the tank rotates (curves, irregularity) the FMU's tank-frame
outputs, the acceleration and gravity are all taken to the car frame):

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
                           buffer height in tankslosh.train)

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

    .venv/bin/tankslosh-axle-load --scene longitudinal
    .venv/bin/tankslosh-axle-load --scene braking --decel 1.0 --param mesh.nx=4
    .venv/bin/tankslosh-axle-load --scene curve --lateral-acc 0.65 --stop-time 10
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import os
import sys
import time
from dataclasses import dataclass
from typing import Callable, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from . import motion
from .fmu import REPO_ROOT, default_fmu_path, parse_params, result_array, run_scene, write_csv
from .motion import Scene, euler_matrix
from .variables import CENTROID, CENTROID_TANK, FORCE, FORCE_TANK, MOMENT, MOMENT_TANK

G_STD = motion.G_STD  # [m/s²] the FMU's default gravity

#: The FMU outputs the load computation needs (tank frame = car frame).
LOAD_OUTPUTS = FORCE_TANK + MOMENT_TANK + CENTROID_TANK + FORCE + MOMENT + CENTROID + ["liquid.mass", "liquid.volumeError"]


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
    """The load-transfer ratios of a load history (static: sample i0), each with the index of
    its peak (``<key>.index``):

    - ``dP/P``: peak bogie-load change, either bogie against its own static load (``dP/P.bogie``
      names it);
    - ``front_rear``: the front–rear transfer alone, |Δ(P1 − P2)/2| / P_static (P_static the
      mean static bogie load): the pitch part, without the common vertical change;
    - ``left_right``: the left–right transfer alone, |Δ(ΣQ_left − ΣQ_right)/2| / (ΣQ_static/2):
      the roll part;
    - ``dQ/Q``: the wheel-unloading ratio, max over wheels of (Q_static − Q)/Q_static
      (``dQ/Q.wheel`` names the wheel)."""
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
    out["front_rear"] = float(np.max(r))
    out["front_rear.index"] = int(np.argmax(r))
    left = sum(loads[w] for w in WHEELS if w.endswith(".L"))
    right = sum(loads[w] for w in WHEELS if w.endswith(".R"))
    diff = 0.5 * (left - right)
    r = np.abs(diff - diff[i0]) / (0.5 * (left[i0] + right[i0]))
    out["left_right"] = float(np.max(r))
    out["left_right.index"] = int(np.argmax(r))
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
# Scenes of the command line (laws of tankslosh.motion)
# --------------------------------------------------------------------------------------------

def curve_radius(speed: float, lateral_acc: float, cant: float,
                 contact_spacing: float = motion.CONTACT_SPACING) -> float:
    """The curve radius [m] at which a car at ``speed`` with ``cant`` has the uncompensated
    lateral acceleration ``lateral_acc``: V²/R − g · cant / 2b = a."""
    return speed ** 2 / (lateral_acc + G_STD * cant / contact_spacing)


def load_motion(spec: str) -> Callable[..., Scene]:
    """A user's scene factory from ``module:function`` or ``path/to/file.py:function``: a
    callable that returns a :class:`~tankslosh.motion.Scene` (called with ``stop_time`` when
    the command line gives one)."""
    target, sep, name = spec.rpartition(":")
    if not sep or not target or not name:
        raise ValueError(f"--motion {spec!r}: expected MODULE:FUNCTION or FILE.py:FUNCTION")
    if target.endswith(".py"):
        module_spec = importlib.util.spec_from_file_location("user_motion", os.path.abspath(target))
        module = importlib.util.module_from_spec(module_spec)
        module_spec.loader.exec_module(module)
    else:
        module = importlib.import_module(target)
    return getattr(module, name)


def make_scene(name: str, args=None) -> Scene:
    """A scene by name, with the CLI's options (decel, speed, ramp, lateral_acc, radius, cant,
    seed, quality, delta_v, stop_time)."""
    stop = getattr(args, "stop_time", None)

    def opt(key, default):
        value = getattr(args, key, None)
        return default if value is None else value

    if name in motion.SCENES:
        return motion.scene(name, stop_time=stop) if stop else motion.scene(name)
    if name == "braking":
        return motion.braking(decel=opt("decel", 1.5), speed=opt("speed", 25.0), ramp=opt("ramp", 3.0),
                              stop_time=stop or 15.0)
    if name == "buffing":
        return motion.buffing(delta_v=opt("delta_v", 1.0), speed=opt("speed", 0.0), stop_time=stop or 10.0)
    if name == "curve":
        speed, cant = opt("speed", 20.0), opt("cant", 0.1)
        radius = opt("radius", None) or curve_radius(speed, opt("lateral_acc", 0.65), cant)
        return motion.curve_entry(speed=speed, radius=radius, cant=cant, transition=opt("ramp", 3.0),
                                  stop_time=stop or 10.0)
    if name == "irregularity":
        return motion.track_irregularity(seed=opt("seed", 0), speed=opt("speed", 25.0),
                                         quality=opt("quality", "low"), stop_time=stop or 10.0)
    raise KeyError(f"unknown scene {name!r}; known: {', '.join(SCENE_NAMES)}")


SCENE_NAMES = tuple(motion.SCENES) + ("braking", "buffing", "curve", "irregularity")


# --------------------------------------------------------------------------------------------
# Running a scene and computing the loads
# --------------------------------------------------------------------------------------------

DEFAULT_PARAMETERS = {"motion.velocityInputs": True}


def loads_from_result(car: TankCar, result: np.ndarray, sc: Scene,
                      tare_inertia: bool = True) -> Dict[str, np.ndarray]:
    """The loads of a recorded FMU run of scene ``sc`` (outputs LOAD_OUTPUTS), any motion law:
    the car's acceleration and orientation come from the scene, taken to the car (tank)
    frame."""
    t = np.asarray(result["time"], dtype=float)
    F = np.column_stack([result[c] for c in FORCE_TANK])
    M = np.column_stack([result[c] for c in MOMENT_TANK])
    pose, _, accel = sc.evaluate(t)
    A = euler_matrix(pose[3], pose[4], pose[5])  # tank -> world
    At = np.transpose(A, (0, 2, 1))
    acc = np.einsum("nij,nj->ni", At, accel[:3].T)
    grav = np.einsum("nij,j->ni", At, np.array([0.0, 0.0, -car.gravity]))
    out = car_loads(car, F, M, acceleration=acc, gravity=grav, tare_inertia=tare_inertia)
    out["time"] = t
    out["acc.x"], out["acc.y"], out["acc.z"] = acc.T
    return out


def run(fmu_path: str, sc: Scene, car: Optional[TankCar] = None,
        parameters: Optional[Mapping] = None, progress: bool = False):
    """Runs the scene through the FMU and returns (result, loads, loads_liquid_only)."""
    car = car or TankCar()
    params = dict(DEFAULT_PARAMETERS)
    params.update(parameters or {})
    if "gravity" in params:
        car.gravity = float(params["gravity"])
    result = run_scene(fmu_path, sc, parameters=params, output=LOAD_OUTPUTS, progress=progress)
    return result, loads_from_result(car, result, sc), loads_from_result(car, result, sc, tare_inertia=False)


def loads_table(loads: Mapping[str, np.ndarray], result: np.ndarray) -> np.ndarray:
    """CSV columns: time, accelerations, bogie/axle/wheel loads, then the FMU outputs."""
    names = ["acc.x", "acc.y", "acc.z", "sumQ", "P1", "P2", *AXLES, *WHEELS, "Rx", "Ry", "MCx", "MCy"]
    extra = [n for n in result.dtype.names if n != "time"]
    cols = [loads[n] for n in names] + [np.asarray(result[n], dtype=float) for n in extra]
    return result_array(names + extra, zip(loads["time"], *cols))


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
                   help="lateral/longitudinal: the paper's; braking (to a stop and held); buffing; curve "
                        "(entry with cant and roll); irregularity (track spectra) (default %(default)s)")
    p.add_argument("--motion", default=None, metavar="MODULE:FUNCTION",
                   help="your own scene instead of --scene: a function returning a tankslosh.motion.Scene "
                        "(MODULE:FUNCTION or FILE.py:FUNCTION; called with stop_time= when --stop-time is given)")
    p.add_argument("--stop-time", type=float, default=None,
                   help="run length [s] (default: the scene's; braking 15, curve, buffing, irregularity 10)")
    p.add_argument("--decel", type=float, default=None, help="braking deceleration [m/s²] (default 1.5)")
    p.add_argument("--speed", type=float, default=None,
                   help="speed [m/s] (default: braking 25, curve 20, irregularity 25, buffing 0)")
    p.add_argument("--ramp", type=float, default=None,
                   help="braking: build-up of the deceleration [s], curve: transition time [s] (default 3; "
                        "UIC 540 P-position brake build-up is 3–5 s)")
    p.add_argument("--lateral-acc", type=float, default=None,
                   help="curve: uncompensated lateral acceleration [m/s²] that fixes the radius (default "
                        "0.65 ≈ 100 mm cant deficiency)")
    p.add_argument("--radius", type=float, default=None, help="curve: radius [m] (overrides --lateral-acc)")
    p.add_argument("--cant", type=float, default=None, help="curve: cant [m] (default 0.1)")
    p.add_argument("--delta-v", type=float, default=None, help="buffing: speed change [m/s] (default 1)")
    p.add_argument("--seed", type=int, default=None, help="irregularity: seed of the realization (default 0)")
    p.add_argument("--quality", choices=sorted(motion.TRACK_SPECTRA), default=None,
                   help="irregularity: ERRI B176 track quality (default low)")
    add_car_arguments(p)
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="FMU parameter (repeatable), e.g. --param mesh.nx=4 (motion.velocityInputs=true is "
                        "set by default)")
    p.add_argument("--fmu", default=None, help="the FMU (default: $TANKSLOSH_FMU or target/fmu/TankSlosh.fmu)")
    p.add_argument("--out", default=os.path.join(REPO_ROOT or os.getcwd(), "out"), help="output folder (default %(default)s)")
    p.add_argument("--smooth", type=float, default=0.5,
                   help="also print the peaks of the loads smoothed by a centred moving average of this "
                        "length [s] (0: off); the FMU's force carries some 5–20 Hz content; default %(default)g)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)

    fmu = args.fmu or default_fmu_path()
    try:
        if args.motion:
            factory = load_motion(args.motion)
            sc = factory(stop_time=args.stop_time) if args.stop_time else factory()
        else:
            sc = make_scene(args.scene, args)
    except (ValueError, ImportError, AttributeError) as e:
        p.error(str(e))
    car = car_from_args(args)
    params = parse_params(args.param)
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
        f"  front–rear part |Δ(P1 − P2)/2|/P_static = {100 * r['front_rear']:.2f} % "
        f"(t = {t[r['front_rear.index']]:.2f} s); liquid alone: {100 * rl['front_rear']:.2f} %",
        f"  left–right part |Δ(ΣQ_L − ΣQ_R)/2|/(ΣQ/2) = {100 * r['left_right']:.2f} % "
        f"(t = {t[r['left_right.index']]:.2f} s); liquid alone: {100 * rl['left_right']:.2f} %",
        f"peak wheel unloading ΔQ/Q = {100 * r['dQ/Q']:.2f} % ({r['dQ/Q.wheel']} at t = {t[r['dQ/Q.index']]:.2f} s); "
        f"liquid alone: {100 * rl['dQ/Q']:.2f} %",
    ]
    if args.smooth > 0:
        n = max(1, int(round(args.smooth / sc.step)))
        rs = transfer_ratios({k: (moving_average(v, n) if k != "time" else v) for k, v in loads.items()})
        lines.append(f"smoothed over {args.smooth:g} s: ΔP/P_static = {100 * rs['dP/P']:.2f} %, front–rear part "
                     f"{100 * rs['front_rear']:.2f} %, left–right part {100 * rs['left_right']:.2f} %, ΔQ/Q = {100 * rs['dQ/Q']:.2f} %")
    lines += [
        f"max |liquid.volumeError| {np.max(np.abs(result['liquid.volumeError'])):.2e}; "
        f"run {wall:.1f} s wall for {sc.stop_time:g} s simulated",
    ]
    print("\n".join(lines))
    csv = os.path.join(args.out, f"axle_{sc.name}.csv")
    png = os.path.join(args.out, f"axle_{sc.name}.png")
    write_csv(csv, loads_table(loads, result))
    plot(png, loads, f"{sc.title}: ΔP/P = {100 * r['dP/P']:.1f} %, ΔQ/Q = {100 * r['dQ/Q']:.1f} %")
    with open(os.path.join(args.out, f"axle_{sc.name}.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {csv}, {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
