"""What the report generators (scripts/benchmark.py, stress.py, accuracy.py, sweep_benchmark.py,
make_reference.py) share: the machine record, timed and guarded runs through fmpy, the split of
a run's wall time over fmpy's FMI calls, and the sectioned docs/performance.md.

- :func:`machine_info` records what the numbers depend on (CPU model and flags from
  /proc/cpuinfo, cores, load average, date, git commit, command line);
- :func:`measuring` wraps ``fmpy.simulate_fmu`` so that every call made by
  ``run_scene`` or ``sloshing.*`` is timed (wall time of the simulate call only), the
  FMU's log messages of status Discard or worse are kept, and a run whose time stops
  advancing (fmpy retries a discarded step forever, since the FMU does not ask to terminate)
  is stopped and reported instead of hanging;
- :func:`write_section` replaces one ``## `` section of a generated markdown file and keeps
  the others, so that the benchmark and the stress script can each regenerate their own part
  of docs/performance.md.
"""

from __future__ import annotations

import contextlib
import datetime
import math
import os
import platform
import re
import shlex
import subprocess
import sys
import time
from typing import Any, Dict, List, Optional

import numpy as np

from . import motion
from .fmu import REPO_ROOT, input_table, run_scene
from .variables import CENTROID_TANK, FORCE

#: The checkout the reports are written into (the working directory outside one).
ROOT = REPO_ROOT or os.getcwd()


# ------------------------------------------------------------------------------------------
# The machine
# ------------------------------------------------------------------------------------------

def loadavg() -> str:
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "n/a"


def cpu_info() -> Dict[str, Any]:
    """CPU model, logical cores, clock [GHz] and the SIMD flags that matter for the peak."""
    model, mhz, flags = platform.processor() or "unknown", None, set()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, _, value = line.partition(":")
                key = key.strip()
                if key == "model name" and model in ("unknown", "", platform.processor()):
                    model = value.strip()
                elif key == "cpu MHz" and mhz is None:
                    mhz = float(value)
                elif key == "flags" and not flags:
                    flags = set(value.split())
    except OSError:
        pass
    simd = [f for f in ("sse2", "avx", "avx2", "fma", "avx512f") if f in flags]
    return {"model": model, "cores": os.cpu_count() or 1, "ghz": (mhz or 0.0) / 1000.0, "simd": simd}


def peak_flops(info: Dict[str, Any]) -> Dict[str, float]:
    """Peak double-precision flop rates [GFLOP/s] per core and for the machine.

    Assumption (stated in the report): two vector FMA pipes per core (Intel since Haswell;
    Sapphire-Rapids-class Xeons have two 512-bit FMA units), so the peak per cycle is
    2 pipes × (vector width in doubles) × 2 flops (an FMA) — 32 with AVX-512, 16 with AVX2+FMA.
    The crate is built for the x86-64 baseline (no target-cpu in Cargo.toml or
    .cargo/config), so its code can use SSE2 only: 2 pipes × 2 doubles, separate multiply and
    add (no FMA) = 4 flops/cycle — the attainable peak for this build."""
    ghz = info["ghz"]
    if "avx512f" in info["simd"]:
        per_cycle, isa = 32, "AVX-512 + FMA (2 × 8 doubles × 2)"
    elif "avx2" in info["simd"] and "fma" in info["simd"]:
        per_cycle, isa = 16, "AVX2 + FMA (2 × 4 doubles × 2)"
    else:
        per_cycle, isa = 4, "SSE2 (2 × 2 doubles, no FMA)"
    return {"per_cycle": per_cycle, "isa": isa, "core": ghz * per_cycle, "machine": ghz * per_cycle * info["cores"],
            "sse2_core": ghz * 4}


def git_commit() -> str:
    try:
        rev = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=ROOT, capture_output=True,
                             text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True).stdout.strip()
        return rev + (" (+ uncommitted changes)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def machine_info() -> Dict[str, Any]:
    info = cpu_info()
    return {
        "cpu": info,
        "load_start": loadavg(),
        "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
        "commit": git_commit(),
        "command": " ".join(shlex.quote(a) for a in [os.path.relpath(sys.argv[0], ROOT)] + sys.argv[1:]),
        "python": platform.python_version(),
        "uname": " ".join(platform.uname()),
    }


def machine_lines(m: Dict[str, Any]) -> List[str]:
    c = m["cpu"]
    return [
        f"- machine: {c['model']}, {c['cores']} logical cores at {c['ghz']:.2f} GHz "
        f"(SIMD: {', '.join(c['simd']) or 'n/a'}), Python {m['python']}",
        f"- load average (1, 5, 15 min) at start: {m['load_start']}; at end: {m.get('load_end', loadavg())}",
        f"- date: {m['date']}; git commit: {m['commit']}",
        f"- command: `{m['command']}`",
    ]


# ------------------------------------------------------------------------------------------
# Timed, guarded runs through fmpy.simulate_fmu
# ------------------------------------------------------------------------------------------

class RunLog:
    """What the wrapped simulate calls of one measurement did."""

    def __init__(self):
        self.wall = 0.0  # total wall time of the simulate calls [s]
        self.calls = 0
        self.messages: List[str] = []  # FMU log messages of status >= Discard
        self.stalled = False  # a step was discarded (time stopped advancing)
        self.last_time = 0.0


_original_simulate = None
_current: Optional[RunLog] = None


def _install():
    global _original_simulate
    import fmpy

    if _original_simulate is not None:
        return
    _original_simulate = fmpy.simulate_fmu

    def simulate(*args, **kwargs):
        log = _current
        if log is None:
            return _original_simulate(*args, **kwargs)
        user_cb = kwargs.pop("step_finished", None)
        state = {"t": None, "same": 0}

        def step_finished(t, recorder):
            log.last_time = t
            if state["t"] is not None and t <= state["t"]:
                state["same"] += 1
                if state["same"] >= 2:  # fmpy would retry the discarded step forever
                    log.stalled = True
                    return False
            else:
                state["same"] = 0
            state["t"] = t
            return True if user_cb is None else user_cb(t, recorder)

        def logger(env, instance, status, category, message):
            if status >= 2:
                text = message.decode(errors="replace") if isinstance(message, bytes) else str(message)
                log.messages.append(text)

        kwargs.setdefault("logger", logger)
        start = time.perf_counter()
        try:
            return _original_simulate(*args, step_finished=step_finished, **kwargs)
        finally:
            log.wall += time.perf_counter() - start
            log.calls += 1

    fmpy.simulate_fmu = simulate


@contextlib.contextmanager
def measuring():
    """Within the block, every fmpy.simulate_fmu call is timed and guarded into the RunLog."""
    global _current
    _install()
    log = RunLog()
    previous, _current = _current, log
    try:
        yield log
    finally:
        _current = previous


def finite_result(res) -> bool:
    """True when every recorded column of a result array is finite."""
    return all(np.all(np.isfinite(res[n])) for n in res.dtype.names)


# ------------------------------------------------------------------------------------------
# Sectioned markdown
# ------------------------------------------------------------------------------------------

def kept_sections(path: str, prefixes: "tuple[str, ...]") -> List[tuple]:
    """The ``## `` sections of the file at ``path`` (if it exists) whose titles start with one
    of ``prefixes``: what a report generator that rewrites the file keeps of the sections
    other scripts write."""
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return [s for s in split_sections(f.read())[1] if s[0].startswith(prefixes)]


def driver_command(nice: bool = False) -> List[str]:
    """The compiled FMU driver's command line (driver, library, GUID), built by
    scripts/build_driver.sh (which builds the FMU first)."""
    args = ["bash", os.path.join(ROOT, "scripts", "build_driver.sh")]
    out = subprocess.run((["nice"] if nice else []) + args, cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout
    return out.strip().splitlines()[-1].split()


#: The scenes whose steps-only and fixed costs scripts/benchmark.py reports, each run with
#: :data:`SCENE_PARAMETERS`: the paper's two and the 60 s mixed scene (motion.mixed_scene).
BENCH_SCENES = ("lateral", "longitudinal", "mixed")
#: The start values of every benchmark scene run (the velocity inputs used, as run_scene's
#: callers in the reports do).
SCENE_PARAMETERS = {"motion.velocityInputs": True}


def bench_scene(name: str) -> motion.Scene:
    """A scene of :data:`BENCH_SCENES` (or any of motion.SCENES / motion.FACTORIES) by name."""
    return motion.scene(name) if name in motion.SCENES else motion.make(name)


def write_table(path: str, sc: motion.Scene, fmu: str, parameters: Optional[Dict[str, Any]] = None) -> str:
    """Writes the scene as the input table of the compiled driver (benches/fmu_driver.c
    --table, examples/timing.rs --table): the start values with their value references and
    types from the FMU's model description, the input columns of :func:`tankslosh.fmu.input_table`
    (poses and velocities) and one row per communication point, every number as ``%.17g``
    (exact), so that the driver runs what ``run_scene`` hands fmpy. Returns ``path``."""
    import fmpy

    variables = {v.name: v for v in fmpy.read_model_description(fmu).modelVariables}
    table = input_table(sc)
    kinds = {"Real": "r", "Integer": "i", "Enumeration": "i", "Boolean": "b"}
    lines = [f"# {sc.title} (tankslosh.perf.write_table)"]
    for name, value in (parameters or {}).items():
        v = variables[name]
        lines.append(f"param {name} {v.valueReference} {kinds[v.type]} {float(value):.17g}")
    columns = [n for n in table.dtype.names if n != "time"]
    lines.append("inputs " + " ".join(f"{n}={variables[n].valueReference}" for n in columns))
    data = np.column_stack([table[n] for n in table.dtype.names])
    lines += [" ".join(f"{x:.17g}" for x in row) for row in data]
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return path


def run_json(cmd: List[str], env: Optional[Dict[str, str]] = None) -> Dict[str, Any]:
    """Runs a command whose last line of output is one JSON object, and returns that object."""
    import json

    out = subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True,
                         env=dict(os.environ, **(env or {}))).stdout
    return json.loads(out.strip().splitlines()[-1])


def split_sections(text: str) -> "tuple[str, List[tuple]]":
    """(preamble, [(title, body), ...]) for the ``## `` sections of a markdown text."""
    parts = re.split(r"(?m)^## ", text)
    pre, sections = parts[0], []
    for p in parts[1:]:
        title, _, body = p.partition("\n")
        sections.append((title.strip(), body))
    return pre, sections


def write_section(path: str, title: str, body: str, preamble: Optional[str] = None, keep_others: bool = True) -> None:
    """Replaces (or appends) the section ``## title`` of ``path``; with ``preamble`` the text
    before the first section is replaced too. Other sections are kept when ``keep_others``."""
    old = ""
    if os.path.exists(path):
        with open(path) as f:
            old = f.read()
    pre, sections = split_sections(old)
    if preamble is not None:
        pre = preamble
    if not keep_others:
        sections = []
    out, done = [], False
    for t, b in sections:
        if t == title:
            out.append((title, body))
            done = True
        else:
            out.append((t, b))
    if not done:
        out.append((title, body))
    text = pre.rstrip() + "\n\n" + "".join(f"## {t}\n{b.rstrip()}\n\n" for t, b in out)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        f.write(text.rstrip() + "\n")


def md_table(header: List[str], rows: List[List[Any]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(str(x) for x in r) + " |")
    return "\n".join(lines)


def fmt_g(x: Optional[float], digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:.{digits}g}"


# ------------------------------------------------------------------------------------------
# Where the wall time of a run through fmpy goes
# ------------------------------------------------------------------------------------------

#: Every FMI call of fmpy.fmi2.FMU2Slave that :func:`fmpy_split` times.
FMI_CALLS = ("instantiate", "setupExperiment", "enterInitializationMode", "exitInitializationMode", "doStep",
             "getReal", "getInteger", "getBoolean", "setReal", "setInteger", "setBoolean", "terminate", "freeInstance")
#: The project's real-time-factor target (wall time / simulated time) of the default lateral run.
TARGET_RTF = 0.01
#: The outputs recorded by the timed scene runs.
SCENE_OUT = CENTROID_TANK + FORCE


def fmpy_split(fmu: str, repeats: int, sc: Optional[motion.Scene] = None, min_runs: int = 9) -> Dict[str, Any]:
    """Runs a scene (default: the paper's lateral one) through fmpy.simulate_fmu with
    :data:`SCENE_PARAMETERS` and every FMI call of fmpy.fmi2.FMU2Slave timed, at least
    ``min_runs`` times; returns the parts of a run [s]: ``total``, one entry per call kind,
    and ``fmpy`` (the total minus all FMI calls: fmpy's own Python work), of the fastest of
    the runs; ``median_total`` is the median of their totals, ``last`` the last recorded row."""
    import statistics

    import fmpy.fmi2 as fmi2

    sums: Dict[str, float] = {}
    originals = {name: getattr(fmi2.FMU2Slave, name) for name in FMI_CALLS if hasattr(fmi2.FMU2Slave, name)}

    def timed(name, fn):
        def call(self, *args, **kwargs):
            start = time.perf_counter()
            try:
                return fn(self, *args, **kwargs)
            finally:
                sums[name] = sums.get(name, 0.0) + time.perf_counter() - start
        return call

    runs = []
    sc = sc or motion.scene("lateral")
    try:
        for name, fn in originals.items():
            setattr(fmi2.FMU2Slave, name, timed(name, fn))
        for _ in range(max(repeats, min_runs)):
            sums.clear()
            start = time.perf_counter()
            res = run_scene(fmu, sc, parameters=SCENE_PARAMETERS, output=SCENE_OUT)
            total = time.perf_counter() - start
            runs.append({"total": total, **sums})
    finally:
        for name, fn in originals.items():
            setattr(fmi2.FMU2Slave, name, fn)
    # the fastest run: the one the host disturbed least (bursts of noise on a shared machine
    # slow every part of a run alike); its fixed costs are a lower bound of every run's
    best = dict(min(runs, key=lambda r: r["total"]))
    best["fmpy"] = best["total"] - sum(v for k, v in best.items() if k != "total")
    best["repeats"] = len(runs)
    best["median_total"] = statistics.median(r["total"] for r in runs)
    best["simulated"] = sc.stop_time
    best["steps"] = int(round(sc.stop_time / sc.step))
    best["force_y"] = float(res["force.y"][-1])
    return best


def fmpy_split_lines(f: Dict[str, Any]) -> List[str]:
    """The report's paragraph and table on where the wall time of the run through fmpy goes."""
    sim, total = f["simulated"], f["total"]
    reads = sum(f.get(k, 0.0) for k in ("getReal", "getInteger", "getBoolean"))
    writes = sum(f.get(k, 0.0) for k in ("setReal", "setInteger", "setBoolean"))
    init = sum(f.get(k, 0.0) for k in ("instantiate", "setupExperiment", "enterInitializationMode",
                                        "exitInitializationMode"))
    steps, fmpy_own = f.get("doStep", 0.0), f["fmpy"]
    rest = total - steps - reads - writes - init - fmpy_own
    rows = [["fmpy's own work (model description, input interpolation and writes — fmpy calls fmi2SetReal "
             "through ctypes directly —, recording)", fmpy_own],
            ["instantiate, start values, initialization (fmi2ExitInitializationMode: the hydrostatic static solve)",
             init + writes],
            [f"{f['steps']} × fmi2DoStep", steps],
            ["output reads (fmi2GetReal/GetInteger/GetBoolean)", reads],
            ["terminate, free", max(rest, 0.0)]]
    fixed = fmpy_own + init + reads + writes + max(rest, 0.0)
    budget = TARGET_RTF * sim
    out = ["### Where the wall time of this run goes", "",
           f"The default lateral run through `fmpy.simulate_fmu` with every FMI call timed (fmpy's `FMU2Slave` "
           f"methods wrapped; the fastest of {f['repeats']} runs, total {total:.3f} s, median {f['median_total']:.3f} s: "
           f"the run the shared host disturbed least, so its fixed costs are a lower bound):", "",
           md_table(["part", "time [s]", "share", "RTF of the part"],
                       [[k, f"{v:.4f}", f"{100 * v / total:.1f} %", f"{v / sim:.4f}"] for k, v in rows]), "",
           f"Everything but the steps — fmpy's own work, the initialization and the calls that move inputs and "
           f"outputs — takes {fixed:.3f} s, i.e. RTF {fixed / sim:.4f} on this {sim:g} s scene, against the "
           f"{budget:.3f} s that RTF {TARGET_RTF} allows in total"
           + (f": {100 * fixed / budget:.0f} % of the budget is spent before the liquid is stepped at all, "
              f"and {1e3 * max(budget - fixed, 0.0) / f['steps']:.3f} ms per step would remain for "
              f"{f['steps']} steps (they take {1e3 * steps / f['steps']:.3f} ms)." if fixed < budget else
              f": with steps of zero cost this scene would still run at RTF {fixed / sim:.4f}, above the target.")
           + f" The steps alone run at RTF {steps / sim:.4f}: the cost of each further simulated second, "
           f"which a long run approaches.", ""]
    return out
