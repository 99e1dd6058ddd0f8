"""Model-independent speed measurements of TankSlosh → the "Kernels, band factorization and
compiled driver" section of docs/performance.md. Self-contained (standard library
only), so that it does not depend on the other scripts' layout.

It measures, on this machine and with the load average recorded beside them:

1. the mesh force kernel per element at 4³ points on both paths of its per-point algebra
   (the AVX2/FMA path the model runs where the CPU has it, and the portable one) and the
   element iteration matrix at 4³ points on the detected path and, with TANKSLOSH_KERNEL=portable,
   on the portable one: `cargo bench --bench element_kernels`, the minimum over several runs of
   criterion's median;
2. the Newton iteration matrix's factorization, band against dense Cholesky, with the
   assembly time and the memory of each, on meshes of growing size:
   `cargo bench --bench factorization`;
3. the FMU through the compiled driver benches/fmu_driver.c (scripts/build_driver.sh): the
   lateral paper scene's initialization and mean fmi2DoStep time, without Python;
4. the contact evaluation per boundary point: the contact part of the force evaluations of
   the 4 s lateral run of `examples/timing.rs --json` (the model's own timer) over the
   evaluations and the contact samples, and over the samples touching a wall (counted at
   every communication point).

The kernel table puts Project Chrono's ChElementHexaANCF_3843 internal force beside ours:
7.95 µs per element as issue 16 quotes it (measured there on this machine class, -O3
-march=native, one thread); it is not measured here.

Usage: python3 scripts/kernel_report.py [--runs N] [--meshes 1x3x2 4x4x4 ...] [--doc PATH]
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
if not os.path.isabs(TARGET):
    TARGET = os.path.join(ROOT, TARGET)
TITLE = "Kernels, band factorization and compiled driver"
MESHES = ["1x1x1", "1x3x2", "2x2x2", "2x3x2", "3x3x3", "4x4x4", "2x6x4", "8x4x4", "6x6x6", "8x8x8"]
CHRONO_US = 7.95  # Chrono's ChElementHexaANCF_3843 internal force per element, quoted from issue 16
TARGET_US = 4.0  # the issue's kernel target: <= 0.5x Chrono
KERNEL_ELEMENTS = 6  # elements per call of the mesh-kernel bench


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def machine() -> str:
    model, flags = platform.processor() or "unknown CPU", []
    try:
        with open("/proc/cpuinfo") as f:
            info = f.read()
        model = re.search(r"model name\s*:\s*(.*)", info).group(1).strip()
        flags = re.search(r"flags\s*:\s*(.*)", info).group(1).split()
    except (OSError, AttributeError):
        pass
    simd = ", ".join(x for x in ["sse2", "avx", "avx2", "fma", "avx512f"] if x in flags)
    return f"{model}, {os.cpu_count()} logical cores (SIMD: {simd})"


def run(cmd, env=None) -> str:
    full_env = dict(os.environ, **(env or {}))
    return subprocess.run(["nice"] + cmd, cwd=ROOT, env=full_env, check=True,
                          capture_output=True, text=True).stdout


def criterion_median(*parts: str) -> float:
    """Criterion's median estimate of the last run of a benchmark [s]."""
    path = os.path.join(TARGET, "criterion", *parts, "new", "estimates.json")
    with open(path) as f:
        return json.load(f)["median"]["point_estimate"] * 1e-9


def kernels(runs: int) -> dict:
    """Minimum over `runs` of criterion's medians, per element [µs]: the mesh kernel on each
    path, the iteration matrix on the detected and (TANKSLOSH_KERNEL=portable) portable path."""
    best = {}
    filt = "internal_force/mesh|iteration_matrix/products/q4-Full$"
    for _ in range(runs):
        for env_path in ["default", "portable"]:
            run(["cargo", "bench", "--bench", "element_kernels", "--", filt],
                env={"TANKSLOSH_KERNEL": env_path})
            found = {f"iteration {env_path}": criterion_median("iteration_matrix", "products",
                                                               "q4-Full")}
            if env_path == "default":
                for label in ["mesh", "mesh-portable", "mesh-avx2", "mesh-avx2fma"]:
                    found[label] = criterion_median("internal_force", label,
                                                    "q4-Full-6el") / KERNEL_ELEMENTS
            for key, v in found.items():
                best[key] = min(best.get(key, float("inf")), v * 1e6)
    return best


def factorization(meshes) -> list:
    out = run(["cargo", "bench", "--bench", "factorization", "--"] + list(meshes))
    return [json.loads(line) for line in out.splitlines() if line.startswith("{")]


def driver(runs: int) -> dict:
    """The driver's timing line on the default path, and the largest difference of the
    force.y trace of each other path from the portable one, relative to its swing."""
    cmd = subprocess.run(["nice", "bash", "scripts/build_driver.sh"], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout.strip().splitlines()[-1].split()
    out = json.loads(run(cmd + [str(runs)]).strip().splitlines()[-1])
    traces = {}
    for path in ["portable", "default", "fma"]:
        text = run(cmd + ["1"], env={"TANKSLOSH_KERNEL": path, "FMU_DRIVER_TRACE": "1"})
        traces[path] = [float(line.split()[1]) for line in text.splitlines()
                        if not line.startswith("{")]
    # larger meshes: the initialization (static solve, band factorization) and 10 steps
    out["meshes"] = []
    for mesh in ["2x3x2", "3x3x3", "4x4x4"]:
        line = run(cmd + ["1", "0.1", "0.01"] + mesh.split("x")).strip().splitlines()[-1]
        out["meshes"].append(dict(json.loads(line), mesh=mesh))
    ref = traces["portable"]
    swing = max(ref) - min(ref)
    out["trace_swing"] = swing
    for path in ["default", "fma"]:
        out[f"trace_{path}"] = max(abs(a - b) for a, b in zip(traces[path], ref)) / swing
    return out


def contact(runs: int) -> dict:
    """The 4 s lateral run of examples/timing.rs (default mesh), the fastest of `runs`: the
    contact time per force evaluation, the samples and the mean count touching a wall."""
    run(["cargo", "build", "--release", "--example", "timing"])
    exe = os.path.join(TARGET, "release", "examples", "timing")
    best = min((json.loads(run([exe, "1", "3", "2", "--json"]).strip().splitlines()[-1])
                for _ in range(runs)), key=lambda r: r["wall"])
    per_eval = best["contact"] / best["evals"]
    return {"per_eval_us": per_eval * 1e6, "samples": best["samples"], "touching": best["touching_mean"],
            "per_sample_us": per_eval * 1e6 / best["samples"],
            "per_touching_us": per_eval * 1e6 / best["touching_mean"], "evals": best["evals"]}


def ms(x) -> str:
    return f"{x * 1e3:.3g}"


def mb(x) -> str:
    return f"{x / 1e6:.3g}"


def section(k: dict, rows: list, drv: dict, con: dict, runs: int, loads, commit: str) -> str:
    verdict = "met" if k["mesh"] <= TARGET_US else f"missed by a factor {k['mesh'] / TARGET_US:.2f}"
    lines = [
        f"Generated by `scripts/kernel_report.py` (standard library only; "
        f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC, git commit {commit}).",
        "",
        f"- machine: {machine()}",
        f"- load average (1, 5, 15 min) at start: {loads[0]}; at end: {loads[1]} — the machine's "
        "cores are shared, so every time is the minimum over repeated runs and still carries "
        "the noise of the other work.",
        "- these measure the kernels, the linear algebra and the FMU's call path, not the "
        "default scenes' physics (which is being changed).",
        "",
        f"### Element kernels at 4³ points (minimum over {runs} runs of criterion's median)",
        "",
        "The mesh kernel's per-point algebra is compiled three ways and chosen once per process "
        "(`element::batched_mesh::KernelPath`): portable (the x86-64 baseline, SSE2), AVX2 "
        "(the default where the CPU has AVX2 and FMA: the same operations in the same order, "
        "so the portable path's numbers to the bit) and AVX2 with fused multiply-adds "
        "(`TANKSLOSH_KERNEL=fma`; within 1e-13 of the portable path per evaluation, tested). "
        "`TANKSLOSH_KERNEL=portable` forces the portable path. The iteration matrix's point "
        "loop is dispatched the same way without fused operations (identical numbers); its "
        "products and the mesh kernel's run in matrixmultiply, which picks its SIMD kernels "
        "itself.",
        "",
        "Chrono's figure is the one issue 16 quotes (ChElementHexaANCF_3843's internal force, "
        "measured there on this machine class with -O3 -march=native, one thread): it is not "
        "measured here. The target is ≤ 0.5× Chrono's.",
        "",
        "| kernel | path | µs / element | target | Chrono ChElementHexaANCF_3843 (quoted from issue 16, not measured here) | ours / Chrono |",
        "|---|---|---|---|---|---|",
        f"| mesh force kernel (6 elements per call) | default (AVX2) | **{k['mesh']:.2f}** "
        f"| ≤ {TARGET_US} | {CHRONO_US} | **{k['mesh'] / CHRONO_US:.2f}×** |",
        f"| mesh force kernel | AVX2, selected explicitly | {k['mesh-avx2']:.2f} | | | {k['mesh-avx2'] / CHRONO_US:.2f}× |",
        f"| mesh force kernel | AVX2 + FMA | {k['mesh-avx2fma']:.2f} | | | {k['mesh-avx2fma'] / CHRONO_US:.2f}× |",
        f"| mesh force kernel | portable (SSE2; the code before dispatch) | {k['mesh-portable']:.2f} | | "
        f"| {k['mesh-portable'] / CHRONO_US:.2f}× |",
        f"| element iteration matrix (products) | default (AVX2) | {k['iteration default']:.1f} | | | |",
        f"| element iteration matrix (products) | portable | {k['iteration portable']:.1f} | | | |",
        "",
        f"The default kernel is {k['mesh'] / CHRONO_US:.2f}× Chrono's: the target ≤ 0.5× "
        f"({TARGET_US} µs) is {verdict}.",
        "",
        "Contact evaluation per boundary point, beside it (the contact part of the force "
        f"evaluations of the 4 s lateral run of `examples/timing.rs`, the model's own timer, the "
        f"fastest of {runs} runs: {con['evals']} evaluations; 'touching': the samples that "
        "penetrate a wall, counted at every communication point and averaged — the others cost "
        "only their position and the wall test):",
        "",
        "| contact part of a force evaluation | contact samples | touching (mean) | µs per sample | µs per touching sample |",
        "|---|---|---|---|---|",
        f"| {con['per_eval_us']:.1f} µs | {con['samples']} | {con['touching']:.0f} | "
        f"{con['per_sample_us']:.3f} | {con['per_touching_us']:.3f} |",
        "",
        "### Newton iteration matrix: band against dense Cholesky (`cargo bench --bench factorization`)",
        "",
        "The matrices `Model::iteration_matrix` assembles at the reference state: the implicit "
        "step's (c_M = 0.9, c_K = 2.7e-5, c_C = 5.4e-3, factorized in f32 as the integrator does) "
        "and the static solve's (c_M = c_K = 1 with the shear stiffness, f64). n: unknowns; b: "
        "half-bandwidth (the mesh's node numbering: 12 ((ny+1)(nz+1) + nz + 2) − 1). "
        "`Factorization::new` takes the band factor when (b + 32)/n < 0.7 (column 'chosen'). "
        "Memory: the factor's bytes; the dense matrix this bench assembles is n² · 8 bytes either "
        "way (the model itself assembles straight into band storage, in its own node order, "
        "where (b + 32) < 0.5 n: `Model::newton_matrix`, docs/performance.md 'Scaling with the "
        "mesh'). 'diff': largest solution difference band − dense relative to the largest entry "
        "(f32: the single-precision rounding of both).",
        "",
        "| mesh | elements | matrix | n | b | (b+32)/n | chosen | assembly ms | dense factor ms | "
        "band factor ms | dense solve ms | band solve ms | dense factor MB | band factor MB | "
        "assembled matrix MB | diff |",
        "|" + "---|" * 16,
    ]
    for r in rows:
        dense = "dense_s" in r
        cells = [
            r["mesh"], r["elements"], f"{r['matrix']} ({'f32' if r['single'] else 'f64'})",
            r["n"], r["bandwidth"], f"{(r['bandwidth'] + 32) / r['n']:.2f}",
            "band" if r["band_chosen"] else "dense", ms(r["assembly_s"]),
            ms(r["dense_s"]) if dense else "—", ms(r["band_s"]),
            ms(r["dense_solve_s"]) if dense else "—", ms(r["band_solve_s"]),
            mb(r["dense_bytes"]) if dense else "—", mb(r["band_bytes"]), mb(r["matrix_bytes"]),
            f"{r['band_vs_dense']:.1e}" if dense else "—",
        ]
        lines.append("| " + " | ".join(str(c) for c in cells) + " |")
    lines += [
        "",
        "Beyond the crossover the dense assembly (`Model::iteration_matrix` returns an n × n "
        "DMatrix, zeroed and scanned for its band at every refresh) costs more time than the band "
        "factorization and all of the memory: assembling into the band layout directly (or the "
        "element matrices into a block-sparse one) is the next step; model.rs and the "
        "integrator are not changed here.",
        "",
        "### The FMU through the compiled driver (benches/fmu_driver.c, no Python)",
        "",
        f"Lateral paper scene (default configuration, tank.y = 0.1 sin(π t), tank.vy = 0.1 π at "
        f"initialization, {drv['stop_time']:g} s at {drv['step'] * 1e3:g} ms steps), {drv['runs']} "
        "runs of one process: the first run's initialization, which solves for the rest state, the "
        "fastest of the later runs' (they take the state the library kept, `src/rest_state.rs`), "
        "the fastest run's steps:",
        "",
        "| instantiate → exitInitializationMode: first run | later runs | mean fmi2DoStep | steps' RTF | force.y at the end |",
        "|---|---|---|---|---|",
        f"| {drv['init_s'] * 1e3:.2f} ms | {drv['init_kept_s'] * 1e3:.2f} ms | {drv['do_step_s'] * 1e3:.3f} ms "
        f"| {drv['rtf']:.4f} | {drv['force_y']:.6g} N |",
        "",
        "Larger meshes, the same scene for 0.1 s (one run each: the initialization, whose "
        "static solve factorizes with the band Cholesky from 2×2×2 on, and 10 steps):",
        "",
        "| mesh | instantiate → exitInitializationMode | mean fmi2DoStep | steps' RTF |",
        "|---|---|---|---|",
    ] + [
        f"| {m['mesh']} | {m['init_s']:.3g} s | {m['do_step_s'] * 1e3:.3g} ms | {m['rtf']:.3g} |"
        for m in drv["meshes"]
    ] + [
        "",
        f"force.y over the run against the portable path (largest difference / swing of "
        f"{drv['trace_swing'] / 1e3:.0f} kN): default (AVX2) {drv['trace_default']:.1e}, "
        f"AVX2 + FMA {drv['trace_fma']:.1e}. The fused path's round-off differences grow over "
        "the run past the 1e-3 of tests/test_paper_scenes.py, which is why it is not the "
        "default.",
    ]
    return "\n".join(lines)


def write_section(path: str, title: str, body: str) -> None:
    """Replaces the `## title` section of the file (up to the next `## ` heading), or appends it."""
    with open(path) as f:
        text = f.read()
    block = f"## {title}\n\n{body}\n"
    pattern = re.compile(rf"^## {re.escape(title)}\n.*?(?=^## |\Z)", re.S | re.M)
    if pattern.search(text):
        text = pattern.sub(lambda _: block + "\n", text, count=1).rstrip("\n") + "\n"
    else:
        text = text.rstrip("\n") + "\n\n" + block
    with open(path, "w") as f:
        f.write(text)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--meshes", nargs="*", default=MESHES)
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "performance.md"))
    args = ap.parse_args()
    commit = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=ROOT,
                            capture_output=True, text=True).stdout.strip()
    start = load()
    k = kernels(args.runs)
    rows = factorization(args.meshes)
    drv = driver(args.runs)
    con = contact(args.runs)
    body = section(k, rows, drv, con, args.runs, (start, load()), commit)
    write_section(args.doc, TITLE, body)
    print(body)
    print(f"wrote the '{TITLE}' section of {args.doc}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
