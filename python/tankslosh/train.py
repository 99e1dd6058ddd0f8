"""A two-way coupled system simulation: a tank wagon braked through a coupler by a locomotive,
with TankSlosh.fmu as the liquid load, against the same wagon with a frozen (rigid) load.

The model (longitudinal, along the track x):

- **Locomotive**, prescribed kinematically: it runs at ``--speed`` v0 and brakes with a
  deceleration ramped smoothly (smoothstep) to ``--decel`` over ``--ramp`` seconds, then held.
  Its position x_L(t) and velocity v_L(t) are exact integrals of that law (a locomotive heavy
  enough, or braked hard enough, to impose its motion; the wagon's own brakes are released, so
  the whole braking force of the wagon passes through the coupler: the worst case for the
  coupler).
- **Coupler** between locomotive and wagon, a linear spring–damper (no slack, no preload):

      F_c = k (x_L − x_W) + c (v_L − v_W)        (force on the wagon, > 0 pulls it forward)

  with x_L − x_W measured from the unloaded length. Defaults: k = 5.4 MN/m, the secant
  stiffness of a linear spring absorbing the ~30 kJ of a category-A side buffer (EN 15551 /
  UIC 526-1) over its 105 mm stroke, k = 2E/s²; two buffers side by side in series with the
  two of the next vehicle give the same k for the connection. c = 2.3e5 N·s/m gives a damping
  ratio ζ = c / (2√(k m)) ≈ 0.2 for the 61 t loaded wagon, the order of the energy
  dissipation of ring-spring/elastomer buffers. Both are typical, not a specific product.
- **Wagon** (car body + bogies, rigid, tare mass m_T) carrying the liquid:

      m_T ẍ_W = F_c + F_x                                                   (sloshing)

  where F_x = force.x of the FMU, the force of the liquid on the tank, fed back each
  communication step. The **frozen** comparison has no FMU: the liquid mass m_L moves rigidly
  with the wagon, (m_T + m_L) ẍ_W = F_c.

Coupling scheme (explicit co-simulation, FMU first, then the wagon; communication step h):

  at t_n the master has the wagon state (x_n, v_n) and the FMU's F_n (output at t_n);
  1. inputs tank.x = x_n, tank.vx = v_n (motion.velocityInputs = true); doStep(t_n, h)
     → F_{n+1};
  2. coupler force F_c,n = k (x_L,n − x_n) + c (v_L,n − v_n);
  3. wagon by symplectic Euler with the liquid's mean force over the step, the FMU's
     forceMean.x (the impulse the liquid gave the tank in the step divided by h, from the
     liquid's momentum balance):
        v_{n+1} = v_n + h (F_c,n + F̄_{n+1}) / m_T,
        x_{n+1} = x_n + h v_{n+1}.
     (The trapezoid ½(F_n + F_{n+1}) of the instantaneous force.x is second-order accurate
     for a smooth force, but not across contact impacts inside a step: with Hunt–Crossley
     contact damping it missed 1.5e5 N·s in 6 s of braking; forceMean is exact.)

The FMU integrates the step with the tank motion extrapolated from the samples it has (see
README, "Using the FMU"), so the liquid answers the wagon's motion with a lag ≤ h. Inside the
FMU the liquid receives the impulse −∫F_x dt over the step; the wagon receives h·½(F_n +
F_{n+1}), the trapezoidal rule of the same integral: the scheme conserves the momentum of
car + liquid to the quadrature error, which the test checks (tests/test_axle_load.py).

Stability. Two limits matter. (i) The coupler spring integrated by symplectic Euler needs
ω_c h < 2, with ω_c = √(k/m_T) = 15 rad/s (the wagon alone on the coupler, the liquid
contributing no instantaneous stiffness): h < 0.13 s; the default 10 ms is far below.
(ii) Staggered force feedback of an attached mass is the classic "added-mass" instability:
if the liquid force answered the tank's acceleration instantaneously, F_x ≈ −m_a ẍ, the
lagged feedback would amplify errors by −m_a/m_T per step, unstable for m_a > m_T — and here
m_L/m_T ≈ 1.5. It does not happen with TankSlosh because the liquid does not respond rigidly
within a step: the liquid is a slightly compressible (penalty) continuum held by penalty
contact, its force builds up through the contact and the pressure waves (√(k_bulk/ρ) ≈ 32 m/s,
~0.4 s along the tank), and the part of the force that follows the tank's acceleration
within one 10 ms step is small against m_T. A master that feeds an FMU with a much stiffer
liquid (higher liquid.bulkModulus, contact.stiffness) or uses much longer steps can become
unstable; then the standard fix is an added-mass (interface-Jacobian) correction: put an
estimate m_a of the liquid's instantaneous mass on the left, (m_T + m_a) a_n = F_c,n + F̄_x
+ m_a a_{n−1}, which is the same equation to O(h) (``--added-mass``, default 0 = off).
``--step`` lets you check the step dependence.

Bogie loads come from tankslosh.loads's equilibrium of the car body, with the FMU's
force and moment (sloshing) or a rigid liquid at its initial centroid (frozen), the tare's
inertia −m_T ẍ_W at its centroid, and the coupler force at buffer height (``--buffer-height``,
default 1.0 m: within the 940–1065 mm buffer-height range of UIC 527-1 / TSI WAG).

Reference for the timing of the surge: the first longitudinal sloshing mode of a 12 m
flat-ended tank half full (h = 1.4 m in R = 1.4 m) has f1 = 0.1348 Hz (linear potential
flow, the README's reference value; T1 = 7.42 s). A step of deceleration makes the sloshing
mass overshoot and hit the front head about T1/2 after the braking sets in.

Usage:

    .venv/bin/tankslosh-train-braking                      # defaults, writes out/train_braking.*
    .venv/bin/tankslosh-train-braking --decel 1.0 --stop-time 25 --param mesh.nx=4
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import dataclass
from typing import Dict, Mapping, Optional

import numpy as np

from . import loads as al
from . import motion
from .fmu import REPO_ROOT, Progress, Slave, default_fmu_path, parse_params, result_array, write_csv
from .variables import FORCE_TANK, MOMENT_TANK

F1_REFERENCE = 0.1348  # [Hz] first longitudinal sloshing mode, 12 m flat-ended tank half full (potential flow)


@dataclass
class Train:
    """Locomotive braking profile, coupler and wagon (SI units). See the module docstring."""

    speed: float = 25.0  # v0 [m/s] (90 km/h)
    decel: float = 1.0  # locomotive deceleration [m/s²]
    ramp: float = 3.0  # brake build-up [s] (UIC 540 P position: 3–5 s)
    k: float = 5.4e6  # coupler stiffness [N/m]
    c: float = 2.3e5  # coupler damping [N·s/m]
    buffer_height: float = 1.0  # coupler/buffer height above rail [m]
    added_mass: float = 0.0  # m_a of the added-mass correction [kg] (0: plain explicit coupling)

    def loco(self, t):
        """(x_L, v_L, a_L) of the locomotive at t (x_L(0) = 0): the braking law of
        :func:`tankslosh.motion.braking`, to a stop and held if the run is long enough."""
        law = motion.braking(self.decel, self.speed, self.ramp).motion
        pose, vel, acc = law(np.atleast_1d(np.asarray(t, dtype=float)))
        shape = np.shape(t)
        return pose[0].reshape(shape), vel[0].reshape(shape), acc[0].reshape(shape)


def simulate(fmu_path: Optional[str], train: Train, car: al.TankCar, stop_time: float, step: float = 0.01,
             parameters: Optional[Mapping] = None, liquid_mass: Optional[float] = None,
             progress: bool = False) -> np.ndarray:
    """Runs the coupled master. fmu_path None: the frozen wagon (rigid liquid of liquid_mass).

    Returns a structured array with time, loco and wagon states, the coupler force Fc, the
    wagon's acceleration acc (the one the integrator used over the step that starts at t),
    and (sloshing) the FMU outputs force.*, moment.*, centroid.*, *Tank.*, liquid.mass."""
    n_steps = int(round(stop_time / step))
    if n_steps < 1 or abs(n_steps * step - stop_time) > 1e-9 * max(1.0, stop_time):
        raise ValueError(f"stop time {stop_time} s is not a multiple of the step {step} s")
    m_t = car.tare_mass
    outputs = al.LOAD_OUTPUTS + ["forceMean.x"]
    slave = None
    try:
        if fmu_path is not None:
            params = dict(al.DEFAULT_PARAMETERS)
            params.update(parameters or {})
            slave = Slave(fmu_path, instance_name="wagon")
            slave.setup(parameters=params, inputs={"tank.x": 0.0, "tank.vx": train.speed}, start_time=0.0,
                        stop_time=stop_time)
            vals = dict(zip(outputs, slave.get_many(outputs)))
            m_l = vals["liquid.mass"]
            m_wagon = m_t
        else:
            if liquid_mass is None:
                raise ValueError("the frozen wagon needs liquid_mass")
            m_l, vals = liquid_mass, None
            m_wagon = m_t + m_l
        x, v = 0.0, train.speed
        a_prev = 0.0
        rows = []
        with Progress(stop_time, desc="train_braking" + ("" if slave else " (frozen)"),
                             enabled=progress) as bar:
            for n in range(n_steps + 1):
                t = n * step if n < n_steps else stop_time
                xl, vl, al_ = (float(q) for q in train.loco(t))
                fc = train.k * (xl - x) + train.c * (vl - v)
                if n == n_steps:
                    rows.append([t, xl, vl, al_, x, v, np.nan, fc] + ([vals[o] for o in outputs] if vals else []))
                    break
                h = (stop_time if n + 1 == n_steps else (n + 1) * step) - t
                if slave is not None:
                    slave.set({"tank.x": x, "tank.vx": v})  # pose and velocity at t_n
                    slave.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                    slave.time = t + h
                    new = dict(zip(outputs, slave.get_many(outputs)))
                    # the liquid's impulse on the tank over this step, / h (momentum-exact)
                    fx_mean = new["forceMean.x"]
                    ma = train.added_mass
                    acc = (fc + fx_mean + ma * a_prev) / (m_wagon + ma)
                else:
                    new, fx_mean = None, 0.0
                    acc = fc / m_wagon
                rows.append([t, xl, vl, al_, x, v, acc, fc] + ([vals[o] for o in outputs] if vals else []))
                v = v + h * acc
                x = x + h * v
                a_prev = acc
                if new is not None:
                    vals = new
                bar.update(t + h)
    finally:
        if slave is not None:
            slave.close()
    names = ["loco.x", "loco.v", "loco.a", "wagon.x", "wagon.v", "wagon.a", "coupler.F"] + (
        list(outputs) if fmu_path is not None else [])
    res = result_array(names, rows)
    # the last row has no step after it: its acceleration from the forces at t_N
    last = -1
    fx_last = res["force.x"][last] if fmu_path is not None else 0.0
    res["wagon.a"][last] = (res["coupler.F"][last] + fx_last) / m_wagon
    return res


def momentum_balance(res: np.ndarray, tare_mass: float) -> Dict[str, np.ndarray]:
    """Impulse of the coupler force and change of the total momentum of car + liquid.

    Car momentum m_T v_W; liquid momentum m_L ċ_x with ċ_x from second-order finite
    differences of centroid.x (np.gradient, exact for the FMU's mass centroid ∫ρ x dV₀ / m_L).
    The impulse is the one the master applied: Σ h F_c,n over the steps (rectangle rule, as
    in the integrator). Returns t, impulse, dP (P(t) − P(0)), P_car, P_liquid."""
    t = np.asarray(res["time"], dtype=float)
    m_l = float(res["liquid.mass"][0])
    cdot = np.gradient(np.asarray(res["centroid.x"], dtype=float), t, edge_order=2)
    p_car = tare_mass * np.asarray(res["wagon.v"], dtype=float)
    p_liq = m_l * cdot
    P = p_car + p_liq
    fc = np.asarray(res["coupler.F"], dtype=float)
    impulse = np.concatenate([[0.0], np.cumsum(np.diff(t) * fc[:-1])])
    return {"time": t, "impulse": impulse, "dP": P - P[0], "P_car": p_car, "P_liquid": p_liq}


def bogie_loads(res: np.ndarray, car: al.TankCar, buffer_height: float, frozen_centroid=None,
                liquid_mass: Optional[float] = None) -> Dict[str, np.ndarray]:
    """Bogie/axle/wheel loads of a run (tankslosh.loads.car_loads), the coupler force at buffer
    height. frozen_centroid (tank frame) and liquid_mass: the rigid-liquid case."""
    acc = np.column_stack([res["wagon.a"], np.zeros(res.size), np.zeros(res.size)])
    if frozen_centroid is None:
        F = np.column_stack([res[c] for c in FORCE_TANK])
        M = np.column_stack([res[c] for c in MOMENT_TANK])
    else:
        F, M = al.rigid_liquid(liquid_mass, frozen_centroid, acc, (0.0, 0.0, -car.gravity))
    fe = np.column_stack([res["coupler.F"], np.zeros(res.size), np.zeros(res.size)])
    return al.car_loads(car, F, M, acceleration=acc, external=[((0.0, 0.0, buffer_height), fe)])


moving_average = al.moving_average


def dominant_period(t: np.ndarray, y: np.ndarray, t_from: float) -> float:
    """Period of the oscillation of y after t_from, from the mean spacing of its mean-crossings
    (y smoothed by the caller); nan if fewer than two crossings."""
    sel = t >= t_from
    tt, yy = t[sel], y[sel] - np.mean(y[sel])
    s = np.signbit(yy)
    idx = np.nonzero(s[1:] != s[:-1])[0]
    if idx.size < 2:
        return float("nan")
    tc = tt[idx] - yy[idx] * (tt[idx + 1] - tt[idx]) / (yy[idx + 1] - yy[idx])
    return float(2.0 * np.mean(np.diff(tc)))


def analyse(slosh: np.ndarray, frozen: np.ndarray, train: Train, car: al.TankCar, step: float) -> Dict:
    """Surge numbers: peak coupler compression with and without sloshing, their times relative
    to the brake onset and to the reference sloshing period, the period of the difference,
    and the bogie-load transfers."""
    t = slosh["time"]
    fc_s, fc_f = slosh["coupler.F"], frozen["coupler.F"]
    i_s, i_f = int(np.argmin(fc_s)), int(np.argmin(fc_f))  # largest compression (F < 0)
    smooth = max(1, int(round(1.0 / step)))  # 1 s moving average: removes the ~1–10 Hz content
    diff = moving_average(fc_s - fc_f, smooth)
    T1 = 1.0 / F1_REFERENCE
    c0 = [float(slosh["centroidTank.x"][0]), float(slosh["centroidTank.y"][0]), float(slosh["centroidTank.z"][0])]
    m_l = float(slosh["liquid.mass"][0])
    loads_s = bogie_loads(slosh, car, train.buffer_height)
    loads_f = bogie_loads(frozen, car, train.buffer_height, frozen_centroid=c0, liquid_mass=m_l)
    rs, rf = al.transfer_ratios(loads_s), al.transfer_ratios(loads_f)
    ps = moving_average(loads_s["P1"], smooth)
    out = {
        "onset": 0.5 * train.ramp,  # middle of the brake ramp: the effective time of the deceleration step
        "liquid.mass": m_l,
        "Fc.peak.slosh": float(fc_s[i_s]), "Fc.peak.slosh.t": float(t[i_s]),
        "Fc.peak.frozen": float(fc_f[i_f]), "Fc.peak.frozen.t": float(frozen["time"][i_f]),
        "Fc.peak.diff": float(fc_s[i_s] - fc_f[i_f]),
        "Fc.peak.ratio": float(fc_s[i_s] / fc_f[i_f]),
        "Fc.smooth.peak.slosh": float(np.min(moving_average(fc_s, smooth))),
        "Fc.smooth.peak.slosh.t": float(t[int(np.argmin(moving_average(fc_s, smooth)))]),
        "Fc.max.diff": float(np.max(np.abs(fc_s - fc_f))),
        "Fc.max.diff.t": float(t[int(np.argmax(np.abs(fc_s - fc_f)))]),
        "Fc.smooth.max.diff": float(np.max(np.abs(diff))),
        "T1.reference": T1,
        "T.diff": dominant_period(t, diff, train.ramp),
        "dP/P.slosh": rs["dP/P"], "dP/P.frozen": rf["dP/P"],
        "P1.smooth.peak.slosh": float(np.max(ps)),
        "P1.smooth.peak.slosh.t": float(t[int(np.argmax(ps))]),
        "P1.peak.frozen": float(np.max(loads_f["P1"])),
        "P1.static": float(loads_s["P1"][0]),
        "dQ/Q.slosh": rs["dQ/Q"], "dQ/Q.frozen": rf["dQ/Q"],
    }
    return out, loads_s, loads_f


def plot(path: str, slosh, frozen, loads_s, loads_f, summary: Dict, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = slosh["time"]
    fig, ax = plt.subplots(3, 1, figsize=(9, 10), sharex=True)
    ax[0].plot(t, slosh["coupler.F"] / 1e3, label="sloshing liquid (FMU)")
    ax[0].plot(frozen["time"], frozen["coupler.F"] / 1e3, "--", label="frozen load, same mass")
    ax[0].axvline(summary["Fc.peak.slosh.t"], color="C0", lw=0.6, ls=":")
    ax[0].set_ylabel("coupler force on wagon [kN]\n(< 0: buffers compressed)")
    ax[1].plot(t, loads_s["P1"] / 1e3, "C0", label="front bogie, sloshing")
    ax[1].plot(t, loads_s["P2"] / 1e3, "C1", label="rear bogie, sloshing")
    ax[1].plot(frozen["time"], loads_f["P1"] / 1e3, "C0--", label="front, frozen")
    ax[1].plot(frozen["time"], loads_f["P2"] / 1e3, "C1--", label="rear, frozen")
    ax[1].set_ylabel("bogie load [kN]")
    ax[2].plot(t, slosh["force.x"] / 1e3, "C2", label="force.x of the liquid on the tank [kN]")
    ax[2].plot(t, -summary["liquid.mass"] * slosh["wagon.a"] / 1e3, "C2--", lw=0.8,
               label="rigid liquid −m_L·ẍ_W [kN]")
    ax2 = ax[2].twinx()
    ax2.plot(t, slosh["centroidTank.x"] - slosh["centroidTank.x"][0], "C3", lw=0.8)
    ax2.set_ylabel("centroid shift, tank x [m]", color="C3")
    ax[2].set_ylabel("liquid force [kN]")
    ax[2].set_xlabel("time [s]")
    T1 = summary["T1.reference"]
    for k in range(1, int(t[-1] / T1) + 2):
        tk = train_onset(summary) + (k - 0.5) * T1
        if tk < t[-1]:
            for a in ax:
                a.axvline(tk, color="0.6", lw=0.5)
    for a in ax:
        a.grid(True, alpha=0.4)
        a.legend(fontsize=8, loc="lower right")
    ax[0].set_title(title, fontsize=10)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def train_onset(summary: Dict) -> float:
    return summary.get("onset", 0.0)


def main(argv=None) -> int:
    d = Train()
    p = argparse.ArgumentParser(
        description="Tank wagon braked through a coupler by a locomotive, two-way coupled with TankSlosh.fmu "
                    "(equations and coupling scheme: the module docstring), against a frozen load.",
)
    p.add_argument("--speed", type=float, default=d.speed, help="initial speed [m/s]; default %(default)g")
    p.add_argument("--decel", type=float, default=d.decel, help="locomotive deceleration [m/s²]; default %(default)g")
    p.add_argument("--ramp", type=float, default=d.ramp, help="brake build-up time [s] (UIC 540 P: 3–5 s); default %(default)g")
    p.add_argument("--stop-time", type=float, default=20.0, help="run length [s]; default %(default)g")
    p.add_argument("--step", type=float, default=0.01, help="communication step [s]; default %(default)g")
    p.add_argument("--k", type=float, default=d.k, help="coupler stiffness [N/m] (category-A buffer secant); default %(default)g")
    p.add_argument("--c", type=float, default=d.c, help="coupler damping [N·s/m] (ζ ≈ 0.2); default %(default)g")
    p.add_argument("--buffer-height", type=float, default=d.buffer_height, help="buffer height above rail [m]; default %(default)g")
    p.add_argument("--added-mass", type=float, default=d.added_mass,
                   help="added-mass correction m_a [kg] of the coupling (default 0: plain explicit)")
    al.add_car_arguments(p)
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="FMU parameter (repeatable), e.g. --param mesh.nx=4")
    p.add_argument("--fmu", default=None, help="the FMU (default: $TANKSLOSH_FMU or target/fmu/TankSlosh.fmu)")
    p.add_argument("--out", default=os.path.join(REPO_ROOT or os.getcwd(), "out"), help="output folder (default %(default)s)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)

    train = Train(speed=args.speed, decel=args.decel, ramp=args.ramp, k=args.k, c=args.c,
                  buffer_height=args.buffer_height, added_mass=args.added_mass)
    car = al.car_from_args(args)
    params = parse_params(args.param)
    if "gravity" in params:
        car.gravity = float(params["gravity"])
    fmu = args.fmu or default_fmu_path()
    t0 = time.time()
    slosh = simulate(fmu, train, car, args.stop_time, args.step, params, progress=not args.no_progress)
    wall = time.time() - t0
    m_l = float(slosh["liquid.mass"][0])
    frozen = simulate(None, train, car, args.stop_time, args.step, liquid_mass=m_l)
    s, loads_s, loads_f = analyse(slosh, frozen, train, car, args.step)
    mb = momentum_balance(slosh, car.tare_mass)
    err = float(np.max(np.abs(mb["dP"] - mb["impulse"])))
    T1 = s["T1.reference"]
    lines = [
        f"train: {train.speed:g} m/s, locomotive deceleration {train.decel:g} m/s² (ramp {train.ramp:g} s), "
        f"{args.stop_time:g} s, step {args.step:g} s; coupler k = {train.k:.3g} N/m, c = {train.c:.3g} N·s/m",
        f"wagon: tare {car.tare_mass / 1e3:g} t + liquid {m_l / 1e3:.2f} t; FMU parameters {params or 'defaults'}",
        f"peak coupler compression: sloshing {s['Fc.peak.slosh'] / 1e3:.1f} kN at t = {s['Fc.peak.slosh.t']:.2f} s "
        f"({(s['Fc.peak.slosh.t'] - s['onset']) / T1:.2f} T1 after the middle of the brake ramp), frozen {s['Fc.peak.frozen'] / 1e3:.1f} kN "
        f"at t = {s['Fc.peak.frozen.t']:.2f} s",
        f"  surge: peak difference {s['Fc.peak.diff'] / 1e3:+.1f} kN ({100 * (s['Fc.peak.ratio'] - 1):+.1f} % of the "
        f"frozen peak); 1 s-averaged sloshing peak {s['Fc.smooth.peak.slosh'] / 1e3:.1f} kN at "
        f"t = {s['Fc.smooth.peak.slosh.t']:.2f} s",
        f"  largest |F_c,slosh − F_c,frozen| {s['Fc.max.diff'] / 1e3:.1f} kN at t = {s['Fc.max.diff.t']:.2f} s; "
        f"1 s-averaged {s['Fc.smooth.max.diff'] / 1e3:.1f} kN",
        f"  period of the (1 s-averaged) difference {s['T.diff']:.2f} s vs reference T1 = 1/{F1_REFERENCE} Hz = "
        f"{T1:.2f} s (linear potential flow, 12 m flat-ended tank half full)",
        f"front bogie: static {s['P1.static'] / 1e3:.1f} kN, peak sloshing (1 s avg) {s['P1.smooth.peak.slosh'] / 1e3:.1f} kN "
        f"at t = {s['P1.smooth.peak.slosh.t']:.2f} s, frozen {s['P1.peak.frozen'] / 1e3:.1f} kN",
        f"bogie-load transfer ΔP/P: sloshing {100 * s['dP/P.slosh']:.1f} %, frozen {100 * s['dP/P.frozen']:.1f} %; "
        f"wheel unloading ΔQ/Q: sloshing {100 * s['dQ/Q.slosh']:.1f} %, frozen {100 * s['dQ/Q.frozen']:.1f} %",
        f"momentum balance: max |ΔP_total − ∫F_c dt| = {err:.3g} N·s "
        f"({100 * err / max(abs(mb['impulse'][-1]), 1e-30):.3f} % of the impulse {mb['impulse'][-1]:.4g} N·s)",
        f"run {wall:.1f} s wall for {args.stop_time:g} s simulated",
    ]
    print("\n".join(lines))
    os.makedirs(args.out, exist_ok=True)
    names = ["loco.x", "loco.v", "loco.a", "wagon.x", "wagon.v", "wagon.a", "coupler.F", "force.x", "moment.y",
             "centroidTank.x", "centroidTank.z"]
    cols = [slosh[n] for n in names] + [loads_s[k] for k in ("P1", "P2", *al.AXLES)] + \
        [frozen[n] for n in ("wagon.x", "wagon.v", "wagon.a", "coupler.F")] + [loads_f["P1"], loads_f["P2"]] + \
        [mb["impulse"], mb["dP"]]
    header = names + ["P1", "P2", *al.AXLES] + ["frozen.wagon.x", "frozen.wagon.v", "frozen.wagon.a",
                                                 "frozen.coupler.F", "frozen.P1", "frozen.P2",
                                                 "coupler.impulse", "momentum.change"]
    csv = os.path.join(args.out, "train_braking.csv")
    write_csv(csv, result_array(header, zip(slosh["time"], *cols)))
    png = os.path.join(args.out, "train_braking.png")
    plot(png, slosh, frozen, loads_s, loads_f, s,
         f"loco braking {train.decel:g} m/s² from {train.speed:g} m/s: coupler peak "
         f"{s['Fc.peak.slosh'] / 1e3:.0f} kN sloshing vs {s['Fc.peak.frozen'] / 1e3:.0f} kN frozen "
         f"(grey: ramp/2 + (k − ½)·T1, T1 = {T1:.2f} s)")
    with open(os.path.join(args.out, "train_braking.txt"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {csv}, {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
