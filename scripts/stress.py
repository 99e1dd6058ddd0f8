"""Stress tests of TankSlosh's numerical stability through the FMU → the "Stability" section of
docs/performance.md (generated; the rest of the doc is scripts/benchmark.py's).

Every run steps the FMU itself (tankslosh's ``Slave``, i.e. fmpy's FMU2Slave), so
that each fmi2DoStep's status is seen: a run either completes (fmi2OK), or stops at the first
step the FMU refuses (fmi2Discard, with its logged message), or fails in initialization. Every
output is checked to be finite at every communication point. Each run is done in a forked
child process, so that a crash of the FMU (a signal) or a hang (a timeout) is recorded as such
instead of ending the script.

Cases (defaults of the FMU unless stated; motion.velocityInputs = true, exact poses and
velocities of the motion law at every communication point):

- ``rest``:     600 s at rest (``--quick``: 60 s), with 10 ms and with 0.5 s communication steps
                (the latter exercises the adaptive long steps at rest): drift of the tank-frame centroid (limit 1 mm)
                and the trend of E = liquid.kineticEnergy + liquid.potentialEnergy;
- ``comm``:     the paper's lateral scene at communication steps 1e-4 … 0.5 s; the centroid at
                common times against the 1 ms run (the 1e-4 s run is shortened to 1 s);
- ``accel``:    a lateral acceleration ramped (2 s, cubic smoothstep) to 0.1 … 0.5 g and held;
                a longitudinal braking step of 2 m/s² (0.2 s ramp) from 20 m/s; buffing impacts
                (smooth sin² pulses of 0.1 s: peak 1 m/s², and a velocity change of 1 m/s);
- ``params``:   bulk modulus 1e5 … 1e8 Pa, contact stiffness 1e7 … 1e10 Pa/m^1.5, fill
                h/D 0.05 … 0.95, each on the lateral scene;
- ``random``:   smooth random pose inputs (sum of three sines per channel with a fixed seed,
                bounded accelerations) for 60 s implicit (``--quick``: 10 s) and a shorter run
                with the explicit integrator (its stable step makes 60 s unaffordable).

Usage:
    .venv/bin/python scripts/stress.py [--quick] [--fmu PATH] [--only rest comm ...]
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import os
import sys
import time
import traceback
from typing import Any, Callable, Dict, List, Optional

import numpy as np

import tankslosh as ts
from tankslosh import motion, sloshing
from tankslosh import perf as pc
from tankslosh.fmu import guarded_run

DOC = os.path.join(pc.ROOT, "docs", "performance.md")
G = 9.81
RECORD = ts.CENTROID_TANK + ts.FORCE + ["liquid.kineticEnergy", "liquid.potentialEnergy",
                                                "liquid.volumeError", "liquid.minJacobian", "liquid.mass",
                                                "contact.maxPenetration", "solver.steps"]


def run_guarded(fmu: str, sc: ts.Scene, params: Dict[str, Any], step: Optional[float] = None,
                progress: bool = True, record_every: int = 1) -> Dict[str, Any]:
    """tankslosh.guarded_run with this report's recorded outputs."""
    return guarded_run(fmu, sc, params, step=step, record=RECORD, progress=progress, record_every=record_every)


# ------------------------------------------------------------------------------------------
# Isolation of a run (a crash or hang of the FMU ends one case, not the report)
# ------------------------------------------------------------------------------------------

def _child(conn, fn, args, kwargs):
    try:
        conn.send(("ok", fn(*args, **kwargs)))
    except BaseException:  # noqa: BLE001
        conn.send(("exception", traceback.format_exc()))
    finally:
        conn.close()


def isolated(fn: Callable, *args, timeout: float = 3600.0, **kwargs) -> Dict[str, Any]:
    """fn(*args, **kwargs) in a forked child: a crash (signal) or a hang (timeout) of the FMU
    is reported as status 'CRASH' or 'TIMEOUT' instead of ending the script."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, fn, args, kwargs))
    proc.start()
    child.close()
    result = None
    if parent.poll(timeout):
        try:
            kind, result = parent.recv()
        except EOFError:
            kind = "eof"
    else:
        kind = "timeout"
    proc.join(5)
    if proc.is_alive():
        proc.kill()  # only the child this function started
        proc.join()
    if kind == "ok":
        return result
    if kind == "timeout":
        return {"status": "TIMEOUT", "messages": [], "error": f"no result within {timeout:g} s", "finite": True,
                "t_end": None, "wall": timeout, "result": None}
    if kind == "exception":
        return {"status": "exception", "messages": [], "error": result.strip().splitlines()[-1], "finite": True,
                "t_end": None, "wall": 0.0, "result": None}
    return {"status": "CRASH", "messages": [], "error": f"child exit code {proc.exitcode}", "finite": True,
            "t_end": None, "wall": 0.0, "result": None}


def message(r: Dict[str, Any]) -> str:
    text = (r.get("messages") or [r.get("error", "")])[-1] if (r.get("messages") or r.get("error")) else ""
    text = " ".join(str(text).split())
    return text[:200] + ("…" if len(text) > 200 else "")


def verdict(r: Dict[str, Any]) -> str:
    if not r.get("finite", True):
        return f"**NON-FINITE output at t = {r['nonfinite_at']:.3f} s**"
    st = r["status"]
    if st == "ok":
        return "ok"
    if st == "discard":
        return f"fmi2Discard at t = {r['t_end']:.3f} s"
    if st in ("CRASH", "TIMEOUT", "exception"):
        return f"**{st}**"
    return st


def summary_cols(r: Dict[str, Any]) -> Dict[str, Any]:
    res = r.get("result")
    if res is None or res.size == 0:
        return {}
    c = np.stack([res[n] for n in ts.CENTROID_TANK])
    shift = np.abs(c - c[:, :1]).max(axis=1)
    return {"max |Δc_y| [m]": float(shift[1]), "max |Δc_x| [m]": float(shift[0]),
            "max penetration [mm]": 1000 * float(np.nanmax(res["contact.maxPenetration"])),
            "min J": float(np.nanmin(res["liquid.minJacobian"])),
            "max |volume error| [%]": 100 * float(np.nanmax(np.abs(res["liquid.volumeError"])))}


# ------------------------------------------------------------------------------------------
# The cases
# ------------------------------------------------------------------------------------------

def case_rest(fmu, quick) -> Dict[str, Any]:
    """At rest with 10 ms communication steps, and with 0.5 s steps (the FMU's adaptive long
    internal steps of a settled liquid, up to 10 × solver.maxStep)."""
    stop = 60.0 if quick else 600.0
    lines: List[str] = []
    ok = True
    for step, every in ((0.01, 10), (0.5, 1)):
        r = isolated(run_guarded, fmu, motion.at_rest(stop, step), {}, record_every=every)
        lines += [f"### At rest, {stop:g} s (default configuration, {1000 * step:g} ms communication steps)", ""]
        case_ok = False
        if r["result"] is not None and r["result"].size > 2:
            res = r["result"]
            t = res["time"]
            c = np.stack([res[n] for n in ts.CENTROID_TANK])
            drift = np.linalg.norm(c - c[:, :1], axis=0)
            e = res["liquid.kineticEnergy"] + res["liquid.potentialEnergy"]
            half = t >= t[-1] / 2
            slope = np.polyfit(t[half], e[half], 1)[0]
            ke = res["liquid.kineticEnergy"]
            grow = float(e[-1] - e[0])
            steps = int(res["solver.steps"][-1])
            not_growing = e[half].max() <= e[0] + 1e-6 * abs(e[0]) + 1e-3
            case_ok = r["status"] == "ok" and r["finite"] and drift.max() < 1e-3 and not_growing
            lines += [f"- status: {verdict(r)}; wall {r['wall']:.1f} s (RTF {r['wall'] / stop:.4f}); "
                      f"{steps} internal steps ({stop / max(steps, 1) * 1000:.3g} ms on average)",
                      f"- centroid drift (|c(t) − c(0)|, tank frame): max **{1000 * drift.max():.4f} mm**, at the end "
                      f"{1000 * drift[-1]:.4f} mm (limit 1 mm): **{'pass' if drift.max() < 1e-3 else 'FAIL'}**",
                      f"- total energy E = kinetic + potential: E(0) = {e[0]:.6g} J, E(end) − E(0) = {grow:.3g} J, "
                      f"max E − E(0) = {float(e.max() - e[0]):.3g} J, trend over the second half {slope:.3g} J/s; "
                      f"kinetic energy max {ke.max():.3g} J, at the end {ke[-1]:.3g} J: "
                      f"**{'not growing' if not_growing else 'GROWING'}**", ""]
        else:
            lines += [f"- status: {verdict(r)}: {message(r)}", ""]
        ok = ok and case_ok
    return {"lines": lines, "ok": ok, "limits": []}


def case_comm(fmu, quick) -> Dict[str, Any]:
    sc = ts.scene("lateral")
    steps = [1e-4, 1e-3, 0.01, 0.1, 0.5] if quick else [1e-4, 1e-3, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5]
    short = 0.3 if quick else 1.0
    runs = {}
    for h in steps:
        s = sc.with_(stop_time=short) if h < 1e-3 else sc
        runs[h] = isolated(run_guarded, fmu, s, {}, step=h, record_every=max(1, int(round(1e-3 / h))) if h < 1e-3 else 1)
    ref = runs[1e-3]
    tol = 0.02
    rows = []
    worst = 0.0
    for h in steps:
        r = runs[h]
        dev = None
        if r["result"] is not None and ref["result"] is not None and r["status"] == "ok":
            res, rr = r["result"], ref["result"]
            idx = np.round(res["time"] / 1e-3).astype(int)
            keep = idx < rr.size
            c = np.stack([res[n][keep] - res[n][0] for n in ts.CENTROID_TANK])
            cr = np.stack([rr[n][idx[keep]] - rr[n][0] for n in ts.CENTROID_TANK])
            scale = np.abs(np.stack([rr[n][: idx[keep].max() + 1] - rr[n][0] for n in ts.CENTROID_TANK])).max()
            dev = float(np.abs(c - cr).max() / scale)
            if h != 1e-3 and h <= 0.1:
                worst = max(worst, dev)
        T = r["t_end"] or 0.0
        rows.append([f"{h:g}", verdict(r), f"{T:g}", f"{100 * dev:.2f} %" if dev is not None else "—",
                     f"{r['wall']:.2f}", f"{r['wall'] / max(T, 1e-9):.3f}" if T else "—"])
    lines = [f"### Communication step 1e-4 … 0.5 s (paper's lateral scene, 4 s; the 1e-4 s run over {short:g} s)", "",
             f"Deviation = max over the common times of |Δc − Δc_ref| (tank-frame centroid shift, all three "
             f"components) relative to the peak |Δc_ref| over the same window; reference: the 1 ms run. "
             f"Tolerance: {100 * tol:g} %.", "",
             pc.md_table(["step [s]", "status", "reached [s]", "deviation", "wall [s]", "RTF"], rows), "",
             f"Largest deviation for steps ≤ 0.1 s: **{100 * worst:.2f} %** ({'within' if worst <= tol else 'OUTSIDE'} "
             f"the {100 * tol:g} % tolerance). Longer steps sample the 0.5 Hz motion fewer than 10 times per period; the "
             "FMU's cubic reconstruction of the path between samples then departs from the sine (0.5 s = 4 samples per "
             "period): that deviation is the input's, not an instability.", ""]
    bad = [h for h in steps if runs[h]["status"] != "ok" or not runs[h]["finite"]]
    limits = [f"communication step: {'every step from 1e-4 to 0.5 s runs' if not bad else 'fails at ' + ', '.join(f'{h:g}' for h in bad) + ' s'}"
              f"; centroid agrees within {100 * worst:.2f} % of its peak for steps ≤ 0.1 s"]
    return {"lines": lines, "ok": not bad and worst <= tol, "limits": limits}


def _table_runs(title: str, entries: List[tuple], fmu: str, note: str = "") -> tuple:
    rows, results = [], []
    for label, sc, params, step in entries:
        r = isolated(run_guarded, fmu, sc, params, step=step)
        results.append((label, r))
        s = summary_cols(r)
        rows.append([label, verdict(r), f"{r['t_end']:g}" if r["t_end"] is not None else "—",
                     pc.fmt_g(s.get("max |Δc_y| [m]")), pc.fmt_g(s.get("max |Δc_x| [m]")),
                     pc.fmt_g(s.get("max penetration [mm]")), pc.fmt_g(s.get("min J"), 4),
                     pc.fmt_g(s.get("max |volume error| [%]")), f"{r['wall']:.1f}", message(r).replace("|", "/") or ""])
    lines = [title, ""] + ([note, ""] if note else []) + [
        pc.md_table(["run", "status", "reached [s]", "max |Δc_y| [m]", "max |Δc_x| [m]", "max penetration [mm]",
                     "min J", "max |vol. error| [%]", "wall [s]", "FMU message"], rows), ""]
    return lines, results


def _limit(name: str, results: List[tuple]) -> str:
    ok = [lab for lab, r in results if r["status"] == "ok" and r["finite"]]
    bad = [f"{lab} ({verdict(r)})" for lab, r in results if not (r["status"] == "ok" and r["finite"])]
    return f"{name}: stable for {', '.join(ok) or 'none'}" + (f"; not for {', '.join(bad)}" if bad else "")


def case_accel(fmu, quick) -> Dict[str, Any]:
    lat = [0.3, 0.5] if quick else [0.1, 0.2, 0.3, 0.4, 0.5]
    stop = 4.0 if quick else 8.0
    entries = [(f"lateral {a:g} g", motion.acceleration_ramp("tank.y", a * G, 2.0, stop), {}, None) for a in lat]
    brake = motion.with_velocity(motion.acceleration_ramp("tank.x", -2.0, 0.2, 5.0 if quick else 9.0), "tank.x", 20.0)
    entries.append(("braking 2 m/s² from 20 m/s (0.2 s ramp)", brake, {}, None))
    entries.append(("buffing pulse 1 m/s² peak, 0.1 s", motion.pulse("tank.x", 1.0, 0.1, 0.5, 3.0 if quick else 6.0), {}, None))
    entries.append(("buffing Δv 1 m/s in 0.1 s (20 m/s² peak)", motion.pulse("tank.x", 20.0, 0.1, 0.5, 3.0 if quick else 6.0), {}, None))
    lines, results = _table_runs(
        "### Large accelerations", entries, fmu,
        f"Lateral: tank.y acceleration ramped in 2 s (cubic smoothstep) and held, {stop:g} s in all; braking: "
        "tank.x decelerating at 2 m/s² after a 0.2 s ramp; buffing: sin² acceleration pulses along x starting at 0.5 s.")
    return {"lines": lines, "ok": all(r["finite"] and r["status"] in ("ok", "discard") for _, r in results),
            "limits": [_limit("lateral acceleration", results[:len(lat)]), _limit("braking / buffing", results[len(lat):])]}


def case_params(fmu, quick) -> Dict[str, Any]:
    stop = 1.0 if quick else 4.0
    sc = ts.scene("lateral", stop_time=stop)
    lines, limits, allres = [], [], []
    groups = [
        ("bulk modulus", "liquid.bulkModulus", [1e5, 1e6, 1e7, 1e8], lambda v: f"k = {v:.0e} Pa"),
        ("contact stiffness", "contact.stiffness", [1e7, 1e8, 1e9, 1e10], lambda v: f"K = {v:.0e} Pa/m^1.5"),
        ("fill", "fill.height", [0.05, 0.3, 0.5, 0.7, 0.95] if quick else [0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.95],
         lambda v: f"h/D = {v:g}"),
    ]
    for name, var, values, lab in groups:
        entries = [(lab(v), sc, {var: v * 2 * sloshing.R if var == "fill.height" else v}, None) for v in values]
        l, results = _table_runs(f"### {name.capitalize()} sweep (lateral scene, {stop:g} s)", entries, fmu)
        lines += l
        limits.append(_limit(name, results))
        allres += results
    return {"lines": lines, "ok": all(r["finite"] and r["status"] in ("ok", "discard", "init failed") for _, r in allres),
            "limits": limits}


def case_random(fmu, quick) -> Dict[str, Any]:
    imp_stop = 10.0 if quick else 60.0
    exp_stop = 0.5 if quick else 3.0
    entries = [(f"implicit, {imp_stop:g} s", motion.random_motion(7, imp_stop), {}, None),
               (f"explicit, {exp_stop:g} s (shortened: stable step ~4e-5 s)", motion.random_motion(7, exp_stop), {"solver.method": 1}, None)]
    lines, results = _table_runs("### Random smooth pose inputs (both integrators)", entries, fmu,
                                 motion.random_motion(7, 1.0).description + ". The explicit run is shortened to what is affordable.")
    return {"lines": lines, "ok": all(r["finite"] and r["status"] in ("ok", "discard") for _, r in results),
            "limits": [_limit("random inputs", results)]}


CASES = {"rest": case_rest, "comm": case_comm, "accel": case_accel, "params": case_params, "random": case_random}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="shorter runs and fewer values")
    ap.add_argument("--fmu", default=ts.default_fmu_path())
    ap.add_argument("--only", nargs="*", choices=list(CASES), default=None)
    ap.add_argument("--doc", default=DOC)
    args = ap.parse_args(argv)
    import fmpy
    from tqdm import tqdm

    machine = pc.machine_info()
    started = time.time()
    unzip = fmpy.extract(args.fmu)
    outcomes = {}
    for name in tqdm(args.only or list(CASES), desc="stress cases", file=sys.stderr):
        outcomes[name] = CASES[name](unzip, args.quick)
        tqdm.write(f"{name}: {'ok' if outcomes[name]['ok'] else 'ATTENTION'}", file=sys.stderr)
    machine["load_end"] = pc.loadavg()
    body = ["", "Generated by `scripts/stress.py`. Every run steps the FMU through fmpy's FMU2Slave "
            "(`tankslosh.Slave`), checks each step's status and every output for NaN/Inf, in a forked child "
            "(a crash or hang would be recorded as CRASH / TIMEOUT).", "",
            *pc.machine_lines(machine),
            f"- runs: **{'QUICK (shortened, for validating the script)' if args.quick else 'full'}**; "
            f"cases: {', '.join(outcomes)}; total {(time.time() - started) / 60:.1f} min", ""]
    body += ["### Stability limits found", ""]
    for name, o in outcomes.items():
        for lim in o["limits"]:
            body.append(f"- {lim}")
    body.append("")
    for name, o in outcomes.items():
        body += o["lines"]
    pc.write_section(args.doc, "Stability", "\n".join(body),
                     preamble=None if os.path.exists(args.doc) else "# Performance of TankSlosh (generated)\n")
    print(f"wrote the Stability section of {args.doc}")


if __name__ == "__main__":
    main()
