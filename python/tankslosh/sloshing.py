"""Sloshing measurements: the estimators (frequency and damping from a record, sloshing mass,
quasi-static shift), the runs through the FMU that feed them, and the reference values of
linear potential flow and statics. Used by tests/test_accuracy.py and by scripts/accuracy.py
(docs/accuracy.md), so that the tests and the report measure the same way; the excitations are
laws of :mod:`tankslosh.motion`.

Reference values (copied from the project's method notes, §6, "linear potential flow and
statics, R = 1.4 m, g = 9.81 m/s²"; computed and cross-checked there, the quasi-static ones
exact):

- transverse λ = ω²R/g of the first antisymmetric mode for h/D = 0.1 … 0.9:
  1.0438, 1.0970, 1.1627, 1.2460, 1.3557, 1.5075, 1.7346, 2.1237, 3.0214; f = √(λg/R)/2π
  (half full: 0.4905 Hz);
- first longitudinal mode, L = 12 m, flat ends, half full: 0.1348 Hz;
- sloshing mass / liquid mass: 0.569 (first transverse, half full), 0.786 (first
  longitudinal, flat ends);
- quasi-static centroid radius of a circular section of fill half-angle α
  (cos α = (R − h)/R): d = 4R sin³α / [3(2α − sin 2α)]; a lateral acceleration a tilts the
  free surface by θ = atan(a/g): Δy = d sin θ, Δz = d(1 − cos θ) (tank frame, the liquid
  moves against the acceleration and rises); half full at 0.1 g: 0.0595 m and 0.0030 m;
- quasi-static longitudinal shift of a prism with flat ends: Δx = b L² tan θ / (12 A) with
  the free-surface width b = 2R sin α and the section area A; half full: L²/(3πR) tan θ
  = 10.91 tan θ m.

Estimators:

- frequency and damping of free sloshing: after a smooth displacement step of the tank
  (quintic smoothstep, ≤ 2 cm, then held still), the centroid coordinate along the excited
  axis minus its final mean is fitted by least squares with a damped sinusoid
  A e^{−ζω(t−t₀)} cos(ω_d(t−t₀) + φ), ω_d = ω√(1−ζ²), by a grid search over ω followed by
  Gauss–Newton on (ω, ζ) with the linear parameters eliminated; the logarithmic decrement
  gives the damping ratio ζ;
- sloshing mass: a linear oscillator of mass m_s driven by the tank's acceleration Ÿ(t)
  (the mechanical analog: x_s'' + ω²x_s = −Ÿ) is left, after the tank stops, oscillating with
  the amplitude X_s = |∫Ÿ(τ) e^{−iωτ} dτ| / ω (damping corrected to the pulse's centre); the
  liquid centroid then oscillates with (m_s/m) X_s about its final position, so
  m_s/m = A_c / X_s with A_c the fitted centroid amplitude at the pulse centre. (With the
  tank still, the force on the tank is −m ÿ_c: the force amplitude m ω² A_c carries the same
  information, so the centroid is used.)
- quasi-static shift: the centroid in the tank frame averaged over whole periods of the
  first mode after a smooth ramp of the acceleration (the residual sloshing averages out),
  minus its initial value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, Mapping, Optional

import numpy as np

from . import motion
from .fmu import run_scene
from .variables import CENTROID_TANK, FORCE

G = 9.81
R = 1.4
L = 12.0

#: λ = ω²R/g of the first transverse (antisymmetric) mode by fill h/D (method notes §6).
TRANSVERSE_LAMBDA = {0.1: 1.0438, 0.2: 1.0970, 0.3: 1.1627, 0.4: 1.2460, 0.5: 1.3557, 0.6: 1.5075,
                     0.7: 1.7346, 0.8: 2.1237, 0.9: 3.0214}
#: First longitudinal mode, L = 12 m, flat ends, half full [Hz].
LONGITUDINAL_FREQUENCY_HALF = 0.1348
#: Sloshing mass fractions (first modes, half full; longitudinal with flat ends).
TRANSVERSE_SLOSHING_MASS_HALF = 0.569
LONGITUDINAL_SLOSHING_MASS_HALF = 0.786


def transverse_frequency(h_over_d: float, radius: float = R, g: float = G) -> float:
    """f = √(λ g / R) / 2π of the first transverse mode [Hz]."""
    return math.sqrt(TRANSVERSE_LAMBDA[round(h_over_d, 1)] * g / radius) / (2 * math.pi)


def fill_half_angle(h: float, radius: float = R) -> float:
    """α with cos α = (R − h)/R."""
    return math.acos((radius - h) / radius)


def centroid_radius(h: float, radius: float = R) -> float:
    """Distance d of the centroid of the circular segment from the axis: 4R sin³α / [3(2α − sin 2α)]."""
    a = fill_half_angle(h, radius)
    return 4 * radius * math.sin(a) ** 3 / (3 * (2 * a - math.sin(2 * a)))


def lateral_shift(h: float, accel: float, radius: float = R, g: float = G) -> tuple:
    """(Δy, Δz) of the centroid in the tank frame under a lateral acceleration +a (the liquid
    moves to −y): (−d sin θ, d(1 − cos θ))."""
    theta = math.atan(accel / g)
    d = centroid_radius(h, radius)
    return -d * math.sin(theta), d * (1 - math.cos(theta))


def longitudinal_shift(h: float, accel: float, length: float = L, radius: float = R, g: float = G) -> float:
    """Δx = −b L² tan θ / (12 A) for a flat-ended tank (the liquid moves against +a)."""
    a = fill_half_angle(h, radius)
    b = 2 * radius * math.sin(a)
    area = radius ** 2 * (a - math.sin(a) * math.cos(a))
    return -b * length ** 2 * (accel / g) / (12 * area)


# ------------------------------------------------------------------------------------------
# Estimators
# ------------------------------------------------------------------------------------------

@dataclass
class DampedFit:
    omega: float  # undamped natural frequency [rad/s]
    zeta: float  # damping ratio [1]
    amplitude: float  # amplitude at t0
    phase: float
    t0: float
    rms_residual: float  # RMS misfit relative to the amplitude

    @property
    def frequency(self) -> float:
        return self.omega / (2 * math.pi)


def _linear_part(t, y, omega, zeta, t0):
    wd = omega * math.sqrt(max(1 - zeta * zeta, 1e-12))
    env = np.exp(-zeta * omega * (t - t0))
    basis = np.stack([env * np.cos(wd * (t - t0)), env * np.sin(wd * (t - t0)), np.ones_like(t)], axis=1)
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    resid = y - basis @ coef
    return coef, resid


def fit_damped_sinusoid(t: np.ndarray, y: np.ndarray, f_guess: float, t0: float) -> DampedFit:
    """Least-squares fit of y ≈ e^{−ζω(t−t0)}(a cos ω_d(t−t0) + b sin ω_d(t−t0)) + c."""
    best = None
    for f in np.linspace(0.7 * f_guess, 1.3 * f_guess, 241):
        _, r = _linear_part(t, y, 2 * math.pi * f, 0.0, t0)
        cost = float(r @ r)
        if best is None or cost < best[0]:
            best = (cost, 2 * math.pi * f)
    omega, zeta = best[1], 0.0
    for _ in range(30):  # Gauss–Newton on (ω, ζ) by finite-difference Jacobian
        _, r0 = _linear_part(t, y, omega, zeta, t0)
        jac = []
        for d in ((1e-6 * omega, 0.0), (0.0, 1e-6)):
            _, r1 = _linear_part(t, y, omega + d[0], zeta + d[1], t0)
            jac.append((r1 - r0) / (d[0] + d[1]))
        jac = np.stack(jac, axis=1)
        step, *_ = np.linalg.lstsq(jac, -r0, rcond=None)
        omega += step[0]
        zeta = float(np.clip(zeta + step[1], -0.5, 0.9))
        if abs(step[0]) < 1e-10 * omega and abs(step[1]) < 1e-10:
            break
    coef, resid = _linear_part(t, y, omega, zeta, t0)
    amp = math.hypot(coef[0], coef[1])
    return DampedFit(omega=omega, zeta=zeta, amplitude=amp, phase=math.atan2(-coef[1], coef[0]), t0=t0,
                     rms_residual=float(np.sqrt(np.mean(resid ** 2))) / max(amp, 1e-300))


def dominant_frequency(t: np.ndarray, y: np.ndarray) -> float:
    """The frequency [Hz] of the largest peak of the spectrum of y − mean(y) (uniform samples;
    zero-padded 8× and refined by a parabola through the peak's three bins)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float) - np.mean(y)
    dt = float(np.median(np.diff(t)))
    n = 8 * y.size
    spec = np.abs(np.fft.rfft(y * np.hanning(y.size), n))
    spec[0] = 0.0
    k = int(np.argmax(spec))
    if 0 < k < spec.size - 1:
        a, b, c = spec[k - 1], spec[k], spec[k + 1]
        k = k + 0.5 * (a - c) / (a - 2 * b + c)
    return float(k / (n * dt))


def frequency_damping(t, y, t0: Optional[float] = None, f_guess: Optional[float] = None) -> DampedFit:
    """Frequency and damping ratio of a free decay recorded as (t, y), e.g. a centroid or force
    channel after the excitation has stopped: a damped sinusoid plus offset fitted by least
    squares (:func:`fit_damped_sinusoid`), its frequency started from the record's spectrum
    unless ``f_guess`` is given; amplitude and phase refer to ``t0`` (default: the first
    sample). ``.frequency`` [Hz] and ``.zeta`` [1] are the answers."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    guess = f_guess if f_guess is not None else dominant_frequency(t, y)
    return fit_damped_sinusoid(t, y, guess, float(t[0]) if t0 is None else t0)


@dataclass
class FreeSloshing:
    """Outcome of a free-sloshing run."""

    frequency: float  # [Hz]
    damping_ratio: float  # [1]
    sloshing_mass_fraction: float  # m_s / m
    fit: DampedFit
    result: Any  # the FMU's result array


def free_sloshing(fmu_path: str, axis: str, parameters: Mapping[str, Any], f_guess: float,
                  distance: float = 0.02, periods: float = 5.0, step: float = 0.01,
                  progress: bool = False) -> FreeSloshing:
    """Free sloshing along ``axis`` ('x' or 'y'): the tank moves by ``distance`` in half a
    period of the expected mode with a quintic smoothstep and then stands still for
    ``periods`` periods, through which the centroid is fitted (see the module doc)."""
    channel = f"tank.{axis}"
    duration = 0.5 / f_guess
    stop = round((duration + periods / f_guess) / step) * step
    sc = motion.displacement_step(channel, distance, duration, stop, step)
    params = dict(parameters)
    params.setdefault("motion.velocityInputs", True)
    res = run_scene(fmu_path, sc, parameters=params, step=step, progress=progress,
                           output=[f"centroidTank.{axis}", f"force.{axis}", "liquid.mass"])
    t = res["time"]
    keep = t >= duration + 1e-9
    t0 = 0.5 * duration
    fit = fit_damped_sinusoid(t[keep], res[f"centroidTank.{axis}"][keep], f_guess, t0)
    # X_s = |∫ Ÿ e^{−iωτ} dτ| / ω for the oscillator driven by the tank's acceleration
    tau = np.linspace(0.0, duration, 2001)
    accel = sc.acceleration(tau)[motion.POSE_INPUTS.index(channel)]
    spectrum = np.trapezoid(accel * np.exp(-1j * fit.omega * tau), tau)
    x_s = abs(spectrum) / fit.omega
    return FreeSloshing(frequency=fit.frequency, damping_ratio=fit.zeta,
                        sloshing_mass_fraction=fit.amplitude / x_s, fit=fit, result=res)


@dataclass
class QuasiStatic:
    shift: np.ndarray  # mean centroid shift (tank frame) [m], x, y, z
    result: Any


def quasi_static(fmu_path: str, axis: str, accel: float, parameters: Mapping[str, Any], period: float,
                 ramp_periods: float = 2.5, hold_periods: float = 2.0, step: float = 0.01,
                 progress: bool = False) -> QuasiStatic:
    """Ramps the acceleration along ``axis`` to ``accel`` over ``ramp_periods`` periods of
    the first mode, holds it, and averages the tank-frame centroid over the last
    ``hold_periods`` whole periods (the first half period after the ramp is skipped)."""
    channel = f"tank.{axis}"
    ramp = ramp_periods * period
    t_avg0 = ramp + 0.5 * period
    stop = round((t_avg0 + hold_periods * period) / step) * step
    sc = motion.acceleration_ramp(channel, accel, ramp, stop, step)
    params = dict(parameters)
    params.setdefault("motion.velocityInputs", True)
    res = run_scene(fmu_path, sc, parameters=params, step=step, progress=progress,
                           output=CENTROID_TANK + FORCE)
    t = res["time"]
    window = (t > stop - hold_periods * period + 1e-9)
    c = np.stack([res[n] for n in CENTROID_TANK])
    shift = c[:, window].mean(axis=1) - c[:, 0]
    return QuasiStatic(shift=shift, result=res)
