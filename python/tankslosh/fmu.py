"""The FMU wrapper: how to drive TankSlosh.fmu (through fmpy) along a motion of the library.

- :func:`locate_fmu` / :func:`default_fmu_path`: the FMU built by scripts/build_fmu.sh, or any
  path the user gives;
- :func:`input_table` builds the structured array that ``fmpy.simulate_fmu(input=...)`` takes,
  on a fixed time grid (:func:`time_grid`);
- :func:`run_scene` runs a scene with ``fmpy.simulate_fmu``;
- :class:`Slave` wraps ``fmpy.fmi2.FMU2Slave`` (variables by name) for masters that step the
  FMU themselves; :class:`SceneStepper`, :func:`drive` and :func:`run_scene_slave` step a scene
  through it on a fixed grid, several instances side by side if wanted (one extracted folder
  shared: :func:`extract`);
- :func:`guarded_run` steps a scene and reports a refused step or initialization as a status
  instead of raising (what stress tests and parameter sweeps need).

Every runner returns the same kind of result as fmpy: a structured numpy array with a ``time``
column and one column per recorded variable; :func:`to_dataframe` turns it into a pandas
DataFrame indexed by time.
"""

from __future__ import annotations

import math
import os
import shutil
import sys
import time as _time
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence

import numpy as np

from .motion import Scene
from .variables import (CENTROID_TANK, FORCE, INPUTS, MODEL_IDENTIFIER, MOMENT, OUTPUTS, POSE_INPUTS,
                        VELOCITY_INPUTS)

def parse_value(text: str):
    """A NAME=VALUE value from a command line: true/false, an integer, a float, else the string."""
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    for convert in (int, float):
        try:
            return convert(text)
        except ValueError:
            pass
    return text


def parse_params(items: Iterable[str]) -> Dict[str, Any]:
    """FMU parameters from repeated ``--param NAME=VALUE`` options; SystemExit on a malformed
    item."""
    out: Dict[str, Any] = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"--param {item!r}: expected NAME=VALUE")
        out[name.strip()] = parse_value(value)
    return out


def repository_root() -> Optional[str]:
    """The TankSlosh checkout this package runs from (an editable install), or the nearest
    one above the working directory; None outside a checkout."""
    for start in (os.path.dirname(os.path.abspath(__file__)), os.getcwd()):
        d = start
        while True:
            if os.path.isfile(os.path.join(d, "Cargo.toml")) and os.path.isdir(os.path.join(d, "modelDescription")):
                return d
            parent = os.path.dirname(d)
            if parent == d:
                break
            d = parent
    return None


#: The checkout's root (None when the package is installed outside one): where reports and
#: out/ are written by default.
REPO_ROOT = repository_root()


def default_fmu_path() -> str:
    """Where the FMU is looked for: $TANKSLOSH_FMU if set, else the file scripts/build_fmu.sh
    writes, ${CARGO_TARGET_DIR:-<checkout>/target}/fmu/TankSlosh.fmu (relative to the working
    directory outside a checkout). The file need not exist; :func:`locate_fmu` checks."""
    env = os.environ.get("TANKSLOSH_FMU")
    if env:
        return os.path.abspath(env)
    # cargo resolves a relative CARGO_TARGET_DIR against the directory it runs in, which for
    # scripts/build_fmu.sh is the repository root
    root = REPO_ROOT or os.getcwd()
    target = os.path.join(root, os.environ.get("CARGO_TARGET_DIR") or "target")
    return os.path.join(target, "fmu", MODEL_IDENTIFIER + ".fmu")


def locate_fmu(path: Optional[str] = None) -> str:
    """The FMU to use: ``path`` if given (a .fmu file or an extracted folder), else
    :func:`default_fmu_path`. Raises FileNotFoundError, saying how to build it, when missing."""
    found = os.path.abspath(path) if path else default_fmu_path()
    if not os.path.exists(found):
        raise FileNotFoundError(f"FMU not found: {found}: build it with `bash scripts/build_fmu.sh`, "
                                "set $TANKSLOSH_FMU or pass its path")
    return found


def extract(fmu_path: str) -> str:
    """The FMU unzipped into a fresh temporary folder (fmpy.extract); a folder is returned as
    is. Pass it as ``unzipdir`` to run several instances from one extraction."""
    import fmpy

    return fmu_path if os.path.isdir(fmu_path) else fmpy.extract(fmu_path)


# --------------------------------------------------------------------------------------------
# Input tables for fmpy.simulate_fmu
# --------------------------------------------------------------------------------------------

def time_grid(stop_time: float, dt: float, start_time: float = 0.0) -> np.ndarray:
    """start, start + dt, ..., stop: n + 1 points with n = round((stop − start)/dt), each time
    computed as start + i·dt (not accumulated), the last one exactly ``stop_time``.
    (fmpy computes its communication points the same way, so with a table step that divides
    the communication step the FMU sees exact values of the motion law.)"""
    n = int(round((stop_time - start_time) / dt))
    if n < 1 or abs(start_time + n * dt - stop_time) > 1e-9 * max(1.0, abs(stop_time)):
        raise ValueError(f"the span {start_time}..{stop_time} s is not a multiple of dt = {dt} s")
    t = start_time + dt * np.arange(n + 1)
    t[-1] = stop_time
    return t


def input_table(sc: Scene, dt: Optional[float] = None) -> np.ndarray:
    """The scene's inputs as the structured array ``fmpy.simulate_fmu(input=...)`` takes:
    a ``time`` column and the twelve input columns (poses and velocities, so that runs with
    ``motion.velocityInputs = true`` work too), sampled every ``dt`` (default: the scene's
    communication step). fmpy interpolates the table linearly between samples: use a ``dt``
    that divides the communication step so that the FMU sees exact samples."""
    dt = sc.step if dt is None else dt
    t = time_grid(sc.stop_time, dt)
    pose, vel, _ = sc.motion(t)
    table = np.zeros(t.size, dtype=[("time", np.float64)] + [(name, np.float64) for name in INPUTS])
    table["time"] = t
    for i, name in enumerate(POSE_INPUTS):
        table[name] = pose[i]
    for i, name in enumerate(VELOCITY_INPUTS):
        table[name] = vel[i]
    return table


# --------------------------------------------------------------------------------------------
# Progress bars
# --------------------------------------------------------------------------------------------

class Progress:
    """A tqdm bar over simulated time that appears only when a run takes longer than ``delay``
    seconds of wall time (and never when ``enabled`` is False)."""

    def __init__(self, total: float, desc: str = "", enabled: bool = True, delay: float = 2.0):
        self.bar = None
        self.last = 0.0
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=round(total, 6), desc=desc, unit="s", delay=delay, leave=False,
                            file=sys.stderr, bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} s simulated "
                                                        "[{elapsed}<{remaining}]")

    def update(self, t: float) -> None:
        if self.bar is not None and t > self.last:
            self.bar.update(round(t - self.last, 9))
            self.last = t

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# --------------------------------------------------------------------------------------------
# Runs through fmpy.simulate_fmu
# --------------------------------------------------------------------------------------------

def run_scene(fmu_path: str, sc: Scene, parameters: Optional[Mapping[str, Any]] = None,
              step: Optional[float] = None, output: Optional[Sequence[str]] = None,
              input_dt: Optional[float] = None, progress: bool = False, **simulate_kwargs) -> np.ndarray:
    """Runs a scene through ``fmpy.simulate_fmu`` with an input table.

    fmu_path:   the .fmu (or an extracted folder)
    parameters: start values by variable name (e.g. ``{"mesh.nx": 2, "motion.velocityInputs": True}``)
    step:       communication step = output interval [s] (default: the scene's)
    output:     variables to record (default: every output)
    input_dt:   sampling step of the input table (default: the communication step)
    progress:   show a progress bar when the run takes more than ~2 s
    simulate_kwargs: passed on to fmpy.simulate_fmu (e.g. ``fmu_state``, ``fmi_call_logger``)

    Returns fmpy's result: a structured array with ``time`` and the recorded variables.
    """
    import fmpy

    step = sc.step if step is None else step
    table = input_table(sc, input_dt if input_dt is not None else step)
    bar = Progress(sc.stop_time, desc=sc.name, enabled=progress)

    def step_finished(time, recorder):
        bar.update(time)
        return True

    try:
        return fmpy.simulate_fmu(
            fmu_path,
            start_time=0.0,
            stop_time=sc.stop_time,
            step_size=step,
            output_interval=step,
            input=table,
            start_values=dict(parameters or {}),
            output=list(output) if output is not None else None,
            step_finished=step_finished,
            **simulate_kwargs,
        )
    finally:
        bar.close()
        if simulate_kwargs.get("logger") is not None:
            # fmpy.simulate_fmu hands its logger to the process-wide proxy and leaves it there
            _restore_default_logger()


# --------------------------------------------------------------------------------------------
# Stepping the FMU yourself: fmpy.fmi2.FMU2Slave
# --------------------------------------------------------------------------------------------

#: Callback structs handed to fmpy's logger proxy: never freed, since the proxy's single slot
#: may still point to their logger (see :func:`_restore_default_logger`).
_LOGGERS_KEPT: list = []
#: The struct whose logger the proxy's slot holds after :func:`_restore_default_logger`.
_DEFAULT_LOGGER: list = []


def _restore_default_logger() -> None:
    """Points fmpy's logger proxy back at fmpy's own printLogMessage.

    fmpy formats an FMU's variadic log message in a native proxy that stores one Python logger
    for the whole process; ``addLoggerProxy`` of a custom logger replaces it for every instance,
    fmpy's default ones included, and a default instance that logs after the custom logger is
    gone calls freed memory. Registering a fresh struct with fmpy's printLogMessage restores
    the default slot."""
    from ctypes import byref

    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, printLogMessage
    from fmpy.logging import addLoggerProxy

    default = fmi2CallbackFunctions()
    default.logger = fmi2CallbackLoggerTYPE(printLogMessage)
    addLoggerProxy(byref(default))
    _DEFAULT_LOGGER[:] = [default]  # the slot's logger now; the one it replaced is unused


class Slave:
    """One instance of the FMU driven step by step through ``fmpy.fmi2.FMU2Slave``, with
    variables addressed by name. A context manager; ``close()`` terminates and frees it.

    >>> with Slave(fmu_path, instance_name="car1") as s:
    ...     s.setup(parameters={"mesh.nx": 2}, inputs={"tank.y": 0.0})
    ...     s.do_step(0.01)
    ...     fy = s.get("force.y")

    Several instances may share one extracted folder (``unzipdir``); the FMU's library is then
    loaded once in the process, which is what two-instance tests need.
    """

    def __init__(self, fmu_path: str, instance_name: str = MODEL_IDENTIFIER,
                 unzipdir: Optional[str] = None, debug_logging: bool = False,
                 fmi_call_logger: Optional[Callable[[str], None]] = None,
                 logger: Optional[Callable] = None):
        import fmpy
        from fmpy.fmi2 import FMU2Slave

        self._tempdir = None
        if unzipdir is None:
            unzipdir = self._tempdir = fmpy.extract(fmu_path)
        self.unzipdir = unzipdir
        self.model_description = fmpy.read_model_description(unzipdir)
        self.variables = {v.name: v for v in self.model_description.modelVariables}
        self.fmu = FMU2Slave(
            guid=self.model_description.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=self.model_description.coSimulation.modelIdentifier,
            instanceName=instance_name,
            fmiCallLogger=fmi_call_logger,
        )
        callbacks = None
        if logger is not None:
            from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, \
                fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
            from fmpy import calloc, free

            callbacks = fmi2CallbackFunctions()
            callbacks.logger = fmi2CallbackLoggerTYPE(logger)
            callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            from ctypes import byref
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(byref(callbacks))  # formats the variadic message, as fmpy does
            # fmpy's native proxy keeps ONE Python logger for the whole process, fmpy's own
            # default instances included: keep this one alive for as long as the process may
            # call it, and put fmpy's default back when this instance is freed
            _LOGGERS_KEPT.append(callbacks)
        self._custom_logger = logger is not None
        self.fmu.instantiate(callbacks=callbacks, loggingOn=debug_logging)
        self._instantiated = True
        self._initialized = False
        self.start_time = 0.0
        self.time = 0.0
        self._n = 0  # communication steps since start (for fixed-step grids)

    # -- values by name ----------------------------------------------------------------------

    def _variable(self, name: str):
        try:
            return self.variables[name]
        except KeyError:
            raise KeyError(f"the FMU has no variable {name!r}") from None

    def set(self, values: Mapping[str, Any]) -> None:
        """Sets variables by name (Real, Integer, Boolean or String, from the model description)."""
        groups: Dict[str, "tuple[list, list]"] = {}
        for name, value in values.items():
            v = self._variable(name)
            vrs, vals = groups.setdefault(v.type, ([], []))
            vrs.append(v.valueReference)
            vals.append(value)
        for typ, (vrs, vals) in groups.items():
            if typ == "Real":
                self.fmu.setReal(vrs, [float(x) for x in vals])
            elif typ in ("Integer", "Enumeration"):
                self.fmu.setInteger(vrs, [int(x) for x in vals])
            elif typ == "Boolean":
                self.fmu.setBoolean(vrs, [bool(x) for x in vals])
            elif typ == "String":
                self.fmu.setString(vrs, [str(x) for x in vals])
            else:
                raise TypeError(f"cannot set variables of type {typ}")

    def get_many(self, names: Sequence[str]) -> List[Any]:
        """Values of several variables by name, in the order given."""
        out: List[Any] = [None] * len(names)
        groups: Dict[str, "tuple[list, list]"] = {}
        for i, name in enumerate(names):
            v = self._variable(name)
            idx, vrs = groups.setdefault(v.type, ([], []))
            idx.append(i)
            vrs.append(v.valueReference)
        getters = {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger,
                   "Enumeration": self.fmu.getInteger, "Boolean": self.fmu.getBoolean,
                   "String": self.fmu.getString}
        for typ, (idx, vrs) in groups.items():
            for i, value in zip(idx, getters[typ](vrs)):
                out[i] = value
        return out

    def get(self, name: str) -> Any:
        """The value of one variable."""
        return self.get_many([name])[0]

    # -- the FMI life cycle ------------------------------------------------------------------

    def setup(self, parameters: Optional[Mapping[str, Any]] = None,
              inputs: Optional[Mapping[str, float]] = None, start_time: float = 0.0,
              stop_time: Optional[float] = None, tolerance: Optional[float] = None) -> None:
        """setupExperiment, the parameters, initialization mode with the initial inputs,
        exitInitializationMode: afterwards the outputs are those of ``start_time``."""
        self.fmu.setupExperiment(tolerance=tolerance, startTime=start_time, stopTime=stop_time)
        if parameters:
            self.set(parameters)
        self.fmu.enterInitializationMode()
        if inputs:
            self.set(inputs)
        self.fmu.exitInitializationMode()
        self._initialized = True
        self.start_time = self.time = float(start_time)
        self._n = 0

    def do_step(self, h: float) -> None:
        """One communication step of length h from the current time. Raises
        fmpy.fmi2.FMICallException (with ``.status``) when the FMU does not return fmi2OK or
        fmi2Warning."""
        self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.time += h

    def step_on_grid(self, step: float) -> float:
        """One step to the next point of the fixed grid start + n·step (times not accumulated,
        like fmpy); returns the new time."""
        t_next = self.start_time + (self._n + 1) * step
        self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=t_next - self.time)
        self._n += 1
        self.time = t_next
        return t_next

    def close(self) -> None:
        """Terminates (if initialized), frees the instance and its extracted folder."""
        if self._instantiated:
            try:
                if self._initialized:
                    self.fmu.terminate()
            finally:
                self.fmu.freeInstance()
                self._instantiated = False
                if self._custom_logger:
                    _restore_default_logger()
        if self._tempdir is not None:
            shutil.rmtree(self._tempdir, ignore_errors=True)
            self._tempdir = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def result_array(names: Sequence[str], rows: Iterable[Sequence[float]]) -> np.ndarray:
    """A structured array like fmpy's results: ``time`` then ``names``."""
    dtype = [("time", np.float64)] + [(n, np.float64) for n in names]
    return np.array([tuple(r) for r in rows], dtype=dtype)


class SceneStepper:
    """Steps one Slave through a scene, one communication step at a time: at each
    communication point it sets the scene's inputs (exact values of the motion law), then
    steps. Use it to interleave several instances (two-instance tests, coupled masters)."""

    def __init__(self, slave: Slave, sc: Scene, step: Optional[float] = None,
                 parameters: Optional[Mapping[str, Any]] = None,
                 output: Optional[Sequence[str]] = None, set_stop_time: bool = True):
        self.slave = slave
        self.scene = sc
        self.step = sc.step if step is None else step
        self.output = list(OUTPUTS if output is None else output)
        self.n_steps = int(round(sc.stop_time / self.step))
        if self.n_steps < 1 or abs(self.n_steps * self.step - sc.stop_time) > 1e-9 * max(1.0, sc.stop_time):
            raise ValueError(f"stop time {sc.stop_time} s is not a multiple of the step {self.step} s")
        slave.setup(parameters=parameters, inputs=sc.inputs_at(0.0), start_time=0.0,
                    stop_time=sc.stop_time if set_stop_time else None)
        self.n = 0
        self.rows = [[0.0] + [float(x) for x in slave.get_many(self.output)]]

    @property
    def done(self) -> bool:
        return self.n >= self.n_steps

    def advance(self) -> float:
        """Sets the inputs at the current communication point, does one step, records the
        outputs; returns the new time."""
        t = self.scene.stop_time if self.n + 1 == self.n_steps else (self.n + 1) * self.step
        self.slave.set(self.scene.inputs_at(self.slave.time))
        self.slave.fmu.doStep(currentCommunicationPoint=self.slave.time,
                              communicationStepSize=t - self.slave.time)
        self.slave.time = t
        self.n += 1
        self.rows.append([t] + [float(x) for x in self.slave.get_many(self.output)])
        return t

    def result(self) -> np.ndarray:
        return result_array(self.output, self.rows)


def drive(slave: Slave, sc: Scene, step: Optional[float] = None,
          parameters: Optional[Mapping[str, Any]] = None, output: Optional[Sequence[str]] = None,
          progress: bool = False) -> np.ndarray:
    """Runs a whole scene on one Slave (setup included) and returns the recorded outputs."""
    stepper = SceneStepper(slave, sc, step=step, parameters=parameters, output=output)
    with Progress(sc.stop_time, desc=sc.name, enabled=progress) as bar:
        while not stepper.done:
            bar.update(stepper.advance())
    return stepper.result()


def run_scene_slave(fmu_path: str, sc: Scene, parameters: Optional[Mapping[str, Any]] = None,
                    step: Optional[float] = None, output: Optional[Sequence[str]] = None,
                    progress: bool = False, unzipdir: Optional[str] = None,
                    instance_name: str = MODEL_IDENTIFIER) -> np.ndarray:
    """Like :func:`run_scene`, but stepping an FMU2Slave directly (inputs set from the motion
    law at every communication point, no table interpolation)."""
    with Slave(fmu_path, instance_name=instance_name, unzipdir=unzipdir) as slave:
        return drive(slave, sc, step=step, parameters=parameters, output=output, progress=progress)


# --------------------------------------------------------------------------------------------
# Results
# --------------------------------------------------------------------------------------------

def write_csv(path: str, result: np.ndarray, fmt: str = "%.17g") -> None:
    """Writes a result array as CSV: a header line of column names, then one row per sample
    (``%.17g`` round-trips every double exactly)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    names = result.dtype.names
    data = np.column_stack([result[n].astype(np.float64) for n in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt=fmt)


def read_csv(path: str) -> np.ndarray:
    """Reads a CSV written by :func:`write_csv` into a structured array."""
    with open(path) as f:
        names = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    out = np.zeros(data.shape[0], dtype=[(n, np.float64) for n in names])
    for i, n in enumerate(names):
        out[n] = data[:, i]
    return out


def summary(result: np.ndarray) -> Dict[str, float]:
    """Peak values of a scene run: centroid shifts relative to the initial centroid in the tank
    frame [m], peak |force| and |moment| components (world frame), and their peak dynamic part
    (relative to t = 0) where recorded."""
    out: Dict[str, float] = {}
    names = result.dtype.names
    for col in CENTROID_TANK:
        if col in names:
            out[f"max |Δ{col}|"] = float(np.max(np.abs(result[col] - result[col][0])))
    for col in FORCE + MOMENT:
        if col in names:
            out[f"max |{col}|"] = float(np.max(np.abs(result[col])))
            out[f"max |Δ{col}|"] = float(np.max(np.abs(result[col] - result[col][0])))
    if "liquid.volumeError" in names:
        out["max |liquid.volumeError|"] = float(np.max(np.abs(result["liquid.volumeError"])))
    if "liquid.minJacobian" in names:
        out["min liquid.minJacobian"] = float(np.min(result["liquid.minJacobian"]))
    if "liquid.mass" in names:
        out["liquid.mass"] = float(result["liquid.mass"][0])
    return out


def to_dataframe(result: np.ndarray):
    """A result array as a pandas DataFrame indexed by ``time``, one column per variable."""
    import pandas as pd

    frame = pd.DataFrame({name: np.asarray(result[name]) for name in result.dtype.names})
    return frame.set_index("time") if "time" in frame.columns else frame


# --------------------------------------------------------------------------------------------
# A guarded run: refusals are a status, not an exception
# --------------------------------------------------------------------------------------------

def guarded_run(fmu: str, sc: Scene, params: Mapping[str, Any], step: Optional[float] = None,
                record: Sequence[str] = OUTPUTS, progress: bool = True, record_every: int = 1,
                unzipdir: Optional[str] = None) -> Dict[str, Any]:
    """Steps the scene through an FMU2Slave (inputs from the motion law at every communication
    point, ``motion.velocityInputs = true`` unless given). Returns a dict with ``status``
    ('ok', 'init failed', 'discard', 'error', 'fatal', 'exception'), ``error`` (the reason when
    not ok), ``messages`` (the FMU's log of status Discard or worse), ``t_end`` (time reached),
    ``finite`` (every output finite), ``nonfinite_at``, ``result`` (the recorded outputs) and
    ``wall`` (wall time of the stepping [s]).

    ``unzipdir`` (or an extracted folder as ``fmu``) reuses one extraction."""
    from fmpy.fmi1 import FMICallException

    step = sc.step if step is None else step
    record = list(record)
    messages: List[str] = []

    def logger(env, instance, status, category, message):
        if status >= 2:
            messages.append(message.decode(errors="replace") if isinstance(message, bytes) else str(message))

    out: Dict[str, Any] = {"status": "ok", "error": "", "messages": messages, "t_end": 0.0, "finite": True,
                           "wall": 0.0, "result": None, "nonfinite_at": None}
    p = dict(params)
    p.setdefault("motion.velocityInputs", True)
    n_steps = int(round(sc.stop_time / step))
    rows = []
    folder = unzipdir or (fmu if os.path.isdir(fmu) else None)
    with Slave(fmu, unzipdir=folder, logger=logger) as slave:
        try:
            slave.setup(parameters=p, inputs=sc.inputs_at(0.0), start_time=0.0, stop_time=sc.stop_time)
        except FMICallException as exc:
            out["status"] = "init failed"
            out["error"] = (messages[-1] if messages else str(exc))
            return out
        rows.append([0.0] + [float(x) for x in slave.get_many(record)])
        start = _time.perf_counter()
        t = 0.0
        with Progress(sc.stop_time, desc=sc.name, enabled=progress, delay=5.0) as bar:
            for n in range(1, n_steps + 1):
                t_next = sc.stop_time if n == n_steps else n * step
                slave.set(sc.inputs_at(t))
                try:
                    slave.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
                except FMICallException as exc:
                    out["status"] = {2: "discard", 3: "error", 4: "fatal"}.get(exc.status, f"status {exc.status}")
                    out["error"] = messages[-1] if messages else str(exc)
                    break
                except Exception as exc:  # noqa: BLE001  (reported in the result, not raised)
                    out["status"] = "exception"
                    out["error"] = repr(exc)
                    break
                t = t_next
                vals = [float(x) for x in slave.get_many(record)]
                if not all(math.isfinite(v) for v in vals):
                    out["finite"] = False
                    out["nonfinite_at"] = t
                    rows.append([t] + vals)
                    break
                if n % record_every == 0 or n == n_steps:
                    rows.append([t] + vals)
                bar.update(t)
        out["wall"] = _time.perf_counter() - start
        out["t_end"] = t
    out["result"] = result_array(record, rows)
    return out
