"""The motion library: every prescribed tank motion of the project, each a function of time
returning the pose, the velocity and the acceleration of the tank.

A motion law takes an array of times t [s] and returns ``(pose, velocity, acceleration)``, each
an array of shape (6, len(t)):

- pose: tank.x, y, z [m] of the tank origin and the intrinsic z-y-x angles roll, pitch, yaw
  [rad] (the FMU's pose inputs, :data:`~tankslosh.variables.POSE_INPUTS`);
- velocity: the world velocity of the tank origin [m/s] and the world angular velocity
  [rad/s] (the FMU's velocity inputs, :data:`~tankslosh.variables.VELOCITY_INPUTS`);
- acceleration: the world acceleration of the tank origin [m/s²] and the world angular
  acceleration [rad/s²] (what the axle-load analysis needs for the tare's inertia).

Velocities and accelerations are the exact derivatives of the pose (the tests check them
against finite differences), so the FMU never sees a velocity that disagrees with the motion.
Angular velocities follow from the Euler rates: ω = ψ̇ e_z + θ̇ R_z e_y + φ̇ R_z R_y e_x.

A :class:`Scene` is a motion law with a run length and a communication step. The library:

- the paper's scenes (:data:`SCENES`, :func:`scene`): lateral and longitudinal harmonic
  displacement (Shi, Wang & Wu 2018, §5.1 and §5.2);
- :func:`harmonic_scene`, :func:`displacement_step` (smooth steps), :func:`acceleration_ramp`
  (a steady acceleration, e.g. the uncompensated lateral acceleration of a curve taken as a
  translation), :func:`pulse` (a smooth acceleration pulse), :func:`at_rest`,
  :func:`with_velocity`, :func:`random_motion`;
- train operation: :func:`braking` (to a stop and held, if the run is long enough),
  :func:`buffing` (a buffing impact, as a deceleration pulse), :func:`curve_entry` (a curve
  with its transition: heading, centripetal acceleration and the roll of the cant);
- :func:`track_irregularity`: lateral and vertical track irregularity from the ERRI B176
  (German) track spectra, a realization chosen by a seed, as seen by a rigid car on two bogies;
- :func:`track_run`: a car along a track with a speed law (e.g. :func:`braking_path`), a curve
  with cant and vertical irregularity at once, each a law of the track position;
  :func:`mixed_scene` (``make("mixed")``): the 60 s benchmark scene of all three;
- :func:`custom`: a user's own law.

World frame: x along the track, y lateral (left), z up, gravity along −z.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable, Dict, Mapping, Optional, Tuple

import numpy as np

from .variables import INPUTS, POSE_INPUTS

#: A motion law: time array [s] -> (pose, velocity, acceleration), each of shape (6, len(t)).
MotionLaw = Callable[[np.ndarray], Tuple[np.ndarray, np.ndarray, np.ndarray]]
#: One scalar channel: time array -> (q, q̇, q̈).
Channel = Callable[[np.ndarray], Tuple[np.ndarray, np.ndarray, np.ndarray]]

PAPER = "Shi, Wang & Wu (2018), J. Dynamics and Control, DOI 10.6052/1672-6553-2018-008"


@dataclass(frozen=True)
class Scene:
    """A prescribed tank motion.

    name:       short name (``lateral``, ``braking``, ...)
    stop_time:  end of the run [s] (the run starts at 0)
    step:       communication step the scene is run with by default [s]
    motion:     the motion law, see :data:`MotionLaw`
    description: one line for summaries and plot titles (without the duration, see ``title``)
    source:     where the scene comes from
    axis, amplitude, frequency: for harmonic scenes, the moving pose channel (``tank.x`` ...),
                its amplitude [m or rad] and frequency [Hz]; None otherwise
    """

    name: str
    stop_time: float
    step: float
    motion: MotionLaw = field(repr=False, compare=False)
    description: str = ""
    source: str = ""
    axis: Optional[str] = None
    amplitude: Optional[float] = None
    frequency: Optional[float] = None

    def evaluate(self, t) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(pose, velocity, acceleration) at time(s) t, each of shape (6, n)."""
        return self.motion(np.atleast_1d(np.asarray(t, dtype=float)))

    def pose(self, t) -> np.ndarray:
        """Pose channels (tank.x, y, z [m], roll, pitch, yaw [rad]) at time(s) t, shape (6, n)."""
        return self.evaluate(t)[0]

    def velocity(self, t) -> np.ndarray:
        """Velocity inputs (tank.vx, vy, vz [m/s], wx, wy, wz [rad/s], world) at t, shape (6, n)."""
        return self.evaluate(t)[1]

    def acceleration(self, t) -> np.ndarray:
        """World acceleration of the tank origin [m/s²] and angular acceleration [rad/s²], (6, n)."""
        return self.evaluate(t)[2]

    def inputs_at(self, t: float) -> Dict[str, float]:
        """All twelve input values at one time t, by variable name."""
        pose, vel, _ = self.motion(np.array([float(t)]))
        values = np.concatenate([pose[:, 0], vel[:, 0]])
        return {name: float(v) for name, v in zip(INPUTS, values)}

    @property
    def title(self) -> str:
        """The description with the run's duration, for summaries and plot titles."""
        return f"{self.description}, {self.stop_time:g} s"

    def with_(self, **changes) -> "Scene":
        """A copy with some fields changed, e.g. ``scene('lateral').with_(stop_time=1.0)``."""
        return replace(self, **changes)


# --------------------------------------------------------------------------------------------
# Building laws: channels and Euler angles
# --------------------------------------------------------------------------------------------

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


def angular_rates(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """World angular velocity and acceleration (3, n) from the Euler angles (roll φ, pitch θ,
    yaw ψ), their rates and second rates (each (3, n)), for A = R_z(ψ) R_y(θ) R_x(φ):
    ω = ψ̇ e_z + θ̇ u_y + φ̇ u_x with u_y = R_z e_y, u_x = R_z R_y e_x, and
    α = ψ̈ e_z + θ̈ u_y + θ̇ (ψ̇ e_z × u_y) + φ̈ u_x + φ̇ ((ψ̇ e_z + θ̇ u_y) × u_x)."""
    phi, th, psi = q
    dphi, dth, dpsi = qd
    ddphi, ddth, ddpsi = qdd
    zero = np.zeros_like(psi)
    ez = np.stack([zero, zero, np.ones_like(psi)])
    uy = np.stack([-np.sin(psi), np.cos(psi), zero])
    ux = np.stack([np.cos(psi) * np.cos(th), np.sin(psi) * np.cos(th), -np.sin(th)])
    omega = dpsi * ez + dth * uy + dphi * ux
    frame = dpsi * ez + dth * uy  # the angular velocity that carries u_x
    alpha = (ddpsi * ez + ddth * uy + dth * np.cross(dpsi * ez, uy, axis=0) + ddphi * ux
             + dphi * np.cross(frame, ux, axis=0))
    return omega, alpha


def from_channels(channels: Mapping[int, Channel]) -> MotionLaw:
    """A law from scalar laws of some pose channels (index into POSE_INPUTS → t -> (q, q̇, q̈));
    the other channels stay at 0. Translations: velocity q̇, acceleration q̈; angles: the world
    angular velocity and acceleration of :func:`angular_rates`."""
    channels = dict(channels)

    def motion(t: np.ndarray):
        q, qd, qdd = (np.zeros((6, t.size)) for _ in range(3))
        for k, law in channels.items():
            q[k], qd[k], qdd[k] = law(t)
        vel, acc = qd.copy(), qdd.copy()
        if any(k >= 3 for k in channels):
            vel[3:], acc[3:] = angular_rates(q[3:], qd[3:], qdd[3:])
        return q, vel, acc

    return motion


def custom(pose: Callable[[np.ndarray], np.ndarray], velocity: Callable[[np.ndarray], np.ndarray],
           acceleration: Callable[[np.ndarray], np.ndarray]) -> MotionLaw:
    """A user's own law from three functions of the time array, each returning (6, n) in the
    order of the FMU's inputs (angles as Euler angles, angular rates as world vectors). Wrap it
    in a :class:`Scene` to run it or to compute axle loads for it."""

    def motion(t: np.ndarray):
        return (np.asarray(pose(t), dtype=float), np.asarray(velocity(t), dtype=float),
                np.asarray(acceleration(t), dtype=float))

    return motion


def _index(channel: str) -> int:
    try:
        return POSE_INPUTS.index(channel)
    except ValueError:
        raise ValueError(f"unknown pose channel {channel!r}; known: {', '.join(POSE_INPUTS)}") from None


# --------------------------------------------------------------------------------------------
# Profiles (scalar, exact integrals)
# --------------------------------------------------------------------------------------------

def smoothstep5(tau):
    """Quintic smoothstep s(τ) = 6τ⁵ − 15τ⁴ + 10τ³ on [0, 1] (C², zero rates at both ends),
    its first and second derivatives with respect to τ."""
    tau = np.clip(tau, 0.0, 1.0)
    s = tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)
    ds = 30 * tau ** 2 * (1 - tau) ** 2
    dds = 60 * tau * (1 - tau) * (1 - 2 * tau)
    return s, ds, dds


def ramp_profile(amplitude: float, ramp: float, t0: float = 0.0) -> Channel:
    """An acceleration ramped smoothly from 0 to ``amplitude`` over ``ramp`` seconds from t0
    (cubic smoothstep 3u² − 2u³, C¹) and held; returns t -> (∫∫a, ∫a, a), from 0 at t0."""

    def law(t):
        t = np.asarray(t, dtype=float) - t0
        tp = np.maximum(t, 0.0)
        if ramp <= 0.0:
            return 0.5 * amplitude * tp ** 2, amplitude * tp, np.where(t >= 0.0, amplitude, 0.0)
        u = np.clip(tp / ramp, 0.0, 1.0)
        tail = np.maximum(tp - ramp, 0.0)
        acc = amplitude * (3 * u ** 2 - 2 * u ** 3)
        vel = amplitude * (ramp * (u ** 3 - 0.5 * u ** 4) + tail)
        pos = amplitude * (ramp ** 2 * (0.25 * u ** 4 - 0.1 * u ** 5) + ramp * 0.5 * tail + 0.5 * tail ** 2)
        return pos, vel, acc

    return law


def _uniform(speed: float, law: Optional[Channel] = None) -> Channel:
    """speed·t plus an optional law."""

    def f(t):
        if law is None:
            return speed * t, np.full_like(t, speed), np.zeros_like(t)
        q, qd, qdd = law(t)
        return speed * t + q, speed + qd, qdd

    return f


# --------------------------------------------------------------------------------------------
# The paper's scenes and simple laws
# --------------------------------------------------------------------------------------------

def harmonic_motion(channel: str, amplitude: float, frequency: float) -> MotionLaw:
    """q(t) = amplitude · sin(2π frequency t) on one pose channel, all others at 0."""
    omega = 2.0 * math.pi * frequency

    def law(t):
        return (amplitude * np.sin(omega * t), amplitude * omega * np.cos(omega * t),
                -amplitude * omega ** 2 * np.sin(omega * t))

    return from_channels({_index(channel): law})


def harmonic_scene(name: str, channel: str, amplitude: float, frequency: float, stop_time: float,
                   step: float = 0.01, description: str = "", source: str = "") -> Scene:
    """A scene with a harmonic displacement of one pose channel (see :func:`harmonic_motion`)."""
    return Scene(
        name=name,
        stop_time=stop_time,
        step=step,
        motion=harmonic_motion(channel, amplitude, frequency),
        description=description or f"{channel} = {amplitude:g} · sin(2π · {frequency:g} Hz · t)",
        source=source,
        axis=channel,
        amplitude=amplitude,
        frequency=frequency,
    )


#: The paper's scenes by name. Tank and liquid are the FMU's defaults (R = 1.4 m, cylinder
#: 12 m, half full, water); the displacement starts at zero with the velocity 2π f A, so the
#: tank is already moving at t = 0 (the FMU starts the liquid moving with it). Default
#: communication step 10 ms (the FMU sub-steps internally).
SCENES: Dict[str, Scene] = {
    "lateral": harmonic_scene(
        "lateral", "tank.y", amplitude=0.1, frequency=0.5, stop_time=4.0, step=0.01,
        description="lateral: tank.y = 0.1 m · sin(2π · 0.5 Hz · t)",
        source=PAPER + ", §5.1",
    ),
    "longitudinal": harmonic_scene(
        "longitudinal", "tank.x", amplitude=1.0, frequency=0.1, stop_time=20.0, step=0.01,
        description="longitudinal: tank.x = 1 m · sin(2π · 0.1 Hz · t)",
        source=PAPER + ", §5.2",
    ),
}
#: The paper's two scenes, in the paper's order.
PAPER_SCENES = ("lateral", "longitudinal")


def scene(name: str, **changes) -> Scene:
    """The paper's scene called ``name`` (see :data:`SCENES`), optionally with fields changed:
    ``scene("lateral", stop_time=1.0, step=0.005)``."""
    try:
        s = SCENES[name]
    except KeyError:
        raise KeyError(f"unknown scene {name!r}; known: {', '.join(SCENES)}") from None
    return s.with_(**changes) if changes else s


def at_rest(stop_time: float, step: float = 0.01) -> Scene:
    """The tank standing still."""
    return Scene("rest", stop_time, step, from_channels({}), description="tank at rest")


def with_velocity(sc: Scene, channel: str, v0: float) -> Scene:
    """The scene seen from a frame moving at −v0 along a translation ``channel``: adds v0·t
    and v0."""
    k = _index(channel)
    if k >= 3:
        raise ValueError("with_velocity adds a translation; use a rotation law for angles")
    base = sc.motion

    def motion(t):
        p, v, a = (x.copy() for x in base(t))
        p[k] += v0 * t
        v[k] += v0
        return p, v, a

    return sc.with_(motion=motion, description=f"{sc.description}, from {v0:g} m/s")


def displacement_step(channel: str, distance: float, duration: float, stop_time: float,
                      step: float = 0.01, t0: float = 0.0) -> Scene:
    """The tank moves by ``distance`` along ``channel`` in ``duration`` s from t0 with a
    quintic smoothstep (C²) and then stands still."""

    def law(t):
        s, ds, dds = smoothstep5((t - t0) / duration)
        return distance * s, distance * ds / duration, distance * dds / duration ** 2

    return Scene(name=f"step-{channel}", stop_time=stop_time, step=step, motion=from_channels({_index(channel): law}),
                 description=f"{channel}: smooth step of {distance:g} m in {duration:g} s, then still")


def acceleration_ramp(channel: str, accel: float, ramp: float, stop_time: float, step: float = 0.01,
                      speed: float = 0.0, name: Optional[str] = None) -> Scene:
    """The tank moves at ``speed`` along a translation ``channel`` and its acceleration rises
    smoothly (cubic smoothstep 3τ² − 2τ³) to ``accel`` in ``ramp`` s and is held (an
    acceleration step for a ramp of 0); poses and velocities are the exact integrals. With
    channel tank.y it is the uncompensated lateral acceleration of a curve taken as a
    translation (no yaw, no cant: :func:`curve_entry` has both)."""
    law = _uniform(speed, ramp_profile(accel, ramp))
    return Scene(name=name or f"ramp-{channel}", stop_time=stop_time, step=step,
                 motion=from_channels({_index(channel): law}),
                 description=f"{channel}: {f'{speed:g} m/s, ' if speed else ''}acceleration ramped to "
                             f"{accel:g} m/s² in {ramp:g} s, held")


def pulse(channel: str, peak: float, duration: float, t0: float, stop_time: float, step: float = 0.01,
          speed: float = 0.0) -> Scene:
    """A smooth acceleration pulse a(t) = peak · sin²(π (t − t0)/T) on [t0, t0 + T] (C¹) on a
    translation channel moving at ``speed``, with the exact velocity and position; velocity
    change peak · T / 2."""
    T = duration
    w = 2 * math.pi / T

    def law(t):
        s = np.clip(t - t0, 0.0, T)
        inside = (t > t0) & (t < t0 + T)
        acc = np.where(inside, 0.5 * peak * (1 - np.cos(w * s)), 0.0)
        v_in = 0.5 * peak * (s - np.sin(w * s) / w)
        x_in = 0.5 * peak * (s * s / 2 + (np.cos(w * s) - 1) / w ** 2)
        after = np.maximum(t - t0 - T, 0.0)
        return speed * t + x_in + v_in * after, speed + v_in, acc

    return Scene(f"pulse-{channel}", stop_time, step, from_channels({_index(channel): law}),
                 description=f"{channel}: sin² pulse {peak:g} m/s² × {T:g} s (Δv {peak * T / 2:g} m/s)")


def random_motion(seed: int, stop_time: float, step: float = 0.01, a_max: float = 2.0, az_max: float = 0.5,
                  alpha_max: float = 0.1, angle_max: float = 0.03) -> Scene:
    """Smooth random motion: on each pose channel a sum of three sines with random frequencies
    (0.1 … 1.2 Hz) and phases, starting at the origin; amplitudes scaled so that
    |acceleration| ≤ a_max (x, y), az_max (z) [m/s²], |angle rate rate| ≤ alpha_max [rad/s²]
    and |angle| ≤ angle_max [rad] per channel (within 2×, from the start offset)."""
    rng = np.random.default_rng(seed)
    freqs = rng.uniform(0.1, 1.2, size=(6, 3))
    phases = rng.uniform(0, 2 * math.pi, size=(6, 3))
    weights = rng.uniform(0.3, 1.0, size=(6, 3))
    amps = np.zeros((6, 3))
    for k in range(6):
        w2 = (2 * math.pi * freqs[k]) ** 2
        if k < 3:
            bound = a_max if k < 2 else az_max
            amps[k] = weights[k] * bound / np.sum(weights[k] * w2)
        else:
            amps[k] = weights[k] * min(alpha_max / np.sum(weights[k] * w2), angle_max / np.sum(weights[k]))

    def channel(k):
        om = 2 * math.pi * freqs[k][:, None]
        a, ph = amps[k][:, None], phases[k][:, None]

        def law(t):
            arg = om * t[None, :] + ph
            return (np.sum(a * (np.sin(arg) - np.sin(ph)), axis=0), np.sum(a * om * np.cos(arg), axis=0),
                    -np.sum(a * om ** 2 * np.sin(arg), axis=0))

        return law

    return Scene(f"random-{seed}", stop_time, step, from_channels({k: channel(k) for k in range(6)}),
                 description=f"random smooth motion (seed {seed}, |a| ≤ {a_max:g} m/s² lateral/longitudinal, "
                             f"{az_max:g} vertical, |α| ≤ {alpha_max:g} rad/s², |angle| ≤ {angle_max:g} rad per channel)")


# --------------------------------------------------------------------------------------------
# Train operation: braking, buffing, curves
# --------------------------------------------------------------------------------------------

def stopping_time(decel: float, speed: float, ramp: float) -> float:
    """When a car at ``speed`` [m/s] with the deceleration ramped (cubic smoothstep) to
    ``decel`` [m/s²] over ``ramp`` [s] comes to a stop [s]."""
    if decel <= 0.0 or speed <= 0.0:
        return math.inf if speed > 0.0 else 0.0
    if ramp <= 0.0:
        return speed / decel
    if speed > 0.5 * decel * ramp:
        return 0.5 * ramp + speed / decel
    target = speed / (decel * ramp)  # u³ − u⁴/2 = target on [0, 1], increasing in u
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid ** 3 - 0.5 * mid ** 4 < target:
            lo = mid
        else:
            hi = mid
    return ramp * 0.5 * (lo + hi)


def braking_path(decel: float, speed: float, ramp: float, t0: float = 0.0) -> Tuple[Channel, float]:
    """The distance run s(t), speed ṡ and acceleration s̈ of a car at ``speed`` [m/s] that
    brakes from t0 with the deceleration ramped smoothly (cubic smoothstep) to ``decel``
    [m/s²] over ``ramp`` [s] and held until it stops, then stands still (the deceleration
    drops to zero at the stop); and the time of the stop (inf when it never stops)."""
    prof = ramp_profile(-decel, ramp, t0)
    t_stop = t0 + stopping_time(decel, speed, ramp)
    x_stop = None
    if math.isfinite(t_stop):
        x_stop = float(speed * t_stop + prof(np.array([t_stop]))[0][0])

    def law(t):
        x, v, a = prof(t)
        x, v, a = speed * t + x, speed + v, a
        if x_stop is not None:
            held = t >= t_stop
            x, v, a = np.where(held, x_stop, x), np.where(held, 0.0, v), np.where(held, 0.0, a)
        return x, v, a

    return law, t_stop


def braking(decel: float = 1.5, speed: float = 25.0, ramp: float = 3.0, stop_time: float = 15.0,
            step: float = 0.01, t0: float = 0.0) -> Scene:
    """The car runs at ``speed`` [m/s] along +x and brakes from t0: deceleration ramped
    smoothly (cubic smoothstep) to ``decel`` [m/s²] over ``ramp`` [s] and held until the car
    stops; from then on it stands still, brakes applied (the deceleration drops to zero at the
    stop: the liquid's surge after standstill is part of the run). A negative ``decel`` is a
    traction acceleration (no stop). See :func:`braking_path`."""
    law, t_stop = braking_path(decel, speed, ramp, t0)
    stops = f", stops at {t_stop:.2f} s and holds" if math.isfinite(t_stop) and t_stop < stop_time else ""
    return Scene(name="braking", stop_time=stop_time, step=step, motion=from_channels({0: law}),
                 description=f"braking: {speed:g} m/s, deceleration ramped to {decel:g} m/s² in {ramp:g} s{stops}",
                 source="tankslosh.motion.braking")


def buffing(delta_v: float = 1.0, duration: float = 0.3, t0: float = 0.5, speed: float = 0.0,
            stop_time: float = 10.0, step: float = 0.01) -> Scene:
    """A buffing impact: the car (at ``speed`` along +x) is slowed by ``delta_v`` [m/s] within
    ``duration`` [s] from t0 by a smooth compressive (sin²) deceleration pulse, as when it runs
    into a standing car or is buffed by the train; peak deceleration 2 Δv / T."""
    sc = pulse("tank.x", -2.0 * delta_v / duration, duration, t0, stop_time, step, speed=speed)
    return sc.with_(name="buffing", source="tankslosh.motion.buffing",
                    description=f"buffing: Δv = {delta_v:g} m/s in {duration:g} s at {t0:g} s (peak "
                                f"{2 * delta_v / duration:.3g} m/s²), from {speed:g} m/s")


#: The nominal wheel–rail contact-point spacing of standard gauge (EN 14363) [m].
CONTACT_SPACING = 1.5
G_STD = 9.81


def _gauss_legendre(f, a: np.ndarray, b: np.ndarray, order: int = 8) -> np.ndarray:
    """∫_a^b f for arrays of intervals (vectorized Gauss–Legendre)."""
    x, w = np.polynomial.legendre.leggauss(order)
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    pts = mid[:, None] + half[:, None] * x[None, :]
    return half * (f(pts) * w[None, :]).sum(axis=1)


def curve_entry(speed: float = 20.0, radius: float = 400.0, cant: float = 0.1, transition: float = 4.0,
                t0: float = 1.0, stop_time: float = 10.0, step: float = 0.01, roll_height: float = 2.4,
                left: bool = True, contact_spacing: float = CONTACT_SPACING) -> Scene:
    """The car runs at ``speed`` [m/s] along a straight and from t0 through a transition of
    ``transition`` [s] into a curve of ``radius`` [m] with ``cant`` [m] (superelevation of the
    outer rail), to the left by default.

    Along the transition the curvature and the cant rise with the same cubic smoothstep
    S(τ) = 3τ² − 2τ³ (so the lateral acceleration and the roll rate are continuous). The
    heading ψ = ∫ V κ dt is exact; the track position ∫ V (cos ψ, sin ψ) dt by Gauss–Legendre
    quadrature (8 points per metre, exact to round-off). The car rolls about the track
    centreline in the rail plane by φ = ∓asin(cant / contact_spacing) (the outer rail up), so
    the tank origin, ``roll_height`` above the rail, moves inwards and down with the roll. In
    the car's frame the liquid sees the uncompensated lateral acceleration
    V²/R − g · cant / contact_spacing in the full curve.

    Pose x, y, z are relative to the tank origin at t = 0. (:func:`track_run` at a uniform
    speed, the transition's times turned into track positions.)"""
    a_unc = speed ** 2 / radius - G_STD * cant / contact_spacing
    return track_run(_uniform(speed), stop_time, step, radius=radius, cant=cant, curve_start=speed * t0,
                     transition=speed * transition, left=left, roll_height=roll_height,
                     contact_spacing=contact_spacing, name="curve",
                     description=f"curve entry: {speed:g} m/s into R = {radius:g} m, cant {1000 * cant:g} mm, "
                                 f"transition {transition:g} s (uncompensated {a_unc:.3g} m/s²)").with_(
        source="tankslosh.motion.curve_entry")


# --------------------------------------------------------------------------------------------
# Track irregularity
# --------------------------------------------------------------------------------------------

#: ERRI B176 (German) track spectra: A_v (vertical level) and A_a (alignment) [m·rad] for
#: low and high track disturbance; Ω_c = 0.8246 rad/m, Ω_r = 0.0206 rad/m for both.
TRACK_SPECTRA = {"low": {"vertical": 4.032e-7, "lateral": 2.119e-7},
                 "high": {"vertical": 1.080e-6, "lateral": 6.125e-7}}
OMEGA_C = 0.8246
OMEGA_R = 0.0206


def track_psd(omega, quality: str = "low", direction: str = "lateral") -> np.ndarray:
    """One-sided PSD S(Ω) = A Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²)) [m²/(rad/m)] of vertical level
    or alignment, Ω the spatial angular frequency [rad/m] (ERRI B176)."""
    A = TRACK_SPECTRA[quality][direction]
    omega = np.asarray(omega, dtype=float)
    return A * OMEGA_C ** 2 / ((omega ** 2 + OMEGA_R ** 2) * (omega ** 2 + OMEGA_C ** 2))


def irregularity_components(seed: int, quality: str = "low", direction: str = "lateral",
                            wavelengths: Tuple[float, float] = (3.0, 120.0), n: int = 400):
    """A realization of the irregularity as a sum of cosines A_k cos(Ω_k s + φ_k): Ω_k evenly
    spaced over the wavelength band, A_k = √(2 S(Ω_k) ΔΩ), phases uniform from the seed.
    Returns (Ω, A, φ)."""
    lo, hi = 2 * math.pi / wavelengths[1], 2 * math.pi / wavelengths[0]
    d_omega = (hi - lo) / n
    omega = lo + d_omega * (np.arange(n) + 0.5)
    amp = np.sqrt(2.0 * track_psd(omega, quality, direction) * d_omega)
    phase = np.random.default_rng(seed).uniform(0.0, 2 * math.pi, size=n)
    return omega, amp, phase


#: A law of the track position s [m]: s -> (f, df/ds, d²f/ds²).
TrackLaw = Callable[[np.ndarray], Tuple[np.ndarray, np.ndarray, np.ndarray]]


def bogie_irregularity(seed: int, quality: str, direction: str, half_spacing: float,
                       wavelengths: Tuple[float, float] = (3.0, 120.0),
                       components: int = 400) -> Tuple[TrackLaw, TrackLaw]:
    """What a rigid car on two bogies at ±a (a = ``half_spacing``) that follow the rails
    exactly sees of the irregularity η(s) = Σ A_k cos(Ω_k s + φ_k)
    (:func:`irregularity_components`), as laws of the track position s of its centre, each
    taken from 0 at s = 0:

    - the mean ½(η(s + a) + η(s − a)) = Σ A cos(Ω a) cos(Ω s + φ) (the displacement);
    - the slope (η(s + a) − η(s − a)) / (2a) = −Σ A sin(Ω a) sin(Ω s + φ) / a (the angle).

    Their s-derivatives are the exact term-by-term ones."""
    om, amp, ph = irregularity_components(seed, quality, direction, wavelengths, components)
    a = half_spacing
    c_mean = amp * np.cos(om * a)
    c_slope = -amp * np.sin(om * a) / a

    def mean(s):
        arg = om[:, None] * s[None, :] + ph[:, None]
        return (np.sum(c_mean[:, None] * (np.cos(arg) - np.cos(ph)[:, None]), axis=0),
                -np.sum((c_mean * om)[:, None] * np.sin(arg), axis=0),
                -np.sum((c_mean * om * om)[:, None] * np.cos(arg), axis=0))

    def slope(s):
        arg = om[:, None] * s[None, :] + ph[:, None]
        return (np.sum(c_slope[:, None] * (np.sin(arg) - np.sin(ph)[:, None]), axis=0),
                np.sum((c_slope * om)[:, None] * np.cos(arg), axis=0),
                -np.sum((c_slope * om * om)[:, None] * np.sin(arg), axis=0))

    return mean, slope


def along(law: TrackLaw, path: Channel, scale: float = 1.0) -> Channel:
    """``scale`` · f(s(t)) as a law of time for a car whose track position is ``path``
    (t -> (s, ṡ, s̈)): by the chain rule q̇ = f'(s) ṡ, q̈ = f''(s) ṡ² + f'(s) s̈."""

    def channel(t):
        s, v, a = path(t)
        f, df, ddf = law(s)
        return scale * f, scale * df * v, scale * (ddf * v * v + df * a)

    return channel


def track_irregularity(seed: int = 0, speed: float = 25.0, quality: str = "low", stop_time: float = 10.0,
                       step: float = 0.01, bogie_spacing: float = 9.5, lateral: bool = True,
                       vertical: bool = True, wavelengths: Tuple[float, float] = (3.0, 120.0),
                       components: int = 400) -> Scene:
    """The car runs at ``speed`` [m/s] over track with lateral (alignment) and vertical (level)
    irregularity of the ERRI B176 spectra (``quality`` low or high), the realization fixed by
    ``seed`` (independent phases for the two directions: seeds 2 seed and 2 seed + 1).

    The car body is taken as rigid on two bogies at ±a (a = bogie_spacing / 2) that follow the
    rails exactly (no suspension, :func:`bogie_irregularity`): with η(s) the irregularity at
    track position s = V t, y = ½(η(s + a) + η(s − a)), yaw = (η(s + a) − η(s − a)) / (2a),
    and likewise z and pitch = −(ζ(s + a) − ζ(s − a)) / (2a) (small angles); poses start at 0."""
    path = _uniform(speed)
    channels: Dict[int, Channel] = {0: path}
    for direction, offset, (k_shift, k_angle, sign) in (("lateral", 0, (1, 5, 1.0)), ("vertical", 1, (2, 4, -1.0))):
        if (lateral, vertical)[offset]:
            mean, slope = bogie_irregularity(seed * 2 + offset, quality, direction, 0.5 * bogie_spacing,
                                             wavelengths, components)
            channels[k_shift], channels[k_angle] = along(mean, path), along(slope, path, sign)
    return Scene(name="irregularity", stop_time=stop_time, step=step, motion=from_channels(channels),
                 source="ERRI B176 track spectra, tankslosh.motion.track_irregularity",
                 description=f"track irregularity ({quality} disturbance, seed {seed}, {speed:g} m/s, "
                             f"λ {wavelengths[0]:g}–{wavelengths[1]:g} m)")


# --------------------------------------------------------------------------------------------
# A run along a track: speed law, curve with cant, vertical irregularity, all at once
# --------------------------------------------------------------------------------------------

def _transition(s0: float, length: float) -> TrackLaw:
    """The transition's cubic smoothstep S(σ) = 3σ² − 2σ³, σ = (s − s0)/length clipped to
    [0, 1], as a law of s with its derivatives; :func:`_transition_integral` is ∫₀ˢ S."""

    def law(s):
        tau = np.clip((s - s0) / length, 0.0, 1.0)
        inside = (s > s0) & (s < s0 + length)
        return (3 * tau ** 2 - 2 * tau ** 3, np.where(inside, 6 * tau * (1 - tau) / length, 0.0),
                np.where(inside, (6 - 12 * tau) / length ** 2, 0.0))

    return law


def _transition_integral(s, s0: float, length: float):
    tau = np.clip((s - s0) / length, 0.0, 1.0)
    return length * (tau ** 3 - 0.5 * tau ** 4) + np.maximum(s - s0 - length, 0.0)


def track_run(path: Channel, stop_time: float, step: float = 0.01, radius: Optional[float] = None,
              cant: float = 0.0, curve_start: float = 0.0, transition: float = 80.0, left: bool = True,
              roll_height: float = 2.4, contact_spacing: float = CONTACT_SPACING,
              irregularity_seed: Optional[int] = None, quality: str = "low",
              wavelengths: Tuple[float, float] = (3.0, 120.0), components: int = 400,
              bogie_spacing: float = 9.5, name: str = "track", description: str = "") -> Scene:
    """A car along a track, every effect a law of its track position s:

    - ``path``: t -> (s, ṡ, s̈), the distance run, its speed and acceleration (e.g.
      :func:`braking_path`, or a uniform speed);
    - a curve (``radius`` [m], None for straight track) with ``cant`` [m], entered at
      ``curve_start`` [m] through a transition of ``transition`` [m] along which the curvature
      and the cant rise with the same cubic smoothstep S(s) (:func:`curve_entry`'s geometry,
      here in s, so that the speed may change): heading ψ(s) = κ ∫ S ds, track point
      P(s) = ∫ (cos ψ, sin ψ) ds by Gauss–Legendre quadrature (8 points per metre, exact to
      round-off), roll φ(s) = ∓asin(cant / contact_spacing) S(s) about the track centreline in
      the rail plane, so the tank origin ``roll_height`` above the rail moves with the roll;
    - vertical irregularity (``irregularity_seed``; None for none) of the ERRI B176 level
      spectrum (``quality``, ``wavelengths``) as seen by the car on two bogies
      (:func:`bogie_irregularity`, the seed mapped as :func:`track_irregularity` does): the
      tank origin is lifted by the bogies' mean ζ̄(s), and pitched by −ζ'(s), their slope.

    In time every law f(s) becomes f(s(t)) with ḟ = f' ṡ, f̈ = f'' ṡ² + f' s̈ (:func:`along`).
    The translation is P(s) + r − h e_z + ζ̄ e_z with r = R_z(ψ) R_x(φ) h e_z, and ṙ = ω' × r,
    r̈ = α' × r + ω' × (ω' × r) with ω', α' the rates of R_z(ψ) R_x(φ); the orientation is
    (φ, −ζ', ψ) with its rates from :func:`angular_rates`. Poses are relative to the tank origin
    at t = 0. With a uniform path the curve is :func:`curve_entry` and the irregularity is the
    vertical part of :func:`track_irregularity`."""
    sign = 1.0 if left else -1.0
    kappa = sign / radius if radius else 0.0
    phi0 = -sign * math.asin(cant / contact_spacing) if radius else 0.0
    shape = _transition(curve_start, transition)
    if irregularity_seed is not None:
        level, slope = bogie_irregularity(irregularity_seed * 2 + 1, quality, "vertical", 0.5 * bogie_spacing,
                                          wavelengths, components)
    h = roll_height

    def heading(s):
        return kappa * _transition_integral(s, curve_start, transition)

    def track(s):
        """Track point (2, n) in the rail plane: ∫₀ˢ (cos ψ, sin ψ) dσ on 1 m panels."""
        smax = float(np.max(s)) if s.size else 0.0
        nodes = np.unique(np.concatenate([np.arange(0.0, smax, 1.0), [curve_start, curve_start + transition, smax]]))
        nodes = nodes[(nodes >= 0.0) & (nodes <= smax)]
        out = np.zeros((2, s.size))
        for row, fn in enumerate((np.cos, np.sin)):
            f = lambda x: fn(heading(x))  # noqa: E731
            panels = _gauss_legendre(f, nodes[:-1], nodes[1:]) if nodes.size > 1 else np.zeros(0)
            cum = np.concatenate([[0.0], np.cumsum(panels)])
            k = np.clip(np.searchsorted(nodes, s, side="right") - 1, 0, max(nodes.size - 1, 0))
            out[row] = cum[k] + _gauss_legendre(f, nodes[k], np.maximum(s, nodes[k]))
        return out

    def motion(t):
        s, v, a = path(t)
        zero = np.zeros_like(t)
        S = along(shape, path)(t)
        psi = heading(s)
        psi_rates = (kappa * v * shape(s)[0], kappa * (S[1] * v + shape(s)[0] * a))
        phi, dphi, ddphi = (phi0 * x for x in S)
        if irregularity_seed is not None:
            z, dz, ddz = along(level, path)(t)
            th, dth, ddth = along(slope, path, -1.0)(t)
        else:
            z = dz = ddz = th = dth = ddth = zero
        # the roll about the rail plane moves the tank origin: r = R_z(ψ) R_x(φ) h e_z
        omega_r, alpha_r = angular_rates(np.stack([phi, zero, psi]), np.stack([dphi, zero, psi_rates[0]]),
                                         np.stack([ddphi, zero, psi_rates[1]]))
        r = h * np.stack([np.sin(psi) * np.sin(phi), -np.cos(psi) * np.sin(phi), np.cos(phi)])
        cos_psi, sin_psi = np.cos(psi), np.sin(psi)
        pos = np.vstack([track(s), z]) + r - np.array([[0.0], [0.0], [h]])
        vel = np.stack([v * cos_psi, v * sin_psi, dz]) + np.cross(omega_r, r, axis=0)
        acc = (np.stack([a * cos_psi - v * psi_rates[0] * sin_psi, a * sin_psi + v * psi_rates[0] * cos_psi, ddz])
               + np.cross(alpha_r, r, axis=0) + np.cross(omega_r, np.cross(omega_r, r, axis=0), axis=0))
        q = np.stack([phi, th, psi])
        omega, alpha = angular_rates(q, np.stack([dphi, dth, psi_rates[0]]), np.stack([ddphi, ddth, psi_rates[1]]))
        return np.vstack([pos, q]), np.vstack([vel, omega]), np.vstack([acc, alpha])

    return Scene(name=name, stop_time=stop_time, step=step, motion=motion, source="tankslosh.motion.track_run",
                 description=description or "a run along a track")


def mixed_scene(seed: int = 1, speed: float = 20.0, curve_at: float = 2.0, transition: float = 4.0,
                radius: float = 225.0, cant: float = 0.15, brake_at: float = 12.0, decel: float = 1.0,
                ramp: float = 2.0, quality: str = "low", band: Tuple[float, float] = (1.0, 15.0),
                stop_time: float = 60.0, step: float = 0.01) -> Scene:
    """The mixed benchmark scene (60 s by default; :func:`track_run` with every effect):

    - a curve entry at ``speed`` [m/s] from ``curve_at`` [s] through a transition of
      ``transition`` [s] (both taken at ``speed``) into R = ``radius`` [m] with ``cant`` [m]:
      the uncompensated lateral acceleration ramps to V²/R − g cant / 1.5 m (0.80 m/s² at the
      defaults) and the roll to −asin(cant / 1.5 m) (−0.10 rad);
    - braking in the curve from ``brake_at`` [s] at ``decel`` [m/s²] (ramped in ``ramp`` s) to
      rest, then standing still in the canted curve to the end (the liquid then sees the cant's
      g · cant / 1.5 m inwards, and its surge);
    - vertical track irregularity of the ERRI B176 spectrum (``quality``, the realization fixed
      by ``seed``) over the wavelengths that ``speed`` turns into the frequency ``band`` [Hz]
      (1–15 Hz: 1.33–20 m at 20 m/s; lower as the car slows, none at rest)."""
    path, t_stop = braking_path(decel, speed, ramp, brake_at)
    wavelengths = (speed / band[1], speed / band[0])
    a_unc = speed ** 2 / radius - G_STD * cant / CONTACT_SPACING
    return track_run(path, stop_time, step, radius=radius, cant=cant, curve_start=speed * curve_at,
                     transition=speed * transition, irregularity_seed=seed, quality=quality,
                     wavelengths=wavelengths, name="mixed",
                     description=f"mixed: {speed:g} m/s into R = {radius:g} m with cant {1000 * cant:g} mm "
                                 f"at {curve_at:g}–{curve_at + transition:g} s (uncompensated {a_unc:.2f} m/s², "
                                 f"roll {math.asin(cant / CONTACT_SPACING):.3f} rad), braking at {decel:g} m/s² "
                                 f"from {brake_at:g} s to rest at {t_stop:.1f} s and held, vertical irregularity "
                                 f"({quality}, seed {seed}, {band[0]:g}–{band[1]:g} Hz at full speed)")


# --------------------------------------------------------------------------------------------
# Scenes by name (parameter studies, command lines)
# --------------------------------------------------------------------------------------------

def _paper(name: str) -> Callable[..., Scene]:
    def factory(stop_time: Optional[float] = None, step: Optional[float] = None) -> Scene:
        changes = {k: v for k, v in (("stop_time", stop_time), ("step", step)) if v is not None}
        return scene(name, **changes)

    factory.__doc__ = f"The paper's {name} scene, optionally shortened or with another step."
    return factory


#: Scene factories by name: keyword arguments -> Scene.
FACTORIES: Dict[str, Callable[..., Scene]] = {
    "lateral": _paper("lateral"),
    "longitudinal": _paper("longitudinal"),
    "rest": at_rest,
    "braking": braking,
    "buffing": buffing,
    "curve": curve_entry,
    "irregularity": track_irregularity,
    "ramp": acceleration_ramp,
    "step": displacement_step,
    "pulse": pulse,
    "mixed": mixed_scene,
}


def make(name: str, **kwargs) -> Scene:
    """The scene ``name`` of :data:`FACTORIES` built with ``kwargs``."""
    try:
        factory = FACTORIES[name]
    except KeyError:
        raise KeyError(f"unknown scene {name!r}; known: {', '.join(FACTORIES)}") from None
    return factory(**kwargs)
