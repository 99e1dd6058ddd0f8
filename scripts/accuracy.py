#!/usr/bin/env python3
"""The accuracy study: regenerates docs/accuracy.md and
docs/accuracy.png from runs through TankSlosh.fmu (fmpy), with the estimators and reference
values of tankslosh/sloshing.py (the same ones tests/test_accuracy.py uses).

What it runs (every number in the report comes from this run):

1. mesh convergence, for each mesh: the first transverse sloshing frequency at h/D = 0.3, 0.5,
   0.7, the first longitudinal one (half full), both sloshing-mass fractions, the damping
   ratio of the first transverse mode, the quasi-static lateral shift at 0.1 g (half full and
   h/D = 0.3), the quasi-static longitudinal shift at 0.04 g, the change of both frequencies
   under a ten times stiffer penalty (liquid.bulkModulus 1e7), pass/fail against the issue's
   targets and the wall time of every run;
2. the (J − 1) rules (solver.volumetricRule 1/2/3) and the quadrature (solver.quadrature 3/4)
   on two meshes: transverse frequency at k and 10 k (a failure at initialization is a result);
3. the sources of the numerical damping of the first transverse mode (bulk viscosity,
   Hunt–Crossley contact damping, the integrator's ρ∞ and step) on the default mesh;
4. the paper's two scenes (tankslosh.motion) at each mesh: peak centroid shift and peak forces.

Usage:
    .venv/bin/python scripts/accuracy.py [--fmu PATH] [--quick] [--jobs N]
                                         [--meshes 1x1x1,1x3x2,...] [--from-json FILE]

--quick runs three meshes (1x1x1, 1x2x2, 1x3x2) and skips nothing else; --jobs runs that many
FMU runs side by side (separate processes; the FMU is single-threaded; wall times are then
those of concurrent runs); --from-json rewrites the report from a previous run's raw results
(out/accuracy.json) without running anything.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import contextlib
import io
import multiprocessing
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import time
import traceback

import numpy as np

import tankslosh as scenes
from tankslosh import motion, perf, sloshing

ROOT = perf.ROOT

# ------------------------------------------------------------------------------------------
# The study
# ------------------------------------------------------------------------------------------

#: Meshes of the full study, by element count. 1×3×3 and 1×4×4 are listed although (with the
#: defaults) the FMU finds no hydrostatic equilibrium on them: the report says so.
FULL_MESHES = [(1, 1, 1), (1, 1, 2), (1, 2, 2), (1, 2, 3), (1, 3, 2), (1, 3, 3), (2, 3, 2), (2, 4, 2), (1, 4, 4),
               (2, 3, 3), (3, 3, 2)]
QUICK_MESHES = [(1, 1, 1), (1, 2, 2), (1, 3, 2)]
DEFAULT_MESH = (1, 3, 2)  # SimulationConfig::default() in src/config.rs
STIFF = {"liquid.bulkModulus": 1.0e7}  # ten times the default penalty (1e6 Pa)
FILLS = (0.3, 0.5, 0.7)
QS_FILLS = (0.5, 0.3)
LATERAL_ACCEL = 0.1 * sloshing.G
LONGITUDINAL_ACCEL = 0.04 * sloshing.G
RULE_MESHES = [(1, 1, 1), (1, 2, 2), (1, 3, 2)]
RULES = {1: "(J − 1) at every quadrature point", 2: "at the 2×2×2 Gauss points (reduced)",
         3: "once per element (mean dilatation)"}
QUADRATURES = (3, 4)
#: Damping study on the default mesh, half full: (parameter, values, the default value).
DAMPING_STUDY = [
    ("liquid.bulkViscosity", (0.0, 1.0e4, 1.0e5), 1.0e4),
    ("contact.huntCrossley", (0.0, 5.0), 0.0),
    ("solver.rhoInfinity", (0.6, 0.8, 1.0), 0.8),
    ("solver.maxStep", (0.005, 0.01, 0.02), 0.01),
    ("liquid.viscosity", (0.0, 9.3e-4), 9.3e-4),
    ("liquid.shearStabilization", (0.0, 10.0, 100.0), 10.0),
]
#: Further damping runs (default mesh, half full): label -> (parameters, free_sloshing arguments).
DAMPING_EXTRA = {
    "every dissipative term off (μ = 0, bulk viscosity 0, ρ∞ = 1)": (
        {"liquid.viscosity": 0.0, "liquid.bulkViscosity": 0.0, "solver.rhoInfinity": 1.0}, {}),
    "defaults, fitted over 10 periods instead of 5": ({}, {"periods": 10.0}),
    "defaults, 1 cm pulse instead of 2 cm": ({}, {"distance": 0.01}),
    "defaults, 4 cm pulse": ({}, {"distance": 0.04}),
}
#: The issue's targets.
TOL_FREQUENCY = 0.02
TOL_MASS = 0.10
TOL_LATERAL = 0.03
TOL_LATERAL_Z = 0.10
TOL_LONGITUDINAL = 0.05
TOL_LOCKING = 0.01
TOL_DAMPING = 0.02


def mesh_name(mesh) -> str:
    return "×".join(str(n) for n in mesh)


def mesh_params(mesh) -> dict:
    return {"mesh.nx": mesh[0], "mesh.ny": mesh[1], "mesh.nz": mesh[2]}


def fill_params(h_over_d) -> dict:
    return {"fill.height": h_over_d * 2 * sloshing.R}


def task(key, kind, mesh, extra=None, **args):
    """One FMU run: key (unique, a tuple turned into a string), kind and its arguments."""
    return {"key": key, "kind": kind, "mesh": list(mesh), "extra": dict(extra or {}), "args": args}


def plan(meshes, rule_meshes=RULE_MESHES):
    """Every run of the study, cheapest-to-merge: duplicates (same kind, mesh, parameters)
    are run once."""
    tasks = []
    for m in meshes:
        n = mesh_name(m)
        for f in FILLS:
            tasks.append(task(f"T {n} {f}", "T", m, h_over_d=f))
        tasks.append(task(f"T {n} 0.5 stiff", "T", m, STIFF, h_over_d=0.5))
        tasks.append(task(f"L {n}", "L", m))
        tasks.append(task(f"L {n} stiff", "L", m, STIFF))
        for f in QS_FILLS:
            tasks.append(task(f"QSy {n} {f}", "QSy", m, h_over_d=f))
        tasks.append(task(f"QSx {n}", "QSx", m))
        for s in scenes.PAPER_SCENES:
            tasks.append(task(f"scene {n} {s}", "scene", m, scene=s))
    for m in rule_meshes:
        n = mesh_name(m)
        for rule in RULES:
            for q in QUADRATURES:
                for stiff in (False, True):
                    extra = {"solver.volumetricRule": rule, "solver.quadrature": q, **(STIFF if stiff else {})}
                    tasks.append(task(f"rule {n} {rule} {q}" + (" stiff" if stiff else ""), "T", m, extra,
                                      h_over_d=0.5))
    for name, values, _ in DAMPING_STUDY:
        for v in values:
            tasks.append(task(f"damp {name} {v:g}", "T", DEFAULT_MESH, {name: v}, h_over_d=0.5))
    for label, (extra, kw) in DAMPING_EXTRA.items():
        tasks.append(task(f"damp extra {label}", "T", DEFAULT_MESH, extra, h_over_d=0.5, **kw))
    return tasks


def canonical(t):
    """The run's identity: kind, mesh, non-default parameters, arguments."""
    defaults = {"solver.volumetricRule": 1, "solver.quadrature": 4, "liquid.bulkViscosity": 1.0e4,
                "contact.huntCrossley": 0.0, "solver.rhoInfinity": 0.8, "solver.maxStep": 0.01,
                "liquid.viscosity": 9.3e-4, "liquid.shearStabilization": 10.0}
    extra = {k: v for k, v in t["extra"].items() if defaults.get(k) != v}
    return json.dumps([t["kind"], t["mesh"], sorted(extra.items()), sorted(t["args"].items())])


def expected_cost(t):
    """Simulated seconds × elements (for ordering the runs, longest first)."""
    n = t["mesh"][0] * t["mesh"][1] * t["mesh"][2]
    sim = {"T": 11.0, "L": 33.0, "QSy": 10.0, "QSx": 37.0, "scene": 12.0}[t["kind"]]
    if t["kind"] == "scene":
        sim = 4.0 if t["args"]["scene"] == "lateral" else 20.0
    return sim * (n + 2)


# ------------------------------------------------------------------------------------------
# One run (in a worker process)
# ------------------------------------------------------------------------------------------

def fmu_messages(text):
    """The FMU's log lines (fmpy's default logger prints them as "[ERROR] ...")."""
    return [line.strip() for line in text.splitlines()
            if line.startswith(("[ERROR]", "[FATAL]", "[WARNING]", "[DISCARD]"))]


def run_task(fmu_path, t, progress=False):
    mesh = tuple(t["mesh"])
    params = {**mesh_params(mesh), **t["extra"]}
    kind, args = t["kind"], t["args"]
    out = {"key": t["key"], "kind": kind, "mesh": t["mesh"], "extra": t["extra"], "args": args, "ok": False}
    t0 = time.perf_counter()
    log = io.StringIO()
    try:
        with contextlib.redirect_stdout(log):
            _run(fmu_path, kind, args, params, progress, out)
        out["ok"] = True
    except Exception as e:  # noqa: BLE001 - failures (e.g. at initialization) are results
        out["error"] = f"{type(e).__name__}: {e}"
        out["traceback"] = traceback.format_exc(limit=3)
    out["messages"] = fmu_messages(log.getvalue())
    out["wall"] = time.perf_counter() - t0
    return out


def _run(fmu_path, kind, args, params, progress, out):
    if kind == "T":
        f = args["h_over_d"]
        p = {**params, **fill_params(f)}
        run = sloshing.free_sloshing(fmu_path, "y", p, sloshing.transverse_frequency(f), progress=progress)
        out.update(values=free_values(run, "y"))
    elif kind == "L":
        run = sloshing.free_sloshing(fmu_path, "x", params, sloshing.LONGITUDINAL_FREQUENCY_HALF, periods=4,
                                     progress=progress)
        out.update(values=free_values(run, "x"))
    elif kind == "QSy":
        f = args["h_over_d"]
        p = {**params, **fill_params(f)}
        run = sloshing.quasi_static(fmu_path, "y", LATERAL_ACCEL, p, 1 / sloshing.transverse_frequency(f),
                                    progress=progress)
        out.update(values={"shift": [float(v) for v in run.shift]})
    elif kind == "QSx":
        run = sloshing.quasi_static(fmu_path, "x", LONGITUDINAL_ACCEL, params,
                                    1 / sloshing.LONGITUDINAL_FREQUENCY_HALF, progress=progress)
        out.update(values={"shift": [float(v) for v in run.shift]})
    elif kind == "scene":
        sc = scenes.scene(args["scene"])
        p = {**params, "motion.velocityInputs": True}
        res = scenes.run_scene(fmu_path, sc, parameters=p, progress=progress,
                               output=scenes.CENTROID_TANK + scenes.FORCE + ["liquid.volumeError"])
        out.update(values=scenes.summary(res))
    elif kind == "init":
        sc = motion.displacement_step("tank.y", 0.0, 0.5, 0.02)
        scenes.run_scene(fmu_path, sc, parameters=params, output=["centroidTank.y"])
        out.update(values={})
    else:
        raise ValueError(kind)


def free_values(run, axis):
    res = run.result
    fit = run.fit
    t = np.asarray(res["time"], dtype=float)
    y = np.asarray(res[f"centroidTank.{axis}"], dtype=float)
    return {"frequency": run.frequency, "zeta": run.damping_ratio, "mass": run.sloshing_mass_fraction,
            "rms": fit.rms_residual, "amplitude": fit.amplitude, "omega": fit.omega, "phase": fit.phase,
            "t0": fit.t0, "t": t[::2].tolist(), "y": y[::2].tolist()}


def _worker(fmu_path, t):
    return run_task(fmu_path, t, progress=False)


def run_pool(fmu_path, tasks, jobs, desc):
    """Runs the tasks, ``jobs`` at a time, each in a fresh process (a crash of one run, or
    state the FMU or fmpy keep per process, cannot touch another run). Returns key -> result."""
    from tqdm import tqdm

    raw = {}
    bar = tqdm(total=len(tasks), desc=desc, unit="run", file=sys.stderr)
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=max(1, jobs), mp_context=ctx, max_tasks_per_child=1) as pool:
        futures = {pool.submit(_worker, fmu_path, t): t for t in tasks}
        for fut in cf.as_completed(futures):
            t = futures[fut]
            try:
                r = fut.result()
            except Exception as e:  # noqa: BLE001 - a crashed worker (segfault) is a result too
                r = {"key": t["key"], "ok": False, "error": f"the worker process died: {e!r}", "wall": float("nan"),
                     "messages": [], **{k: t[k] for k in ("kind", "mesh", "extra", "args")}}
            raw[t["key"]] = r
            bar.set_postfix_str(f"{t['key']}: {'ok' if r['ok'] else 'FAILED'} {r['wall']:.0f} s")
            bar.update(1)
    bar.close()
    return raw


# ------------------------------------------------------------------------------------------
# Evaluation
# ------------------------------------------------------------------------------------------

def rel(value, ref):
    return value / ref - 1.0


def fmt_pct(x, digits=2):
    return "—" if x is None or not math.isfinite(x) else f"{100 * x:+.{digits}f} %"


def mark(ok):
    return "✔" if ok else "✘"


class Study:
    def __init__(self, raw):
        self.raw = raw  # key -> result
        self.meta = raw.get("_meta", {})

    def get(self, key):
        r = self.raw.get(key)
        return r if (r is not None and r.get("ok")) else None

    def wall(self, key):
        r = self.raw.get(key)
        return r["wall"] if r else float("nan")

    def mesh_row(self, m):
        n = mesh_name(m)
        row = {"mesh": n, "elements": m[0] * m[1] * m[2], "checks": {}, "walls": {}}
        for f in FILLS:
            r = self.get(f"T {n} {f}")
            ref = sloshing.transverse_frequency(f)
            row[f"fT{f}"] = r["values"]["frequency"] if r else float("nan")
            row[f"eT{f}"] = rel(row[f"fT{f}"], ref)
            row[f"rmsT{f}"] = r["values"]["rms"] if r else float("nan")
            row["checks"][f"fT{f}"] = bool(r) and abs(row[f"eT{f}"]) < TOL_FREQUENCY and row[f"rmsT{f}"] < 0.1
            row["walls"][f"T {f}"] = self.wall(f"T {n} {f}")
        r = self.get(f"T {n} 0.5")
        row["massT"] = r["values"]["mass"] if r else float("nan")
        row["emassT"] = rel(row["massT"], sloshing.TRANSVERSE_SLOSHING_MASS_HALF)
        row["zeta"] = r["values"]["zeta"] if r else float("nan")
        row["checks"]["massT"] = abs(row["emassT"]) < TOL_MASS
        row["checks"]["zeta"] = -0.002 < row["zeta"] < TOL_DAMPING
        rl = self.get(f"L {n}")
        row["fL"] = rl["values"]["frequency"] if rl else float("nan")
        row["eL"] = rel(row["fL"], sloshing.LONGITUDINAL_FREQUENCY_HALF)
        row["checks"]["fL"] = abs(row["eL"]) < TOL_FREQUENCY
        row["massL"] = rl["values"]["mass"] if rl else float("nan")
        row["emassL"] = rel(row["massL"], sloshing.LONGITUDINAL_SLOSHING_MASS_HALF)
        row["checks"]["massL"] = abs(row["emassL"]) < TOL_MASS
        row["walls"]["L"] = self.wall(f"L {n}")
        rs = self.get(f"T {n} 0.5 stiff")
        row["stiffT"] = rel(rs["values"]["frequency"], row["fT0.5"]) if rs else float("nan")
        row["checks"]["stiffT"] = abs(row["stiffT"]) < TOL_LOCKING
        row["walls"]["T stiff"] = self.wall(f"T {n} 0.5 stiff")
        rls = self.get(f"L {n} stiff")
        row["stiffL"] = rel(rls["values"]["frequency"], row["fL"]) if rls else float("nan")
        row["checks"]["stiffL"] = abs(row["stiffL"]) < TOL_LOCKING
        row["walls"]["L stiff"] = self.wall(f"L {n} stiff")
        for f in QS_FILLS:
            r = self.get(f"QSy {n} {f}")
            dy, dz = sloshing.lateral_shift(f * 2 * sloshing.R, LATERAL_ACCEL)
            sy = r["values"]["shift"][1] if r else float("nan")
            sz = r["values"]["shift"][2] if r else float("nan")
            row[f"dy{f}"], row[f"dz{f}"] = sy, sz
            row[f"edy{f}"], row[f"edz{f}"] = rel(sy, dy), rel(sz, dz)
            row["checks"][f"dy{f}"] = abs(row[f"edy{f}"]) < TOL_LATERAL
            row["checks"][f"dz{f}"] = sz > 0 and abs(row[f"edz{f}"]) < TOL_LATERAL_Z
            row["walls"][f"QSy {f}"] = self.wall(f"QSy {n} {f}")
        r = self.get(f"QSx {n}")
        dx = sloshing.longitudinal_shift(sloshing.R, LONGITUDINAL_ACCEL)
        row["dx"] = r["values"]["shift"][0] if r else float("nan")
        row["edx"] = rel(row["dx"], dx)
        row["checks"]["dx"] = abs(row["edx"]) < TOL_LONGITUDINAL
        row["walls"]["QSx"] = self.wall(f"QSx {n}")
        for s in scenes.PAPER_SCENES:
            row[f"scene {s}"] = (self.get(f"scene {n} {s}") or {}).get("values")
            row["walls"][s] = self.wall(f"scene {n} {s}")
        row["pass"] = all(row["checks"].values())
        # items 1–5 of the issue (the damping target is item 6, reported but not part of the default's choice)
        row["pass15"] = all(v for k, v in row["checks"].items() if k != "zeta")
        return row


# ------------------------------------------------------------------------------------------
# The report
# ------------------------------------------------------------------------------------------

def machine_info():
    """The machine record of tankslosh.perf in the keys this report prints."""
    m = perf.machine_info()
    return {"uname": m["uname"], "cpu": m["cpu"]["model"], "cores": m["cpu"]["cores"], "date": m["date"],
            "commit": m["commit"], "command": m["command"], "python": m["python"]}


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def cell(value, err, tol, fmt="{:.4f}", ok=None):
    if value is None or not math.isfinite(value):
        return "failed"
    ok = (abs(err) < tol) if ok is None else ok
    return f"{fmt.format(value)} ({fmt_pct(err)}) {mark(ok)}"


def write_report(study: Study, meshes, md_path, png_path):
    meta = study.meta
    rows = [study.mesh_row(m) for m in meshes]
    ref_dy, ref_dz = sloshing.lateral_shift(sloshing.R, LATERAL_ACCEL)
    ref_dy3, ref_dz3 = sloshing.lateral_shift(0.3 * 2 * sloshing.R, LATERAL_ACCEL)
    ref_dx = sloshing.longitudinal_shift(sloshing.R, LONGITUDINAL_ACCEL)
    passing = [r for r in rows if r["pass15"]]
    coarsest = min(passing, key=lambda r: r["elements"]) if passing else None
    L = []
    w = L.append
    w("# Accuracy of TankSlosh: mesh convergence, (J − 1) rules, damping, the paper's scenes")
    w("")
    w("*Generated by `scripts/accuracy.py` — do not edit by hand; rerun the script.* "
      "Every number below comes from the run described here, through the FMU (fmpy), with the "
      "estimators of `tankslosh/sloshing.py` (the ones `tests/test_accuracy.py` uses).")
    w("")
    w(f"- machine: `{meta.get('uname')}`; CPU: {meta.get('cpu')}; {meta.get('cores')} cores")
    w(f"- date: {meta.get('date')}; git commit: `{meta.get('commit')}`; Python {meta.get('python')}")
    w(f"- command: `{meta.get('command')}`; FMU: `{meta.get('fmu')}` ({meta.get('fmu_source', '')})")
    w(f"- runs: {meta.get('runs')} FMU runs, {meta.get('jobs')} at a time (separate processes; the FMU is "
      f"single-threaded, so with 2 at a time on 2 cores each run's wall time is that of a run sharing the "
      f"machine); total wall time of the script {meta.get('total_wall', float('nan')) / 60:.1f} min")
    w("")
    w("## Setup and references")
    w("")
    w("Tank R = 1.4 m, L = 12 m, flat heads, frictionless, water; all FMU defaults except the mesh "
      "(and the parameters a study varies): implicit generalized-α (ρ∞ 0.8, maxStep 10 ms, Newton "
      "tolerance 3e-5), 4 Gauss points per direction, (J − 1) at every quadrature point, k = 1e6 Pa, bulk "
      "viscosity 1e4 Pa·s, contact K = 1e8 Pa/m^1.5 with 4 points per edge, shear stabilization G = 10 Pa.")
    w("")
    w("- **Free sloshing** (`sloshing.free_sloshing`): the tank moves 2 cm sideways (or along the axis) in half a "
      "period with a quintic smoothstep and stands still for 5 (transverse) or 4 (longitudinal) periods; "
      "the tank-frame centroid is fitted with a damped sinusoid (frequency, damping ratio ζ by the "
      "logarithmic decrement). Sloshing mass m_s/m = A_c / X_s: A_c the fitted centroid amplitude at the "
      "pulse centre, X_s = |∫Ÿ e^{−iωτ}dτ|/ω the amplitude a linear oscillator of the same frequency is "
      "left with by the same tank motion (see the module doc of `tankslosh/sloshing.py`).")
    w("- **Quasi-static** (`sloshing.quasi_static`): the acceleration ramped smoothly over 2.5 periods of the "
      "first mode and held; the tank-frame centroid averaged over the last two whole periods, minus its "
      "initial value.")
    w("- **References** (method notes §6, copied into `tankslosh/sloshing.py`): transverse f = √(λg/R)/2π with "
      f"λ = 1.1627 / 1.3557 / 1.7346 at h/D = 0.3 / 0.5 / 0.7 → "
      + " / ".join(f"{sloshing.transverse_frequency(f):.4f}" for f in FILLS)
      + f" Hz; longitudinal {sloshing.LONGITUDINAL_FREQUENCY_HALF} Hz; sloshing masses "
      f"{sloshing.TRANSVERSE_SLOSHING_MASS_HALF} and {sloshing.LONGITUDINAL_SLOSHING_MASS_HALF}; lateral 0.1 g: "
      f"Δy = −d sin θ, Δz = d(1 − cos θ) with d = 4R sin³α/[3(2α − sin 2α)]: {ref_dy:.5f} / {ref_dz:.5f} m "
      f"half full, {ref_dy3:.5f} / {ref_dz3:.5f} m at h/D = 0.3; longitudinal 0.04 g: "
      f"Δx = −L²/(3πR) tan θ = {ref_dx:.4f} m.")
    w(f"- **Note on Δy.** The method notes (and issue 4) give 0.0595 m for \"Δy = d sin θ\" half full at 0.1 g, but "
      f"d sin θ = 4R/(3π) · sin(atan 0.1) = 0.5942 · 0.09950 = {abs(ref_dy):.4f} m: 0.0595 is d · 0.1 "
      f"(tan θ instead of sin θ, 0.6 % more). The tests and this report use the formula's value "
      f"{abs(ref_dy):.5f} m; against 0.0595 the half-full errors below would be "
      + ", ".join(f"{mesh_name(m)} {fmt_pct(r['dy0.5'] / -0.0595 - 1)}" for m, r in zip(meshes, rows))
      + ".")
    w("")
    w("Targets (issue 4): frequencies within 2 % (and a fit residual below 10 % of the amplitude), sloshing "
      "masses within 10 %, lateral Δy within 3 % (Δz positive and within 10 %), longitudinal Δx within 5 %, "
      "a ×10 penalty (k = 1e7 Pa) moving each frequency by less than 1 %, ζ below 2 %. ✔ / ✘ mark each value.")
    w("")
    w("## 1. Mesh convergence")
    w("")
    w("Frequencies [Hz] and their errors against linear potential flow:")
    w("")
    hdr = ["mesh (nx×ny×nz)", "elements"] + [f"transverse h/D {f}" for f in FILLS] + [
        "longitudinal", "×10 k: transverse", "×10 k: longitudinal", "ζ (transverse, h/D 0.5)"]
    body = []
    for r in rows:
        body.append([f"**{r['mesh']}**" if tuple(map(int, r['mesh'].split('×'))) == DEFAULT_MESH else r["mesh"],
                     r["elements"]]
                    + [cell(r[f"fT{f}"], r[f"eT{f}"], TOL_FREQUENCY, ok=r["checks"][f"fT{f}"]) for f in FILLS]
                    + [cell(r["fL"], r["eL"], TOL_FREQUENCY),
                       f"{fmt_pct(r['stiffT'])} {mark(r['checks']['stiffT'])}",
                       f"{fmt_pct(r['stiffL'])} {mark(r['checks']['stiffL'])}",
                       f"{r['zeta']:.4f} {mark(r['checks']['zeta'])}" if math.isfinite(r["zeta"]) else "failed"])
    w(table(hdr, body))
    w("")
    w("Sloshing masses and quasi-static shifts (tank frame, centroid shift from rest) [m]:")
    w("")
    hdr = ["mesh", "m_s/m transverse", "m_s/m longitudinal", "Δy 0.1 g, h/D 0.5", "Δz 0.1 g, h/D 0.5",
           "Δy 0.1 g, h/D 0.3", "Δz 0.1 g, h/D 0.3", "Δx 0.04 g, h/D 0.5", "all items 1–5"]
    body = []
    for r in rows:
        body.append([r["mesh"],
                     cell(r["massT"], r["emassT"], TOL_MASS, "{:.3f}"),
                     cell(r["massL"], r["emassL"], TOL_MASS, "{:.3f}"),
                     cell(r["dy0.5"], r["edy0.5"], TOL_LATERAL, "{:.5f}"),
                     cell(r["dz0.5"], r["edz0.5"], TOL_LATERAL_Z, "{:.5f}", ok=r["checks"]["dz0.5"]),
                     cell(r["dy0.3"], r["edy0.3"], TOL_LATERAL, "{:.5f}"),
                     cell(r["dz0.3"], r["edz0.3"], TOL_LATERAL_Z, "{:.5f}", ok=r["checks"]["dz0.3"]),
                     cell(r["dx"], r["edx"], TOL_LONGITUDINAL, "{:.4f}"),
                     "**pass**" if r["pass15"] else "fail: " + ", ".join(
                         k for k, v in r["checks"].items() if not v and k != "zeta")])
    w(table(hdr, body))
    w("")
    w("Wall time of each run [s] (transverse runs simulate ≈ 11 s, longitudinal free ≈ 33 s, lateral "
      "quasi-static ≈ 10–11 s, longitudinal quasi-static ≈ 37 s, the scenes 4 s and 20 s):")
    w("")
    wk = ["T 0.3", "T 0.5", "T 0.7", "T stiff", "L", "L stiff", "QSy 0.5", "QSy 0.3", "QSx", "lateral",
          "longitudinal"]
    hdr = ["mesh", "transv. 0.3", "transv. 0.5", "transv. 0.7", "transv. ×10 k", "long.", "long. ×10 k",
           "q-s lateral 0.5", "q-s lateral 0.3", "q-s long.", "scene lateral", "scene long.", "sum"]
    body = [[r["mesh"]] + [f"{r['walls'][k]:.1f}" for k in wk] + [f"{sum(r['walls'][k] for k in wk):.0f}"]
            for r in rows]
    w(table(hdr, body))
    w("")
    if coarsest is not None:
        same = tuple(map(int, coarsest["mesh"].split("×"))) == DEFAULT_MESH
        w(f"**Coarsest mesh meeting items 1–5: {coarsest['mesh']}** ({coarsest['elements']} elements)"
          + (" — the FMU's default (`src/config.rs`) is confirmed." if same else
             f" — NOT the FMU's default {mesh_name(DEFAULT_MESH)}; see the tables for what failed."))
        fails = [r for r in rows if r["elements"] <= coarsest["elements"] and not r["pass15"]]
        if fails:
            w("Coarser or equal meshes that fail: " + "; ".join(
                f"{r['mesh']}: " + ", ".join(k for k, v in r["checks"].items() if not v and k != "zeta")
                for r in fails) + " (keys: fT<h/D> transverse frequency, fL longitudinal, stiffT/stiffL the ×10 "
                "penalty change, massT/massL sloshing masses, dy/dz lateral shift, dx longitudinal shift).")
    else:
        w("**No mesh of this study meets all of items 1–5.**")
    w("")
    for fm in meta.get("failed_init", []):
        x = study.raw.get(f"init {mesh_name(fm)}", {})
        w(f"- Mesh {mesh_name(fm)} ({fm[0] * fm[1] * fm[2]} elements), half full, FMU defaults: {short_failure(x)} — "
          "the FMU refuses to initialize, so the mesh is not in the tables.")
    if meta.get("failed_init"):
        w("")
    # ---------------------------------------------------------------- rules
    w("## 2. The (J − 1) rule and the quadrature")
    w("")
    w("Transverse frequency, half full, at k = 1e6 Pa and 1e7 Pa (`solver.volumetricRule`, "
      "`solver.quadrature`); error against 0.4905 Hz, and the change under ×10 k:")
    w("")
    hdr = ["mesh", "rule", "quadrature", "f at k [Hz]", "f at 10 k [Hz]", "×10 k change", "wall [s]"]
    body = []
    for m in RULE_MESHES:
        n = mesh_name(m)
        for rule in RULES:
            for q in QUADRATURES:
                a = study.raw.get(f"rule {n} {rule} {q}")
                b = study.raw.get(f"rule {n} {rule} {q} stiff")

                def show(x):
                    if x is None:
                        return "not run"
                    if not x["ok"]:
                        return short_failure(x)
                    fr = x["values"]["frequency"]
                    return f"{fr:.4f} ({fmt_pct(rel(fr, sloshing.transverse_frequency(0.5)))})"

                ch = "—"
                if a and b and a["ok"] and b["ok"]:
                    ch = fmt_pct(rel(b["values"]["frequency"], a["values"]["frequency"]))
                walls = "/".join(f"{x['wall']:.0f}" for x in (a, b) if x)
                body.append([n, f"{rule}: {RULES[rule]}", q, show(a), show(b), ch, walls])
    w(table(hdr, body))
    w("")
    w("Background (method notes §3): constraint counting warns that (J − 1) at every point of a 3³/4³ "
      "quadrature can lock on refined 3D meshes (too many volume constraints per coordinate); a linear "
      "eigen-analysis probe of a rectangular tank found full quadrature accurate instead, reduced 2×2×2 points "
      "with spurious unstable modes, and mean dilatation without a hydrostatic equilibrium (one pressure per "
      "element cannot balance gravity inside it). The table above is the measurement on the circular tank "
      "with penalty-contact walls; the ×10-k columns of §1 show on which sections full quadrature locks.")
    w("")
    # ---------------------------------------------------------------- damping
    w("## 3. Numerical damping of the first transverse mode")
    w("")
    w(f"Damping ratio ζ (logarithmic decrement of the fitted damped sinusoid over 5 periods), mesh "
      f"{mesh_name(DEFAULT_MESH)}, half full; one parameter changed at a time from the defaults:")
    w("")
    hdr = ["parameter", "value", "ζ", "frequency [Hz]", "fit residual", "wall [s]"]
    body = []
    for name, values, default in DAMPING_STUDY:
        for v in values:
            x = study.raw.get(f"damp {name} {v:g}")
            if x is None:
                continue
            if not x["ok"]:
                body.append([name, f"{v:g}", "failed: " + failure_text(x), "", "", f"{x['wall']:.0f}"])
                continue
            vv = x["values"]
            body.append([f"`{name}`", f"{v:g}" + (" (default)" if v == default else ""), f"{vv['zeta']:.5f}",
                         f"{vv['frequency']:.4f}", f"{vv['rms']:.3f}", f"{x['wall']:.0f}"])
    for label in DAMPING_EXTRA:
        x = study.raw.get(f"damp extra {label}")
        if x is None:
            continue
        if not x["ok"]:
            body.append([label, "", short_failure(x), "", "", f"{x['wall']:.0f}"])
            continue
        vv = x["values"]
        body.append([label, "", f"{vv['zeta']:.5f}", f"{vv['frequency']:.4f}", f"{vv['rms']:.3f}", f"{x['wall']:.0f}"])
    w(table(hdr, body))
    w("")
    w("`solver.maxStep` 0.02 s is larger than the 10 ms communication step of these runs, so the internal step "
      "stays 10 ms: the same run as the default (the identical ζ shows it).")
    w("")
    w(damping_summary(study))
    w("")
    # ---------------------------------------------------------------- scenes
    w("## 4. The paper's two scenes at each mesh")
    w("")
    w("`tankslosh.motion`: lateral tank.y = 0.1 m sin(2π 0.5 Hz t), 4 s; longitudinal tank.x = 1 m sin(2π 0.1 Hz t), "
      "20 s; `motion.velocityInputs` = true. Peak centroid shift (tank frame, from the initial centroid) and "
      "peak |force| components (world frame); in brackets the difference from the finest mesh of the study.")
    w("")
    finest = rows[-1]
    for s in scenes.PAPER_SCENES:
        w(f"**{s}**")
        w("")
        hdr = ["mesh", "max |Δx| [m]", "max |Δy| [m]", "max |Δz| [m]", "max |Fx| [kN]", "max |Fy| [kN]",
               "max |Fz| [kN]", "max |volume error|", "wall [s]"]
        body = []
        ref = finest[f"scene {s}"]
        for r in rows:
            v = r[f"scene {s}"]
            if v is None:
                body.append([r["mesh"], "failed"] + [""] * 7)
                continue
            cells = [r["mesh"]]
            for a in scenes.AXES:
                k = f"max |ΔcentroidTank.{a}|"
                c = f"{v[k]:.4f}"
                if ref and r is not finest and ref[k] > 1e-6:
                    c += f" ({fmt_pct(rel(v[k], ref[k]), 0)})"
                cells.append(c)
            for a in scenes.AXES:
                k = f"max |force.{a}|"
                c = f"{v[k] / 1e3:.2f}"
                if ref and r is not finest and ref[k] > 1.0:
                    c += f" ({fmt_pct(rel(v[k], ref[k]), 1)})"
                cells.append(c)
            cells.append(f"{v.get('max |liquid.volumeError|', float('nan')):.2e}")
            cells.append(f"{r['walls'][s]:.1f}")
            body.append(cells)
        w(table(hdr, body))
        w("")
    w("The lateral scene excites the tank within 2 % of the first transverse resonance (0.4905 Hz) for 4 s, so "
      "its peaks grow with time and are sensitive to the frequency error of the mesh; the longitudinal one "
      "runs at 0.74 of the first longitudinal resonance.")
    w("")
    w("## 5. Figure")
    w("")
    w(f"![accuracy]({os.path.basename(png_path)})")
    w("")
    w("Left: frequency errors against the number of elements; middle: change of the frequencies under a ten "
      "times stiffer penalty (locking); right: the tank-frame centroid of the transverse free-sloshing run on "
      f"the default mesh {mesh_name(DEFAULT_MESH)} with its fitted damped sinusoid.")
    w("")
    failures = [x for k, x in study.raw.items() if not k.startswith("_") and not x.get("ok")]
    if failures:
        w("## Failed runs")
        w("")
        for x in failures:
            w(f"- `{x['key']}` (parameters {x['extra']}): {failure_text(x, long=True)}")
        w("")
    # the sections other scripts write (scripts/transmissibility.py) are kept
    kept = perf.kept_sections(md_path, KEPT_SECTIONS)
    with open(md_path, "w") as fh:
        fh.write("\n".join(L).rstrip() + "\n")
        fh.write("".join(f"\n## {t}\n{b.rstrip()}\n" for t, b in kept))
    plot(study, rows, meshes, png_path)
    return rows, coarsest


#: Sections of docs/accuracy.md that other scripts write, kept when this one regenerates it.
KEPT_SECTIONS = ("Transmissibility",)


def short_failure(x):
    """"no hydrostatic equilibrium (N iterations, residual r)" from the FMU's message, else the error."""
    import re

    text = " ".join(x.get("messages", []))
    m = re.search(r"hydrostatic equilibrium solve did not converge in (\d+) iterations \(residual ([0-9.e+-]+)\)",
                  text)
    if m:
        return f"**no hydrostatic equilibrium** ({m.group(1)} iterations, residual {float(m.group(2)):.1e} m g)"
    return "**failed**: " + failure_text(x)


def failure_text(x, long=False):
    msgs = [m for m in x.get("messages", []) if m and not m.startswith("(")]
    text = "; ".join(msgs) if msgs else x.get("error", "")
    text = text.replace("|", "\\|").replace("\n", " ")
    return text if long or len(text) < 300 else text[:300] + " …"


def damping_summary(study):
    """What each term does to ζ, from the numbers of the damping table."""
    base = study.get("damp solver.rhoInfinity 0.8")
    if base is None:
        return ""
    z0 = base["values"]["zeta"]
    parts = []
    for name, values, default in DAMPING_STUDY:
        zs = [(v, study.get(f"damp {name} {v:g}")) for v in values]
        zs = [(v, x["values"]["zeta"]) for v, x in zs if x]
        if len(zs) >= 2:
            span = max(z for _, z in zs) - min(z for _, z in zs)
            parts.append(f"`{name}` {' / '.join(f'{v:g}' for v, _ in zs)} → ζ "
                         f"{' / '.join(f'{z:.5f}' for _, z in zs)} (spread {span:.5f})")
    off = study.get("damp extra every dissipative term off (μ = 0, bulk viscosity 0, ρ∞ = 1)")
    text = f"At the defaults ζ = {z0:.5f} ({100 * z0:.2f} %, target < 2 %). " + "; ".join(parts) + "."
    if off:
        text += (f" With every dissipative term of the model off (shear and bulk viscosity 0, ρ∞ = 1, i.e. no "
                 f"numerical dissipation of generalized-α) ζ = {off['values']['zeta']:.5f}: the part of ζ that "
                 f"none of these terms explains is {off['values']['zeta'] / z0:.0%} of the default's. So the fitted decay is "
                 f"not dissipation by the model's damping terms; that it rises with the ELASTIC shear stabilization "
                 f"(G = 100 Pa) suggests energy passing from the first mode to others (coupling through G and the "
                 f"discretization), which a fit over a few periods reads as damping.")
    return text


def plot(study, rows, meshes, png_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = np.array([r["elements"] for r in rows], dtype=float)
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.6))
    for f, mk in zip(FILLS, "o^s"):
        ax[0].plot(n, [100 * r[f"eT{f}"] for r in rows], mk + "-", label=f"transverse h/D {f}")
    ax[0].plot(n, [100 * r["eL"] for r in rows], "D--", label="longitudinal h/D 0.5")
    for y in (-2, 2):
        ax[0].axhline(y, color="0.5", lw=0.8, ls=":")
    ax[0].axhline(0, color="k", lw=0.6)
    ax[0].set_xscale("log")
    ax[0].set_xlabel("number of elements")
    ax[0].set_ylabel("frequency error [%]")
    ax[0].set_title("First sloshing frequencies vs linear theory")
    ax[0].legend(fontsize=8)
    ax[1].plot(n, [100 * r["stiffT"] for r in rows], "o-", label="transverse h/D 0.5")
    ax[1].plot(n, [100 * r["stiffL"] for r in rows], "D--", label="longitudinal h/D 0.5")
    for y in (-1, 1):
        ax[1].axhline(y, color="0.5", lw=0.8, ls=":")
    ax[1].axhline(0, color="k", lw=0.6)
    ax[1].set_xscale("log")
    ax[1].set_xlabel("number of elements")
    ax[1].set_ylabel("change of frequency [%]")
    ax[1].set_title("Locking: bulk modulus ×10 (1e6 → 1e7 Pa)")
    ax[1].legend(fontsize=8)
    ticks = sorted(set(int(v) for v in n))
    for a in ax[:2]:
        a.set_xticks(ticks)
        a.set_xticklabels(["\n".join([r["mesh"] for r in rows if r["elements"] == k] + [str(k)]) for k in ticks],
                          fontsize=7)
        a.minorticks_off()
        for line in a.get_lines():
            if line.get_marker() not in (None, "None", ""):
                line.set_linestyle("none")
    x = study.get(f"T {mesh_name(DEFAULT_MESH)} 0.5")
    if x is not None:
        v = x["values"]
        t, y = np.array(v["t"]), np.array(v["y"])
        ax[2].plot(t, 1e3 * (y - y[0]), lw=1.0, label="centroidTank.y − initial")
        tt = t[t >= 2 * v["t0"]]
        wd = v["omega"] * math.sqrt(max(1 - v["zeta"] ** 2, 1e-12))
        c = np.mean(y[t >= 2 * v["t0"]])  # fitted mean ~ the final position
        fit = v["amplitude"] * np.exp(-v["zeta"] * v["omega"] * (tt - v["t0"])) * np.cos(wd * (tt - v["t0"]) + v["phase"])
        ax[2].plot(tt, 1e3 * (fit + c - y[0]), "--", lw=0.9,
                   label=f"fit: {v['frequency']:.4f} Hz, ζ = {v['zeta']:.4f}")
        ax[2].set_xlabel("time [s]")
        ax[2].set_ylabel("lateral centroid shift [mm]")
        ax[2].set_title(f"Free transverse sloshing, mesh {mesh_name(DEFAULT_MESH)}, half full")
        ax[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    plt.close(fig)


# ------------------------------------------------------------------------------------------
# Main
# ------------------------------------------------------------------------------------------

def parse_meshes(text):
    out = []
    for item in text.split(","):
        parts = item.lower().replace("×", "x").split("x")
        out.append(tuple(int(p) for p in parts))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=scenes.default_fmu_path(), help="the FMU (default: %(default)s)")
    ap.add_argument("--quick", action="store_true", help="three meshes: 1x1x1, 1x2x2, 1x3x2")
    ap.add_argument("--meshes", help="comma-separated meshes, e.g. 1x1x1,1x3x2 (overrides --quick)")
    ap.add_argument("--jobs", type=int, default=2, help="FMU runs side by side (default %(default)s)")
    ap.add_argument("--md", default=os.path.join(ROOT, "docs", "accuracy.md"))
    ap.add_argument("--png", default=os.path.join(ROOT, "docs", "accuracy.png"))
    ap.add_argument("--json", default=os.path.join(ROOT, "out", "accuracy.json"),
                    help="raw results written here (default: %(default)s)")
    ap.add_argument("--fmu-source", default="built from this working tree by scripts/build_fmu.sh",
                    help="how the FMU was built, for the report (default: %(default)s)")
    ap.add_argument("--from-json", help="only rewrite the report from this file's raw results")
    args = ap.parse_args(argv)

    meshes = parse_meshes(args.meshes) if args.meshes else (QUICK_MESHES if args.quick else FULL_MESHES)
    meshes = sorted(meshes, key=lambda m: (m[0] * m[1] * m[2], m))
    os.makedirs(os.path.dirname(os.path.abspath(args.md)), exist_ok=True)

    if args.from_json:
        with open(args.from_json) as fh:
            raw = json.load(fh)
    else:
        if not os.path.isfile(args.fmu):
            sys.exit(f"FMU not found: {args.fmu}: build it with `bash scripts/build_fmu.sh`")

        meta = machine_info()
        meta.update(fmu=os.path.relpath(args.fmu, ROOT) if args.fmu.startswith(ROOT) else args.fmu,
                    jobs=args.jobs, fmu_source=args.fmu_source)
        raw = {}
        start = time.perf_counter()
        # phase 0: which meshes reach a hydrostatic equilibrium at all (the FMU refuses to
        # initialize otherwise); only those are studied further
        checks = [task(f"init {mesh_name(m)}", "init", m) for m in meshes]
        raw.update(run_pool(args.fmu, checks, args.jobs, "initialization"))
        failed_init = [m for m in meshes if not raw[f"init {mesh_name(m)}"]["ok"]]
        meshes_ok = [m for m in meshes if m not in failed_init]
        meta["failed_init"] = [list(m) for m in failed_init]
        meta["meshes"] = [list(m) for m in meshes_ok]
        tasks = plan(meshes_ok, rule_meshes=[m for m in RULE_MESHES if m in meshes_ok] or RULE_MESHES)
        unique, alias = {}, {}
        for t in tasks:
            c = canonical(t)
            if c in unique:
                alias[t["key"]] = unique[c]["key"]
            else:
                unique[c] = t
        todo = sorted(unique.values(), key=expected_cost, reverse=True)
        meta["runs"] = len(todo) + len(checks)
        print(f"{len(todo)} FMU runs on meshes {', '.join(mesh_name(m) for m in meshes_ok)}, {args.jobs} at a time"
              + (f" (no hydrostatic equilibrium: {', '.join(mesh_name(m) for m in failed_init)})" if failed_init else ""),
              flush=True)
        raw.update(run_pool(args.fmu, todo, args.jobs, "accuracy runs"))
        for k, target in alias.items():
            raw[k] = dict(raw[target], key=k, alias_of=target)
        meta["total_wall"] = time.perf_counter() - start
        raw["_meta"] = meta
        os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
        with open(args.json, "w") as fh:
            json.dump(raw, fh)
    study = Study(raw)
    meshes = [tuple(m) for m in raw["_meta"]["meshes"]]
    rows, coarsest = write_report(study, meshes, args.md, args.png)
    print(f"written {os.path.relpath(args.md)} and {os.path.relpath(args.png)} "
          f"(raw results {os.path.relpath(args.json) if not args.from_json else args.from_json})")
    for r in rows:
        print(f"  {r['mesh']:>6}: T " + " ".join(fmt_pct(r[f'eT{f}']) for f in FILLS)
              + f" | L {fmt_pct(r['eL'])} | ×10k {fmt_pct(r['stiffT'])} {fmt_pct(r['stiffL'])}"
              + f" | m_s {r['massT']:.3f} {r['massL']:.3f} | ζ {r['zeta']:.4f} | {'PASS' if r['pass15'] else 'fail'}")
    print("coarsest mesh meeting items 1–5:", coarsest["mesh"] if coarsest else "none")


if __name__ == "__main__":
    main()
