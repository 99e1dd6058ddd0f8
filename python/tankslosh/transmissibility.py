"""The liquid's force under a small harmonic tank translation, through the FMU, against an
incompressible liquid in a rigid tank.

For x(t) = A sin(omega t) along one axis (acceleration amplitude a = A omega^2) the steady
dynamic force amplitude |F - F_static| / (m a) of an incompressible liquid is exactly 1
vertically and |1 - sum_n mu_n omega^2 / (omega^2 - omega_n^2)| horizontally (the modal sum of
linear potential flow, :mod:`tankslosh.potential_flow`). A penalty liquid departs from it where
its compression and wall-contact modes lie: this is the measure of whether the FMU's force is
right in the band a vehicle model excites.

The drive: velocity inputs (``motion.velocityInputs = true``), the pose and velocity of the
harmonic law set at every communication point, ``steps_per_period`` communication steps a
period (no internal step longer than the communication step is taken then). The liquid starts
moving with the tank (its velocity given at initialization), which excites the sloshing modes
slightly; they hardly decay, so the fit of the force over whole drive periods after a settling
time includes sine and cosine terms at the sloshing frequencies beside the drive's.
"""

from __future__ import annotations

import math
import os
import time as _time
from dataclasses import dataclass, field
from typing import Dict, Mapping, Optional, Sequence

import numpy as np

from . import potential_flow
from .fmu import Slave

#: Axis name -> (pose input, velocity input, force output, potential-flow direction).
AXES: Dict[str, tuple] = {
    "x": ("tank.x", "tank.vx", "force.x", "longitudinal"),
    "y": ("tank.y", "tank.vy", "force.y", "lateral"),
    "z": ("tank.z", "tank.vz", "force.z", "vertical"),
}


@dataclass(frozen=True)
class HarmonicCase:
    """One harmonic excitation: axis 'x', 'y' or 'z', frequency [Hz], acceleration amplitude
    [m/s^2], the fill as h/D, and further FMU parameters by name."""

    axis: str
    frequency: float
    acceleration: float = 0.5
    fill: float = 0.5
    parameters: Mapping[str, object] = field(default_factory=dict)

    @property
    def amplitude(self) -> float:
        """Displacement amplitude A = a / omega^2 [m]."""
        return self.acceleration / (2.0 * math.pi * self.frequency) ** 2


@dataclass
class HarmonicResponse:
    """What one run measured: |F_dyn| / (m a) from the instantaneous force output and from
    the step-mean force (``forceMean``), the largest contact penetration [m], the FMU's
    internal steps and the run's wall time [s]."""

    case: HarmonicCase
    ratio: float
    ratio_mean: float
    max_penetration: float
    steps: int
    wall: float


def fit_amplitude(t: np.ndarray, f: np.ndarray, frequency: float,
                  other_frequencies: Sequence[float] = ()) -> float:
    """Amplitude of the component of f(t) at `frequency` [Hz], by least squares on
    1, t, sin and cos at `frequency` and at each of `other_frequencies` (the free modes the
    start excites; those within 20 % of the drive are left out, they would be confused with
    it)."""
    t = np.asarray(t, dtype=float)
    cols = [np.ones_like(t), t - t.mean()]
    w = 2.0 * math.pi * frequency
    cols += [np.sin(w * t), np.cos(w * t)]
    for g in other_frequencies:
        if abs(g / frequency - 1.0) > 0.2:
            cols += [np.sin(2.0 * math.pi * g * t), np.cos(2.0 * math.pi * g * t)]
    a = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(a, np.asarray(f, dtype=float), rcond=None)
    return float(math.hypot(coef[2], coef[3]))


def free_frequencies(case: HarmonicCase, radius: float, length: float,
                     min_mass: float = 1e-3) -> list:
    """Potential-flow frequencies [Hz] of the modes the axis excites with a mass fraction
    above `min_mass` (the sloshing the start leaves ringing)."""
    direction = AXES[case.axis][3]
    ms = potential_flow.modes(case.fill, direction, radius, length)
    return [float(f) for f, mu in zip(ms.freq_hz, ms.mass_fraction) if mu > min_mass]


def reference(case: HarmonicCase, radius: float = 1.4, length: float = 12.0) -> float:
    """|F_dyn| / (m a) of the incompressible liquid in a rigid tank (flat ends)."""
    return potential_flow.transmissibility(case.fill, AXES[case.axis][3], case.frequency,
                                           radius, length)


def near_resonance(case: HarmonicCase, band: float = 0.05, radius: float = 1.4,
                   length: float = 12.0, min_mass: float = 1e-3) -> bool:
    """Whether the drive lies within ±band of a potential-flow sloshing frequency whose mode
    carries more than `min_mass` of the liquid (there the linear response is unbounded)."""
    return any(abs(case.frequency / f - 1.0) < band
               for f in free_frequencies(case, radius, length, min_mass))


def run(fmu: str, case: HarmonicCase, steps_per_period: int = 100, settle: float = 3.0,
        fit: float = 2.0, min_cycles: int = 4, radius: float = 1.4,
        length: float = 12.0) -> HarmonicResponse:
    """Drives one harmonic case through the FMU (an .fmu path, or a folder it was extracted
    to, :func:`tankslosh.fmu.extract`, to extract it once for many runs) and
    fits the steady force amplitude over the last ``max(fit, min_cycles periods)`` seconds
    after ``max(settle, min_cycles periods)`` (both whole periods)."""
    pose, vel, out, _ = AXES[case.axis]
    w = 2.0 * math.pi * case.frequency
    amp = case.amplitude
    period = 1.0 / case.frequency
    n_settle = max(math.ceil(settle / period), min_cycles)
    n_fit = max(math.ceil(fit / period), min_cycles)
    dt = period / steps_per_period
    params = {"tank.radius": radius, "tank.length": length, "tank.headDepth": 0.0,
              "fill.height": 2.0 * radius * case.fill, "motion.velocityInputs": True,
              **case.parameters}
    start = _time.perf_counter()
    times, force, force_mean = [], [], []
    penetration = 0.0
    with Slave(fmu, unzipdir=fmu if os.path.isdir(fmu) else None) as s:
        s.setup(parameters=params, inputs={pose: 0.0, vel: amp * w})
        mass = s.get("liquid.mass")
        total = (n_settle + n_fit) * steps_per_period
        mean_name = "forceMean." + out.split(".")[1]
        for k in range(total):
            t = k * dt
            s.set({pose: amp * math.sin(w * t), vel: amp * w * math.cos(w * t)})
            t_next = s.step_on_grid(dt)
            if k >= n_settle * steps_per_period:
                f, fm, pen = s.get_many([out, mean_name, "contact.maxPenetration"])
                times.append(t_next)
                force.append(f)
                force_mean.append(fm)
                penetration = max(penetration, pen)
        steps = int(s.get("solver.steps"))
    others = free_frequencies(case, radius, length) if case.axis != "z" else []
    t = np.array(times)
    scale = mass * case.acceleration
    ratio = fit_amplitude(t, np.array(force), case.frequency, others) / scale
    # the step mean belongs to the middle of its step
    ratio_mean = fit_amplitude(t - 0.5 * dt, np.array(force_mean), case.frequency,
                               others) / scale
    return HarmonicResponse(case, ratio, ratio_mean, penetration, steps,
                            _time.perf_counter() - start)
