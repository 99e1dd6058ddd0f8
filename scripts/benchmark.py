"""Work–precision benchmark of TankSlosh through the FMU → docs/performance.md, docs/performance.png.

What it measures (every number in the generated doc comes from the run that wrote it):

1. A sweep of solver configurations — mesh, integrator (solver.method 2 implicit; 1 explicit),
   internal step solver.maxStep, quadrature and (J − 1) rule, one factor at a time around the
   FMU's default (mesh 1×3×2, implicit generalized-α, maxStep 0.01, quadrature 4, rule 1) —
   on five cases:

   (a) against theory (estimators and reference values of tankslosh/sloshing.py):
       ``transverse``   free transverse sloshing, h/D = 0.5: |f / f_theory − 1| of the first mode
       ``long-free``    free longitudinal sloshing, half full: |f / f_theory − 1|
       ``quasi-static`` lateral 0.1 g ramped and held, half full: |Δy / Δy_theory − 1|
   (b) against a converged run of the same model (``--ref-*``: finer mesh, smaller step):
       ``lateral``, ``longitudinal``: the paper's scenes (tankslosh.motion). Error = RMS over
       the run of |Δc − Δc_ref| / RMS |Δc_ref| for the tank-frame centroid shift Δc (from its
       t = 0 value) and likewise for the dynamic force F − F(0) (world frame); the plotted
       error of a scene is the larger of the two.

   Wall time = median over ``--repeats`` runs of the fmpy.simulate_fmu call alone (the FMU is
   extracted once; the estimators' fits are not timed). Real-time factor = wall / simulated.
   Failures (initialization refused, step discarded) are reported with the FMU's message.
   The explicit integrator is measured on a short window of the lateral scene only (its stable
   step makes the full cases unaffordable): wall(T2) − wall(T1) over T2 − T1 gives its
   real-time factor without the initialization, and solver.steps gives the measured step.

2. The element kernels: ``cargo bench --bench element_kernels`` (criterion), parsed from
   <target>/criterion/**/new/estimates.json: internal force and tangent per element in µs and
   GFLOP/s (the bench's own flop counts), against the machine's peak (assumption stated).

3. The time split of a 4 s lateral run from ``cargo run --release --example timing -- 1 3 2``
   (Model::profile: element forces, contact, tangent, factorization, solves), from the
   fastest of at least five runs (the one the shared host disturbed least).

4. Where the wall time of the default lateral run through fmpy goes: the FMI calls that
   fmpy.simulate_fmu makes are timed one by one (fmpy.fmi2.FMU2Slave's methods wrapped), so
   the run splits into fmpy's own work (model description, input interpolation, recording),
   the initialization (fmi2ExitInitializationMode: the hydrostatic static solve), the steps
   (fmi2DoStep) and the output reads (fmi2GetReal/GetInteger): the fixed cost of a run and
   the cost per simulated second, hence the floor the RTF target meets on a 4 s scene
   (from the fastest of nine runs: its fixed costs are a lower bound).

5. Per scene — the paper's lateral (4 s) and longitudinal (20 s) scenes and the 60 s mixed
   scene (tankslosh.motion.mixed_scene: curve entry with cant, braking to rest, vertical
   irregularity) — the steps-only cost (mean fmi2DoStep, the steps' RTF against the target
   0.01) and the fixed costs (instantiate → exitInitializationMode, fmpy's own work) apart,
   through fmpy.simulate_fmu (every FMI call timed as in 4.) and through the compiled driver
   benches/fmu_driver.c (scripts/build_driver.sh; the scene as its input table,
   tankslosh.perf.write_table); and where the time of one fmi2DoStep goes, from the model's
   own profile (examples/timing.rs --table on the same table: force evaluations, Newton
   iterations, factorizations, element forces, contact, iteration matrix, factorization and
   solves per step, the contact cost per boundary point and per point touching a wall). The
   last force.y of the three runs of a scene must agree to the bit (the same run).

``--quick`` runs a reduced sweep (fewer configurations, a cheaper reference) to validate the
script; the doc says which one ran. Use a quiet machine for numbers that matter: the load
average at start and end is recorded.

Usage:
    .venv/bin/python scripts/benchmark.py [--quick] [--repeats 3] [--fmu PATH]
        [--bench run|reuse|skip] [--timing run|skip] [--scenes run|skip]
"""

from __future__ import annotations

import argparse
import glob
import json
import math
import os
import re
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np

import tankslosh as scenes
from tankslosh import perf as pc
from tankslosh import sloshing
from tankslosh.perf import BENCH_SCENES, SCENE_OUT, TARGET_RTF, fmpy_split, fmpy_split_lines

DOC = os.path.join(pc.ROOT, "docs", "performance.md")
#: Sections of docs/performance.md written by other scripts (stress.py, sweep_benchmark.py,
#: kernel_report.py, scaling.py, train_throughput.py, option_cost.py), kept when this one
#: regenerates the file.
KEPT_SECTIONS = ("Stability", "Parameter studies", "Kernels, band factorization", "Scaling with the mesh",
                 "Throughput for trains", "The vehicle-band option's cost")
#: Chrono's ChElementHexaANCF_3843 internal force per element [µs], quoted from issue 16
#: (measured there on this machine class, -O3 -march=native, one thread; not measured here),
#: and the kernel target (≤ 0.5× Chrono).
CHRONO_US = 7.95
KERNEL_TARGET_US = 4.0
PNG = os.path.join(pc.ROOT, "docs", "performance.png")
CACHE = os.path.join(pc.ROOT, "out", "benchmark_cache")

DEFAULT_MESH = (1, 3, 2)


# ------------------------------------------------------------------------------------------
# Configurations
# ------------------------------------------------------------------------------------------

@dataclass
class Config:
    label: str
    params: Dict[str, Any]
    note: str = ""

    @property
    def is_default(self) -> bool:
        return not self.params

    @property
    def comm(self) -> float:
        """Communication step of the runs: 10 ms, or maxStep when it is longer (the internal
        step never exceeds the communication step, so a longer maxStep needs a longer one)."""
        return max(0.01, float(self.params.get("solver.maxStep", 0.01)))


def mesh_params(m) -> Dict[str, int]:
    return {"mesh.nx": m[0], "mesh.ny": m[1], "mesh.nz": m[2]}


def configs(quick: bool) -> List[Config]:
    out = [Config("default (1×3×2, q4, dt 0.01)", {})]
    meshes = [(1, 1, 1), (1, 2, 2)] if quick else [(1, 1, 1), (1, 2, 2), (1, 3, 3), (2, 3, 2)]
    for m in meshes:
        out.append(Config(f"mesh {m[0]}×{m[1]}×{m[2]}", mesh_params(m)))
    steps = [0.005, 0.02] if quick else [0.005, 0.02, 0.04]
    for h in steps:
        out.append(Config(f"maxStep {h:g}", {"solver.maxStep": h}))
    out.append(Config("quadrature 3", {"solver.quadrature": 3}))
    if not quick:
        out.append(Config("mesh 1×1×1, q3, dt 0.02", {**mesh_params((1, 1, 1)), "solver.quadrature": 3,
                                                       "solver.maxStep": 0.02}))
        out.append(Config("mesh 1×2×2, q3", {**mesh_params((1, 2, 2)), "solver.quadrature": 3}))
    for rule in (2, 3):
        out.append(Config(f"(J−1) rule {rule}", {"solver.volumetricRule": rule}))
    # what the default skips or loosens, each switched back on (or tightened) to measure it
    out.append(Config("Newton tol 1e-5", {"solver.newtonTolerance": 1e-5},
                      "tighter than the default 3e-5"))
    out.append(Config("Newton tol 1e-4", {"solver.newtonTolerance": 1e-4},
                      "looser than the default 3e-5: the bogie-load sum gets noisy (tests/test_axle_load.py)"))
    out.append(Config("no Jacobian reuse", {"solver.jacobianReuse": False},
                      "iteration matrix formed and factorized at every step"))
    out.append(Config("every iterate evaluated", {"solver.predictedConvergence": False},
                      "the default accepts a step whose next residual the contraction predicts "
                      "within the tolerance without evaluating it"))
    out.append(Config("smooth Newton", dict(scenes.SMOOTH_NEWTON),
                      "double-precision factor, no secant updates: results smooth in the inputs "
                      "(README, Reproducibility across masters)"))
    out.append(Config("viscous stress always", {"solver.viscousThreshold": 0.0},
                      "the default skips it below an estimated viscous damping ratio of 1e-4 (water: 7e-7)"))
    if not quick:
        out.append(Config("contact 5 points/edge", {"contact.pointsPerEdge": 5},
                          "the default 4; 3 has unstable hydrostatic modes (examples/eig.rs)"))
    return out


def reference_config(quick: bool, mesh=None, step=None) -> Config:
    mesh = mesh or ((2, 3, 2) if quick else (2, 4, 2))
    step = step or (0.005 if quick else 0.0025)
    return Config(f"reference {mesh[0]}×{mesh[1]}×{mesh[2]}, q4, dt {step:g}",
                  {**mesh_params(mesh), "solver.maxStep": step})


# ------------------------------------------------------------------------------------------
# Cases
# ------------------------------------------------------------------------------------------

H_HALF = sloshing.R  # half full
F_T = sloshing.transverse_frequency(0.5)
F_L = sloshing.LONGITUDINAL_FREQUENCY_HALF
QS_ACCEL = 0.1 * sloshing.G
QS_REF = sloshing.lateral_shift(H_HALF, QS_ACCEL)[0]


def _transverse(fmu, params, comm):
    run = sloshing.free_sloshing(fmu, "y", params, F_T, step=comm)
    return {"error": abs(run.frequency / F_T - 1), "value": run.frequency, "sim": float(run.result["time"][-1]),
            "detail": f"f = {run.frequency:.4f} Hz (theory {F_T:.4f})"}


def _long_free(fmu, params, comm):
    run = sloshing.free_sloshing(fmu, "x", params, F_L, periods=4, step=comm)
    return {"error": abs(run.frequency / F_L - 1), "value": run.frequency, "sim": float(run.result["time"][-1]),
            "detail": f"f = {run.frequency:.4f} Hz (theory {F_L:.4f})"}


def _quasi_static(fmu, params, comm):
    qs = sloshing.quasi_static(fmu, "y", QS_ACCEL, params, period=1.0 / F_T, step=comm)
    dy = float(qs.shift[1])
    return {"error": abs(dy / QS_REF - 1), "value": dy, "sim": float(qs.result["time"][-1]),
            "detail": f"Δy = {1000 * dy:.2f} mm (theory {1000 * QS_REF:.2f})"}


def _scene(name):
    def run(fmu, params, comm):
        sc = scenes.scene(name, step=comm)
        p = dict(params)
        p.setdefault("motion.velocityInputs", True)
        res = scenes.run_scene(fmu, sc, parameters=p, output=SCENE_OUT)
        return {"result": res, "sim": sc.stop_time}
    return run


CASES = {
    "transverse": ("free transverse sloshing, h/D 0.5 (frequency error vs theory)", _transverse),
    "long-free": ("free longitudinal sloshing, h/D 0.5 (frequency error vs theory)", _long_free),
    "quasi-static": ("lateral 0.1 g quasi-static, h/D 0.5 (Δy error vs theory)", _quasi_static),
    "lateral": ("paper's lateral scene, 4 s (RMS error vs converged run)", _scene("lateral")),
    "longitudinal": ("paper's longitudinal scene, 20 s (RMS error vs converged run)", _scene("longitudinal")),
}
SCENE_CASES = ("lateral", "longitudinal")


def scene_errors(res, ref) -> Dict[str, float]:
    """RMS errors of the centroid shift and the dynamic force against the reference run,
    normalized by the reference's RMS, at the common times (the reference is on the 10 ms
    grid; a run with a longer communication step is compared at its own points)."""
    dt_ref = float(ref["time"][1] - ref["time"][0])
    idx = np.round(res["time"] / dt_ref).astype(int)
    keep = (idx < ref.size) & (np.abs(idx * dt_ref - res["time"]) < 1e-6)
    ref = ref[idx[keep]]
    res = res[keep]
    out = {}
    for key, cols in (("centroid", scenes.CENTROID_TANK), ("force", scenes.FORCE)):
        a = np.stack([res[c] - res[c][0] for c in cols])
        b = np.stack([ref[c] - ref[c][0] for c in cols])
        out[key] = float(np.sqrt(np.mean(np.sum((a - b) ** 2, axis=0))) / np.sqrt(np.mean(np.sum(b ** 2, axis=0))))
    return out


# ------------------------------------------------------------------------------------------
# Measurement
# ------------------------------------------------------------------------------------------

@dataclass
class Point:
    config: Config
    case: str
    status: str = "ok"
    error: Optional[float] = None
    detail: str = ""
    walls: List[float] = field(default_factory=list)
    sim: Optional[float] = None

    @property
    def wall(self) -> Optional[float]:
        return statistics.median(self.walls) if self.walls else None

    @property
    def rtf(self) -> Optional[float]:
        return self.wall / self.sim if self.walls and self.sim else None


def short_message(messages: List[str], exc: Optional[BaseException] = None) -> str:
    text = messages[-1] if messages else (str(exc) if exc else "")
    text = re.sub(r"\s+", " ", text).strip()
    return text[:220] + ("…" if len(text) > 220 else "")


def measure(fmu: str, cfg: Config, case: str, repeats: int, budget: float, refs: Dict[str, Any]) -> Point:
    pt = Point(cfg, case)
    fn = CASES[case][1]
    for k in range(repeats):
        with pc.measuring() as log:
            try:
                out = fn(fmu, cfg.params, cfg.comm)
            except Exception as exc:  # noqa: BLE001 (initialization errors, discards)
                pt.status = "failed"
                pt.detail = short_message(log.messages, exc)
                if "initializ" in pt.detail:
                    pt.status = "init failed"
                return pt
        if log.stalled:
            pt.status = "discarded"
            pt.detail = f"step discarded at t = {log.last_time:.3f} s: {short_message(log.messages)}"
            return pt
        pt.walls.append(log.wall)
        pt.sim = out["sim"]
        if k == 0:
            if "result" in out:
                res = out["result"]
                if not pc.finite_result(res):
                    pt.status = "non-finite"
                    return pt
                e = scene_errors(res, refs[case])
                pt.error = max(e.values())
                pt.detail = f"centroid {100 * e['centroid']:.2f} %, force {100 * e['force']:.2f} %"
            else:
                pt.error, pt.detail = out["error"], out["detail"]
        if sum(pt.walls) > budget:
            break
    return pt


def reference_runs(fmu: str, ref: Config, quick: bool) -> Dict[str, Any]:
    """The converged runs of the two scenes, cached under out/benchmark_cache (keyed by the
    FMU's content and the reference parameters)."""
    import hashlib

    with open(fmu if os.path.isfile(fmu) else os.path.join(fmu, "binaries", "linux64", "TankSlosh.so"), "rb") as f:
        digest = hashlib.sha1(f.read()).hexdigest()[:10]
    os.makedirs(CACHE, exist_ok=True)
    out, walls = {}, {}
    for case in SCENE_CASES:
        key = re.sub(r"[^A-Za-z0-9.]+", "_", f"{case}_{ref.label}_{digest}")
        path = os.path.join(CACHE, key + ".csv")
        if os.path.exists(path):
            out[case] = scenes.read_csv(path)
            walls[case] = None
            continue
        print(f"reference run: {case}, {ref.label} ...", file=sys.stderr, flush=True)
        sc = scenes.scene(case)
        with pc.measuring() as log:
            res = scenes.run_scene(fmu, sc, parameters={**ref.params, "motion.velocityInputs": True},
                                   output=SCENE_OUT, progress=True)
        if log.stalled or not pc.finite_result(res) or res["time"][-1] < sc.stop_time - 1e-9:
            raise RuntimeError(f"the reference run of {case} failed: {log.messages}")
        scenes.write_csv(path, res)
        out[case], walls[case] = res, log.wall
    return {"runs": out, "walls": walls}


def explicit_probe(fmu: str, repeats: int, quick: bool) -> List[Dict[str, Any]]:
    """Explicit integrator on the lateral scene over short windows: measured stable step and
    real-time factor (wall difference of two window lengths, initialization excluded)."""
    t1, t2 = (0.02, 0.08) if quick else (0.02, 0.2)
    rows = []
    variants = [("explicit, default (c_TD = 1e4 Pa·s)", {"solver.method": 1}),
                ("explicit, bulkViscosity 1e2 Pa·s (other physics)", {"solver.method": 1, "liquid.bulkViscosity": 1e2})]
    for label, params in variants:
        walls = {t1: [], t2: []}
        steps = None
        status = "ok"
        for _ in range(repeats):
            for T in (t1, t2):
                sc = scenes.scene("lateral", stop_time=T)
                with pc.measuring() as log:
                    try:
                        res = scenes.run_scene(fmu, sc, parameters={**params, "motion.velocityInputs": True},
                                               output=["solver.steps", "centroidTank.y"])
                    except Exception as exc:  # noqa: BLE001
                        status = short_message(log.messages, exc)
                        break
                walls[T].append(log.wall)
                if T == t2:
                    steps = int(res["solver.steps"][-1])
        if status != "ok" or not walls[t2]:
            rows.append({"label": label, "status": status})
            continue
        w1, w2 = statistics.median(walls[t1]), statistics.median(walls[t2])
        rtf = max(w2 - w1, 1e-9) / (t2 - t1)
        rows.append({"label": label, "status": "ok", "dt": t2 / steps, "rtf": rtf, "window": (t1, t2),
                     "lateral_wall": rtf * 4.0, "repeats": len(walls[t2])})
    return rows


# ------------------------------------------------------------------------------------------
# Kernels and the time split
# ------------------------------------------------------------------------------------------

def target_dir() -> str:
    return os.path.join(pc.ROOT, os.environ.get("CARGO_TARGET_DIR") or "target")


def kernel_bench(mode: str) -> Optional[List[Dict[str, Any]]]:
    if mode == "skip":
        return None
    if mode == "run":
        print("cargo bench --bench element_kernels (a few minutes) ...", file=sys.stderr, flush=True)
        subprocess.run(["cargo", "bench", "--bench", "element_kernels"], cwd=pc.ROOT, check=True,
                       stdout=subprocess.DEVNULL)
    rows = []
    for path in sorted(glob.glob(os.path.join(target_dir(), "criterion", "*", "*", "*", "new", "estimates.json"))):
        parts = path.split(os.sep)
        group, fn, label = parts[-5], parts[-4], parts[-3]
        with open(path) as f:
            est = json.load(f)
        bench_json = os.path.join(os.path.dirname(path), "benchmark.json")
        flops = None
        if os.path.exists(bench_json):
            with open(bench_json) as f:
                thr = json.load(f).get("throughput") or {}
            flops = thr.get("Elements")
        ns = est["median"]["point_estimate"]
        # the mesh kernel runs several elements per call (label suffix "-<n>el"): per element
        per_call = re.search(r"-(\d+)el$", label)
        if per_call:
            ns /= int(per_call[1])
            flops = flops / int(per_call[1]) if flops else None
        rows.append({"group": group, "fn": fn, "label": label, "us": ns / 1000.0,
                     "gflops": (flops / ns) if flops else None, "flops": flops,
                     "mtime": os.path.getmtime(path)})
    return rows


def timing_split(mode: str, repeats: int) -> Optional[Dict[str, Any]]:
    if mode == "skip":
        return None
    subprocess.run(["cargo", "build", "--release", "--example", "timing"], cwd=pc.ROOT, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    exe = os.path.join(target_dir(), "release", "examples", "timing")
    runs = []
    for _ in range(max(repeats, 5)):
        text = subprocess.run([exe, *map(str, DEFAULT_MESH)], capture_output=True, text=True, check=True).stdout
        m1 = re.search(r"dofs (\d+) forces ([\d.]+) ms tangent ([\d.]+) ms lu \(nalgebra\) [\d.]+ ms lu \(blocked\) ([\d.]+) ms", text)
        m2 = re.search(r"4 s lateral: ([\d.]+) s wall, steps (\d+) newton (\d+) factorizations (\d+)", text)
        m3 = re.search(r"element forces ([\d.]+) s, contact ([\d.]+) s, tangent ([\d.]+) s, factorization ([\d.]+) s, "
                       r"solves ([\d.]+) s, force evaluations (\d+)", text)
        if not (m1 and m2 and m3):
            raise RuntimeError(f"unexpected output of the timing example:\n{text}")
        m4 = re.search(r"iteration matrix \(matrix products[^)]*\) ([\d.]+) ms", text)
        m5 = re.search(r"cholesky \(blocked\) ([\d.]+) ms, in f32 ([\d.]+) ms", text)
        m6 = re.search(r"initialization \(static solve\) ([\d.]+) s, (\d+) iterations", text)
        runs.append({"iteration_ms": float(m4[1]) if m4 else float("nan"),
                     "cholesky_ms": float(m5[1]) if m5 else float("nan"), "cholesky32_ms": float(m5[2]) if m5 else float("nan"),
                     "init_s": float(m6[1]) if m6 else float("nan"), "init_iterations": int(m6[2]) if m6 else 0,
                     "dofs": int(m1[1]), "forces_ms": float(m1[2]), "tangent_ms": float(m1[3]), "lu_ms": float(m1[4]),
                     "wall": float(m2[1]), "steps": int(m2[2]), "newton": int(m2[3]), "factorizations": int(m2[4]),
                     "element_forces": float(m3[1]), "contact": float(m3[2]), "tangent": float(m3[3]),
                     "factorization": float(m3[4]), "solves": float(m3[5]), "evals": int(m3[6])})
    # the fastest run, the one the shared host disturbed least (its parts belong together;
    # per-part medians would mix runs)
    best = dict(min(runs, key=lambda r: r["wall"]))
    best["repeats"] = len(runs)
    return best


def scene_costs(mode: str, fmu: str, repeats: int) -> Optional[List[Dict[str, Any]]]:
    """Per scene of BENCH_SCENES: the fmpy split (fastest of at least 9 runs for the short
    scenes, 3 for the 60 s one), the compiled driver on the scene's input table (minimum over
    its runs) and the model's profile of the same table (examples/timing.rs --table, the
    fastest of 3 runs)."""
    if mode == "skip":
        return None
    driver = pc.driver_command()
    subprocess.run(["cargo", "build", "--release", "--example", "timing"], cwd=pc.ROOT, check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    timing = os.path.join(target_dir(), "release", "examples", "timing")
    out = []
    for name in BENCH_SCENES:
        sc = pc.bench_scene(name)
        print(f"scene costs: {name} ({sc.stop_time:g} s) ...", file=sys.stderr, flush=True)
        short = sc.stop_time <= 20.0
        table = pc.write_table(os.path.join(CACHE, f"{name}.table"), sc, fmu, pc.SCENE_PARAMETERS)
        fs = fmpy_split(fmu, repeats, sc, min_runs=9 if short else 3)
        # the first run of a process solves for the rest state, the later ones take the kept
        # state (src/rest_state.rs): the initialization is the fastest first run of three
        # processes, the later instances' their fastest
        drv = pc.run_json(driver + ["--table", table, str(max(repeats, 5 if short else 3))])
        cold = [drv["init_s"]] + [pc.run_json(driver + ["--table", table, "1"])["init_s"] for _ in range(2)]
        drv["init_s"] = min(cold)
        prof = min((pc.run_json([timing, "--table", table]) for _ in range(3)), key=lambda r: r["wall"])
        out.append({"name": name, "scene": sc, "fmpy": fs, "driver": drv, "profile": prof,
                    "identical": fs["force_y"] == drv["force_y"] == prof["force_y"]})
    return out


def scene_cost_lines(costs: List[Dict[str, Any]]) -> List[str]:
    """The sections 'Steps and fixed costs per scene' and 'Where the time of one fmi2DoStep goes'."""
    lines = ["## Steps and fixed costs per scene", "",
             "Each scene with the default configuration and `motion.velocityInputs = true`, 10 ms communication "
             "steps, run three ways on the same inputs: through `fmpy.simulate_fmu` (every FMI call timed, the "
             "fastest run), through the compiled driver `benches/fmu_driver.c` on the scene's input table "
             "(`tankslosh.perf.write_table`; no Python; the minimum over its runs of the initialization and of the "
             "mean fmi2DoStep, each step's fmi2SetReal of the inputs included) and through `examples/timing.rs "
             "--table` (the model's profile, next section). The steps' RTF is the mean fmi2DoStep over the "
             f"communication step: the cost of a simulated second, which a long run approaches; the target is "
             f"≤ {TARGET_RTF} (issue 16, item 1). Fixed costs are paid once per run (per car): the initialization "
             "(instantiate → exitInitializationMode, the hydrostatic static solve included) and, through fmpy, "
             "fmpy's own Python work (model description, input interpolation and writes, recording) and the "
             "output reads.", "",
             "Scenes:", ""]
    for c in costs:
        lines.append(f"- `{c['name']}`: {c['scene'].title}")
    lines.append("")
    rows = []
    for c in costs:
        f, d, sim = c["fmpy"], c["driver"], c["scene"].stop_time
        init = sum(f.get(k, 0.0) for k in ("instantiate", "setupExperiment", "enterInitializationMode",
                                           "exitInitializationMode", "setReal", "setInteger", "setBoolean"))
        reads = sum(f.get(k, 0.0) for k in ("getReal", "getInteger", "getBoolean"))
        step_f = f["doStep"] / f["steps"]
        rtf_f, rtf_d = step_f / c["scene"].step, d["do_step_s"] / d["step"]
        rows.append([c["name"], f"{sim:g}", f["steps"], f"fmpy (fastest of {f['repeats']})", f"{1e3 * init:.1f}",
                     f"{1e3 * f['fmpy']:.1f}", f"{1e3 * reads:.1f}", f"{1e3 * step_f:.3f}", f"**{rtf_f:.4f}**",
                     f"{rtf_f / TARGET_RTF:.1f}×", f"{f['total']:.2f}"])
        rows.append([c["name"], f"{sim:g}", d["steps"], f"compiled driver (min of {d['runs']})",
                     f"{1e3 * d['init_s']:.1f}", "—", "—", f"{1e3 * d['do_step_s']:.3f}", f"**{rtf_d:.4f}**",
                     f"{rtf_d / TARGET_RTF:.1f}×", f"{d['init_s'] + d['do_step_s'] * d['steps']:.2f}"])
    lines += [pc.md_table(["scene", "simulated [s]", "fmi2DoStep calls", "through", "initialization [ms]",
                           "fmpy's own work [ms]", "output reads [ms]", "mean fmi2DoStep [ms]", "steps' RTF",
                           f"÷ target {TARGET_RTF}", "run total [s]"], rows), ""]
    same = all(c["identical"] for c in costs)
    worst = max(costs, key=lambda c: c["driver"]["rtf"])
    kept = ", ".join(f"{c['name']} {1e3 * c['driver']['init_kept_s']:.2f} ms" for c in costs)
    lines += ["The driver's initialization is that of a process's first instance (the fastest of three "
              "processes), which solves for the liquid's rest state. A later instance of the same "
              "configuration and initial orientation in the same process (the cars of a train of one "
              "wagon type and fill) takes the state the library kept (`src/rest_state.rs`, the same "
              f"state to the bit) and initializes in: {kept} (the driver's later runs).", ""]
    lines += [f"The last force.y of each scene is {'identical to the bit' if same else 'NOT identical'} through fmpy, "
              "the driver and timing.rs: " + ", ".join(f"{c['name']} {c['driver']['force_y']:.6g} N" for c in costs) +
              ". FMU warnings during the driver runs: " + ", ".join(f"{c['name']} {c['driver']['warnings']}" for c in costs)
              + ".", "",
              f"Without Python the steps run at RTF {min(c['driver']['rtf'] for c in costs):.4f}–"
              f"{worst['driver']['rtf']:.4f}: the target {TARGET_RTF} is missed by a factor "
              f"{min(c['driver']['rtf'] for c in costs) / TARGET_RTF:.1f}–{worst['driver']['rtf'] / TARGET_RTF:.1f} "
              f"(the {worst['name']} scene is the dearest). fmpy's per-call overhead inside fmi2DoStep is the difference "
              "of the two mean fmi2DoStep columns (ctypes, input interpolation is outside); on a shared 2-core machine "
              "both carry the other jobs' noise, which only ever adds time.", ""]
    lines += ["## Where the time of one fmi2DoStep goes", "",
              "From the model's own counters and timers (`Simulation::profile`, `integrator::Profile`: element "
              "forces and contact inside each force evaluation, the iteration matrix's assembly, its "
              "factorizations, the linear solves), read by `examples/timing.rs --table` on each scene's input table "
              "(the FMU's conversion of start values and inputs, the same run as the driver's: see the force.y "
              "check above); the fastest of 3 runs. Per fmi2DoStep = per 10 ms communication step; 'other' is the "
              "advance's wall time not in the timed parts (the integrator's vector algebra, the motion "
              "reconstruction, the outputs, the mass-matrix products). The initialization is not in these figures.",
              ""]
    rows = []
    for c in costs:
        p = c["profile"]
        n = p["communication_steps"]
        rows.append([c["name"], f"{p['steps'] / n:.2f}", f"{p['newton'] / p['steps']:.2f}", f"{p['evals'] / n:.2f}",
                     f"{p['factorizations'] / n:.3f}", f"{1e6 * p['wall'] / n:.0f}", f"{p['wall'] / (n * 0.01):.4f}"])
    lines += [pc.md_table(["scene", "internal steps per fmi2DoStep", "Newton iterations per internal step",
                           "force evaluations per fmi2DoStep", "factorizations per fmi2DoStep",
                           "µs per fmi2DoStep (timing.rs)", "steps' RTF (timing.rs)"], rows), "",
              "Per fmi2DoStep, µs and share of the advance's wall time:", ""]
    parts = [("element_forces", "element forces"), ("contact", "contact"), ("tangent", "iteration matrix assembly"),
             ("factorization", "factorization"), ("solves", "solves")]
    rows = []
    for c in costs:
        p = c["profile"]
        n, wall = p["communication_steps"], p["wall"]
        other = max(wall - sum(p[k] for k, _ in parts), 0.0)
        rows.append([c["name"]] + [f"{1e6 * p[k] / n:.0f} ({100 * p[k] / wall:.0f} %)" for k, _ in parts]
                    + [f"{1e6 * other / n:.0f} ({100 * other / wall:.0f} %)"])
    lines += [pc.md_table(["scene"] + [lab for _, lab in parts] + ["other"], rows), "",
              "Per force evaluation (µs) and the contact evaluation per boundary point (the model's contact samples; "
              "'touching': samples that penetrate a wall, counted at every communication point and averaged; the "
              "others cost only the position and the wall test):", ""]
    rows = []
    for c in costs:
        p = c["profile"]
        ev = p["evals"]
        contact_eval = p["contact"] / ev
        rows.append([c["name"], f"{1e6 * (p['element_forces'] + p['contact']) / ev:.1f}",
                     f"{1e6 * p['element_forces'] / ev:.1f}", f"{1e6 * p['element_forces'] / ev / p['elements']:.2f}",
                     f"{1e6 * contact_eval:.1f}", p["samples"], f"{p['touching_mean']:.0f}",
                     f"{1e9 * contact_eval / p['samples']:.0f}", f"{1e9 * contact_eval / max(p['touching_mean'], 1e-9):.0f}"])
    lines += [pc.md_table(["scene", "force evaluation [µs]", "elements [µs]", "per element [µs]", "contact [µs]",
                           "contact samples", "touching (mean)", "contact per sample [ns]",
                           "contact per touching sample [ns]"], rows), ""]
    mixed = next((c for c in costs if c["name"] == "mixed"), costs[-1])
    p = mixed["profile"]
    n = p["communication_steps"]
    per_step = 1e6 * p["wall"] / n
    lines += [f"At the target a step may cost 100 µs; the {mixed['name']} scene's costs {per_step:.0f} µs here, "
              f"{p['evals'] / n:.2f} force evaluations of {1e6 * (p['element_forces'] + p['contact']) / p['evals']:.0f} µs "
              f"each making {100 * (p['element_forces'] + p['contact']) / p['wall']:.0f} % of it: fewer evaluations per "
              "step (one per step at a reused Jacobian) and a cheaper evaluation (the element kernel, the contact "
              "samples that do not touch) are the levers these figures point at.", ""]
    return lines


# ------------------------------------------------------------------------------------------
# Report
# ------------------------------------------------------------------------------------------

def pareto(points: List[Point]) -> List[Point]:
    ok = sorted([p for p in points if p.status == "ok" and p.error is not None and p.wall], key=lambda p: (p.wall, p.error))
    front, best = [], math.inf
    for p in ok:
        if p.error < best:
            front.append(p)
            best = p.error
    return front


def plot(points: List[Point], path: str, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    cases = [c for c in CASES if any(p.case == c and p.status == "ok" for p in points)]
    fig, axes = plt.subplots(1, len(cases), figsize=(4.2 * len(cases), 4.2), squeeze=False)
    labels = sorted({p.config.label for p in points})
    cmap = plt.get_cmap("tab20")
    colors = {lab: cmap(i % 20) for i, lab in enumerate(labels)}
    for ax, case in zip(axes[0], cases):
        pts = [p for p in points if p.case == case and p.status == "ok" and p.error is not None and p.wall]
        for p in pts:
            ax.loglog(p.wall, max(p.error, 1e-6), "*" if p.config.is_default else "o", color=colors[p.config.label],
                      ms=12 if p.config.is_default else 6, label=p.config.label)
        front = pareto(pts)
        if front:
            ax.loglog([p.wall for p in front], [max(p.error, 1e-6) for p in front], "k--", lw=1, label="Pareto front")
            for p in front:
                ax.loglog(p.wall, max(p.error, 1e-6), "o", mfc="none", mec="k", ms=10)
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_title(case, fontsize=10)
        ax.set_xlabel("wall time of the run [s] (median)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].set_ylabel("relative error")
    handles, labs = [], []
    for ax in axes[0]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labs:
                handles.append(h)
                labs.append(lab)
    fig.legend(handles, labs, loc="lower center", ncol=min(5, len(labs)), fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0.04 + 0.035 * math.ceil(len(labs) / 5), 1, 0.95))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def report(args, machine, points, refs, ref_cfg, explicit, kernels, split, fsplit, costs, elapsed) -> str:
    g = pc.fmt_g
    lines = ["# Performance of TankSlosh (generated)", "",
             "Generated by `scripts/benchmark.py`; do not edit by hand (the `## Stability` section is written by "
             "`scripts/stress.py`). Every number below comes from the run recorded here.", "",
             *pc.machine_lines(machine),
             f"- sweep: **{'QUICK (reduced sweep, for validating the script)' if args.quick else 'full'}**; "
             f"wall time = median of up to {args.repeats} repeats of the `fmpy.simulate_fmu` call "
             f"(fewer when a point's repeats exceed {args.budget:g} s); total run time {elapsed / 60:.1f} min",
             "- FMU: " + os.path.relpath(args.fmu, pc.ROOT) if not os.path.isabs(args.fmu) else f"- FMU: {args.fmu}",
             ""]
    if machine["load_start"] != "n/a":
        try:
            load = float(machine["load_start"].split()[0])
            if load > 0.5 * machine["cpu"]["cores"]:
                lines += [f"**The machine was busy** (load {machine['load_start']} on {machine['cpu']['cores']} cores): "
                          "wall times are inflated and noisy; rerun on a quiet machine for the real figures.", ""]
        except ValueError:
            pass
    # headline
    dflt = next((p for p in points if p.config.is_default and p.case == "lateral" and p.rtf), None)
    lines += ["## Target: real-time factor of the default configuration", ""]
    if dflt:
        verdict = "meets" if dflt.rtf <= TARGET_RTF else "does NOT meet"
        lines += [f"The default configuration (mesh 1×3×2, implicit generalized-α, maxStep 0.01, quadrature 4, "
                  f"(J − 1) rule 1, 10 ms communication step) runs the paper's lateral scene (4 s) in "
                  f"**{dflt.wall:.2f} s** wall: real-time factor **{dflt.rtf:.3f}**. The target is ≤ {TARGET_RTF}: it "
                  f"{verdict} the target (a factor {dflt.rtf / TARGET_RTF:.0f} {'above' if dflt.rtf > TARGET_RTF else 'below'} it)."
                  + (" It is far from 100× faster than real time; about "
                     f"{dflt.rtf / TARGET_RTF:.0f}× of speed-up is still missing." if dflt.rtf > TARGET_RTF else ""), ""]
    if fsplit:
        lines += fmpy_split_lines(fsplit)
    if costs:
        lines += scene_cost_lines(costs)
    # sweep table
    lines += ["## Work–precision sweep", "",
              "One factor at a time around the default. Cases: " +
              "; ".join(f"`{k}`: {v[0]}" for k, v in CASES.items()) + ".", "",
              f"Reference of the scenes (the converged run of the same model): **{ref_cfg.label}**, implicit, "
              "rule 1 — the finest mesh and smallest step affordable in a quick run (the full sweep uses a finer "
              "one). Its wall time: " +
              ", ".join(f"{c} {g(refs['walls'][c])} s" if refs["walls"][c] else f"{c} (cached)" for c in SCENE_CASES) + ".", "",
              "Error: (a) relative to theory; (b) max of the centroid and force RMS errors relative to the reference's RMS.",
              "RTF = wall / simulated time. `n` = repeats. Communication step 10 ms, or maxStep when longer "
              "(the internal step never exceeds the communication step); such runs are compared at their own points.", ""]
    rows = []
    for p in points:
        rows.append([p.config.label, p.case, p.status if p.status == "ok" else f"**{p.status}**",
                     f"{100 * p.error:.3g} %" if p.error is not None else "—", p.detail.replace("|", "/"),
                     g(p.wall), len(p.walls) or "—", g(p.sim), g(p.rtf)])
    lines += [pc.md_table(["configuration", "case", "status", "error", "detail", "wall [s]", "n", "simulated [s]", "RTF"], rows), ""]
    lines += ["Pareto front (no other point is both faster and more accurate), per case:", ""]
    for case in CASES:
        front = pareto([p for p in points if p.case == case])
        if front:
            lines.append(f"- `{case}`: " + " → ".join(f"{p.config.label} ({g(p.wall)} s, {100 * p.error:.2g} %)" for p in front))
    lines += ["", f"![error against wall time]({os.path.basename(PNG)})", ""]
    failed = sorted({(p.config.label, p.status, p.detail) for p in points if p.status != "ok"})
    if failed:
        lines += ["Failed configurations (as the FMU reports them):", ""]
        for lab, st, det in failed:
            lines.append(f"- {lab}: {st}: {det}")
        lines.append("")
    # explicit
    lines += ["## Explicit integrator (solver.method 1)", ""]
    for e in explicit:
        if e["status"] != "ok":
            lines.append(f"- {e['label']}: failed: {e['status']}")
        else:
            lines.append(f"- {e['label']}: measured stable step **{e['dt']:.3g} s** "
                         f"({0.01 / e['dt']:.0f} internal steps per 10 ms), real-time factor **{e['rtf']:.3g}** "
                         f"(wall difference of the lateral scene over {e['window'][0]:g} s and {e['window'][1]:g} s, "
                         f"median of {e['repeats']}); the 4 s lateral scene would take ≈ {e['lateral_wall']:.0f} s.")
    lines += ["", "With the default bulk viscosity c_TD = 1e4 Pa·s the explicit stable step is set by the viscous "
              "(diffusive) limit Δt ~ ρ h_eff² / c of the finest resolved length h_eff, not by the acoustic limit "
              "h_eff / √(k/ρ): compare the two lines. It is therefore far slower than the implicit integrator and is "
              "not swept over the five cases. The second line changes the physics (less damping of the penalty's "
              "pressure waves) and only shows where the limit comes from.", ""]
    # kernels
    lines += ["## Element kernels (criterion, `cargo bench --bench element_kernels`)", ""]
    if kernels:
        cpu = machine["cpu"]
        pk = pc.peak_flops(cpu)
        lines += [f"Peak assumption: {cpu['ghz']:.2f} GHz × {pk['per_cycle']} flops/cycle ({pk['isa']}) = "
                  f"**{pk['core']:.0f} GFLOP/s per core**, {pk['machine']:.0f} GFLOP/s for the {cpu['cores']} cores "
                  f"(CPU flags: {', '.join(cpu['simd'])}; the clock is /proc/cpuinfo's, turbo ignored). "
                  f"The crate is compiled for the x86-64 baseline (no `target-cpu`), i.e. SSE2 without FMA "
                  f"({pk['sse2_core']:.1f} GFLOP/s per core) for the loop code; the matrix products (mesh force kernel, "
                  f"iteration matrix, Cholesky and LU updates) run in matrixmultiply's kernels, which pick AVX2/FMA at run time. "
                  f"The kernels run on one core. "
                  "Flop counts are the bench's own estimates (see benches/element_kernels.rs).", ""]
        krows = []
        for k in kernels:
            gf = k["gflops"]
            krows.append([k["group"], k["fn"], k["label"], f"{k['us']:.1f}", g(gf),
                          f"{100 * gf / pk['core']:.2f} %" if gf else "—",
                          f"{100 * gf / pk['sse2_core']:.1f} %" if gf else "—"])
        lines += [pc.md_table(["kernel", "variant", "quadrature-rule", "µs / element (median)", "GFLOP/s",
                               "of core peak", "of SSE2 peak"], krows), ""]
        q4 = {(k["group"], k["fn"]): k for k in kernels if k["label"] == "q4-Full"}
        mesh = next((k for k in kernels if k["group"] == "internal_force" and k["fn"] == "mesh"
                     and k["label"].startswith("q4-Full")), None)
        if mesh:
            verdict = ("meets it" if mesh["us"] <= KERNEL_TARGET_US else
                       f"misses it by a factor {mesh['us'] / KERNEL_TARGET_US:.2f}")
            lines += [f"Against Project Chrono's ChElementHexaANCF_3843 internal force, {CHRONO_US} µs per "
                      "element (quoted from issue 16, measured there on this machine class with -O3 "
                      "-march=native on one thread; not measured here): the mesh force kernel's "
                      f"{mesh['us']:.2f} µs is {mesh['us'] / CHRONO_US:.2f}× Chrono's; the target ≤ 0.5× Chrono "
                      f"= {KERNEL_TARGET_US} µs: it {verdict}.", ""]
        if ("internal_force", "fast") in q4 and ("tangent", "fast") in q4:
            f, t = q4[("internal_force", "fast")], q4[("tangent", "fast")]
            if mesh:
                lines += [f"Default (quadrature 4, rule 1), the force as `Model::forces` runs it (all elements in "
                          f"one call, `element::batched_mesh`): {mesh['us']:.1f} µs per element "
                          f"({g(mesh['gflops'])} GFLOP/s, {100 * mesh['gflops'] / pk['core']:.1f} % of peak); the element "
                          f"kernel point by point (`fluid::internal_forces`, the 'fast' rows):"]
            lines += [f"Default (quadrature 4, rule 1): internal force {f['us']:.1f} µs ({g(f['gflops'])} GFLOP/s, "
                      f"{100 * f['gflops'] / pk['core']:.1f} % of peak), full tangent (loop kernel, the reference) "
                      f"{t['us']:.0f} µs ({g(t['gflops'])} GFLOP/s, {100 * t['gflops'] / pk['core']:.1f} % of peak) per element."]
            it = q4.get(("iteration_matrix", "products"))
            if it:
                lines += [f"The Newton iterations' matrix (lean tangent by matrix products, what a Jacobian refresh "
                          f"costs per element): {it['us']:.0f} µs ({g(it['gflops'])} GFLOP/s, "
                          f"{100 * it['gflops'] / pk['core']:.1f} % of peak)."]
            lines += [""]
    else:
        lines += ["(not run: `--bench skip`)", ""]
    # split
    lines += ["## Time split of a typical run (`cargo run --release --example timing -- 1 3 2`)", ""]
    if split:
        parts = ["element_forces", "contact", "tangent", "factorization", "solves"]
        total = split["wall"]
        rest = total - sum(split[k] for k in parts)
        srows = [[k.replace("_", " "), f"{split[k]:.3f}", f"{100 * split[k] / total:.1f} %"] for k in parts]
        srows.append(["other (integrator, assembly, motion, outputs)", f"{max(rest, 0.0):.3f}",
                      f"{100 * max(rest, 0.0) / total:.1f} %"])
        lines += [f"Default mesh 1×3×2 ({split['dofs']} dofs), 4 s lateral run in the Rust API (no FMU; the static "
                  f"solve of the initialization excluded from the wall time and the counters): {total:.3f} s wall (RTF {total / 4:.3f}), {split['steps']:.0f} steps, "
                  f"{split['newton']:.0f} Newton iterations ({split['newton'] / split['steps']:.1f} per step), "
                  f"{split['factorizations']:.0f} factorizations, {split['evals']:.0f} force evaluations; "
                  f"the fastest of {split['repeats']} runs. Per call: forces {split['forces_ms']:.3f} ms, iteration matrix "
                  f"(matrix products: what a Jacobian refresh assembles) {split['iteration_ms']:.3f} ms, its factorization "
                  f"(Cholesky of the symmetric part in f32, what the implicit steps use) {split['cholesky32_ms']:.3f} ms "
                  f"(in f64 {split['cholesky_ms']:.3f} ms, blocked LU {split['lu_ms']:.3f} ms), full tangent (loop kernel, "
                  f"the reference) {split['tangent_ms']:.3f} ms. The initialization's static solve (not in the split): "
                  f"{split['init_s']:.3f} s, {split['init_iterations']:.0f} iterations.", "",
                  pc.md_table(["part", "time [s]", "share"], srows), ""]
        per_step = total / split["steps"]
        lines += [f"A typical step costs {1000 * per_step:.2f} ms; the RTF target 0.01 at a 10 ms step needs ≤ 0.1 ms per step.", ""]
    else:
        lines += ["(not run: `--timing skip`)", ""]
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="reduced sweep and cheaper reference (script validation)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--budget", type=float, default=90.0, help="stop repeating a point after this many seconds")
    ap.add_argument("--fmu", default=scenes.default_fmu_path())
    ap.add_argument("--bench", choices=["run", "reuse", "skip"], default="run",
                    help="cargo bench: run it, reuse target/criterion from an earlier run, or skip")
    ap.add_argument("--timing", choices=["run", "skip"], default="run")
    ap.add_argument("--scenes", choices=["run", "skip"], default="run",
                    help="steps-only and fixed costs per scene (fmpy, compiled driver, model profile)")
    ap.add_argument("--cases", nargs="*", default=None, help=f"subset of {list(CASES)}")
    ap.add_argument("--doc", default=DOC)
    args = ap.parse_args(argv)
    import fmpy
    from tqdm import tqdm

    started = time.time()
    machine = pc.machine_info()
    unzip = fmpy.extract(args.fmu)
    cases = args.cases or list(CASES)
    ref_cfg = reference_config(args.quick)
    refs = reference_runs(unzip, ref_cfg, args.quick) if any(c in SCENE_CASES for c in cases) else {"runs": {}, "walls": {}}
    points = []
    cfgs = configs(args.quick)
    jobs = [(c, k) for c in cfgs for k in cases]
    failed_init = set()
    for cfg, case in tqdm(jobs, desc="sweep", file=sys.stderr):
        if cfg.label in failed_init:  # initialization does not depend on the case
            p = next(p for p in points if p.config.label == cfg.label)
            points.append(Point(cfg, case, status=p.status, detail=p.detail))
            continue
        p = measure(unzip, cfg, case, args.repeats, args.budget, refs["runs"])
        if p.status == "init failed":
            failed_init.add(cfg.label)
        points.append(p)
        tqdm.write(f"{cfg.label:32s} {case:13s} {p.status:11s} err {pc.fmt_g(p.error)} wall {pc.fmt_g(p.wall)} "
                   f"rtf {pc.fmt_g(p.rtf)} {p.detail[:80]}", file=sys.stderr)
    explicit = explicit_probe(unzip, args.repeats, args.quick)
    kernels = kernel_bench(args.bench)
    split = timing_split(args.timing, args.repeats)
    fsplit = fmpy_split(unzip, args.repeats) if "lateral" in cases else None
    costs = scene_costs(args.scenes, unzip, args.repeats)
    machine["load_end"] = pc.loadavg()
    text = report(args, machine, points, refs, ref_cfg, explicit, kernels, split, fsplit, costs,
                  time.time() - started)
    pre, sections = pc.split_sections(text)
    # rewrite everything but keep the sections other scripts write
    keep = pc.kept_sections(args.doc, KEPT_SECTIONS)
    body = pre.rstrip() + "\n\n" + "".join(f"## {t}\n{b.rstrip()}\n\n" for t, b in sections + keep)
    os.makedirs(os.path.dirname(args.doc), exist_ok=True)
    with open(args.doc, "w") as f:
        f.write(body.rstrip() + "\n")
    plot(points, os.path.join(os.path.dirname(args.doc), os.path.basename(PNG)),
         f"TankSlosh work–precision ({'quick' if args.quick else 'full'} sweep, {machine['date']}, load {machine['load_start']})")
    print(f"wrote {args.doc} and {os.path.join(os.path.dirname(args.doc), os.path.basename(PNG))}")


if __name__ == "__main__":
    main()
