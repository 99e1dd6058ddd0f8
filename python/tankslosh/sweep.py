"""Parameter studies on Dask: many independent runs of the FMU (load cases over fill levels,
liquids, braking levels, speeds, curves), one row of results per case.

A case is a dict:

    {"name": "fill 2.1, decel 1.5",            # optional; made from the inputs otherwise
     "scene": "braking",                       # a name of tankslosh.motion.FACTORIES ...
     "scene_args": {"decel": 1.5, "stop_time": 10.0},
     "parameters": {"fill.height": 2.1},       # FMU start values
     "car": {"tare_mass": 24000.0}}            # optional TankCar fields for the axle loads

(``"scene"`` may also be a :class:`~tankslosh.motion.Scene` of the user's own; it travels to
the workers with cloudpickle). :func:`grid` builds the cross product of value lists.

:func:`run_case` runs one case (:func:`tankslosh.fmu.guarded_run`: a refused parameter, a
refused step or any exception is the row's ``status`` and ``error``, never an exception) and
returns its row: the inputs, the peak and RMS outputs, the axle-load transfer
(:func:`tankslosh.loads.transfer_ratios`), the run time and the status. :func:`sweep` maps
:func:`run_case` over the cases on a ``dask.distributed`` client: a LocalCluster with one
single-threaded worker process per core by default, or a running scheduler by address
(``tcp://host:8786``), with a progress bar; the rows come back in the order of the cases. The
FMU's bytes are scattered to the workers once, and each worker process extracts them once
(cached by their SHA-256), so a remote cluster needs no shared file system. A case computes
the same numbers wherever it runs, so a row equals :func:`run_case` run alone, to the bit
(only ``wall`` and ``worker`` differ).

:func:`write_table` writes the rows as Parquet and CSV; :func:`plot` draws one output over one
input, a line per value of another. Command line: ``tankslosh-sweep`` (see ``--help``).
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import math
import os
import shutil
import sys
import tempfile
import time
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence

import numpy as np

from . import loads, motion
from .fmu import REPO_ROOT, guarded_run, locate_fmu, parse_params, parse_value
from .motion import Scene
from .variables import CENTROID_TANK, FORCE, MOMENT

#: The outputs every case records.
RECORD = loads.LOAD_OUTPUTS + ["liquid.minJacobian", "contact.maxPenetration"]
#: Columns of a row that depend on where and when the case ran, not on the case.
RUN_COLUMNS = ("wall", "worker")


# --------------------------------------------------------------------------------------------
# Cases
# --------------------------------------------------------------------------------------------

def grid(scene: Any, parameters: Optional[Mapping[str, Sequence[Any]]] = None,
         scene_args: Optional[Mapping[str, Sequence[Any]]] = None, fixed_parameters: Optional[Mapping[str, Any]] = None,
         fixed_scene_args: Optional[Mapping[str, Any]] = None, car: Optional[Mapping[str, Any]] = None) -> List[Dict]:
    """The cross product of value lists of FMU parameters and scene arguments, as cases (the
    last key varies fastest); ``fixed_*`` are the same in every case."""
    parameters, scene_args = dict(parameters or {}), dict(scene_args or {})
    keys = [("p", k) for k in parameters] + [("s", k) for k in scene_args]
    values = list(parameters.values()) + list(scene_args.values())
    cases = []
    for combo in itertools.product(*values) if values else [()]:
        p, s = dict(fixed_parameters or {}), dict(fixed_scene_args or {})
        for (kind, key), value in zip(keys, combo):
            (p if kind == "p" else s)[key] = value
        case = {"scene": scene, "scene_args": s, "parameters": p}
        if car:
            case["car"] = dict(car)
        cases.append(case)
    return cases


def case_name(case: Mapping[str, Any]) -> str:
    """The case's name, or one made from its scene and inputs."""
    if case.get("name"):
        return str(case["name"])
    scene = case.get("scene")
    label = scene if isinstance(scene, str) else getattr(scene, "name", "scene")
    inputs = {**case.get("scene_args", {}), **case.get("parameters", {})}
    return label + "".join(f" {k}={v}" for k, v in inputs.items())


def scene_of(case: Mapping[str, Any]) -> Scene:
    """The case's scene: a Scene as is, or built from a factory name and ``scene_args``."""
    scene = case.get("scene")
    if isinstance(scene, Scene):
        return scene.with_(**case.get("scene_args", {})) if case.get("scene_args") else scene
    return motion.make(scene, **case.get("scene_args", {}))


# --------------------------------------------------------------------------------------------
# One case
# --------------------------------------------------------------------------------------------

#: Per process: SHA-256 of an FMU's bytes -> its extracted folder (one extraction per worker).
_EXTRACTED: Dict[str, str] = {}


def extracted(fmu_bytes: bytes, digest: Optional[str] = None) -> str:
    """The folder this process extracted these FMU bytes to, extracting them on first use."""
    import fmpy

    digest = digest or hashlib.sha256(fmu_bytes).hexdigest()
    folder = _EXTRACTED.get(digest)
    if folder is None or not os.path.isdir(folder):
        scratch = tempfile.mkdtemp(prefix="tankslosh-fmu-")
        path = os.path.join(scratch, "TankSlosh.fmu")
        with open(path, "wb") as f:
            f.write(fmu_bytes)
        folder = fmpy.extract(path, unzipdir=os.path.join(scratch, "unzipped"))
        os.remove(path)
        _EXTRACTED[digest] = folder
    return folder


def extraction_count() -> int:
    """How many FMUs this process has extracted (one per distinct FMU: what the tests check)."""
    return len(_EXTRACTED)


def _peaks(res: np.ndarray) -> Dict[str, float]:
    """Peak |value| and RMS of the dynamic part (value − value at t = 0) of the forces and
    moments, peak centroid shifts (tank frame)."""
    out: Dict[str, float] = {}
    for col in FORCE + MOMENT:
        y = np.asarray(res[col], dtype=float)
        out[f"{col}.peak"] = float(np.max(np.abs(y)))
        out[f"{col}.rms_dynamic"] = float(np.sqrt(np.mean((y - y[0]) ** 2)))
    for col in CENTROID_TANK:
        y = np.asarray(res[col], dtype=float)
        out[f"{col}.shift_peak"] = float(np.max(np.abs(y - y[0])))
    out["liquid.mass"] = float(res["liquid.mass"][0])
    out["liquid.volumeError.peak"] = float(np.max(np.abs(res["liquid.volumeError"])))
    out["liquid.minJacobian.min"] = float(np.min(res["liquid.minJacobian"]))
    out["contact.maxPenetration.peak"] = float(np.max(res["contact.maxPenetration"]))
    return out


def run_case(case: Mapping[str, Any], fmu: Any = None, digest: Optional[str] = None,
             index: Optional[int] = None) -> Dict[str, Any]:
    """Runs one case and returns its row (a flat dict). ``fmu``: the FMU's bytes (extracted
    once per process, see :func:`extracted`), or a path (default: :func:`locate_fmu`). Never
    raises for a failing case: the row's ``status`` says what happened ('ok', 'init failed'
    for refused parameters, 'discard'/'error'/'fatal' for a refused step, 'non-finite',
    'exception') and ``error`` why."""
    row: Dict[str, Any] = {"case": case_name(case)}
    if index is not None:
        row["index"] = index
    row["scene"] = case["scene"] if isinstance(case.get("scene"), str) else getattr(case.get("scene"), "name", "")
    for key, value in case.get("scene_args", {}).items():
        row[key] = value
    for key, value in case.get("parameters", {}).items():
        row[key] = value
    row.update(status="ok", error="", t_end=math.nan)
    start = time.perf_counter()
    try:
        if fmu is None or isinstance(fmu, str):
            path = locate_fmu(fmu)
            folder = path if os.path.isdir(path) else extracted(open(path, "rb").read())
        else:
            folder = extracted(fmu, digest)
        sc = scene_of(case)
        r = guarded_run(folder, sc, case.get("parameters", {}), record=RECORD, progress=False)
        row["t_end"] = float(r["t_end"]) if r["t_end"] is not None else math.nan
        if not r["finite"]:
            row.update(status="non-finite", error=f"non-finite output at t = {r['nonfinite_at']} s")
        elif r["status"] != "ok":
            row.update(status=r["status"], error=" ".join(str(r.get("error", "")).split()))
        else:
            res = r["result"]
            row.update(_peaks(res))
            car = loads.TankCar(**case.get("car", {}))
            if "gravity" in case.get("parameters", {}):
                car.gravity = float(case["parameters"]["gravity"])
            ratios = loads.transfer_ratios(loads.loads_from_result(car, res, sc))
            for key in ("dP/P", "front_rear", "left_right", "dQ/Q"):
                row[key] = ratios[key]
                row[f"{key}.time"] = float(res["time"][ratios[f"{key}.index"]])
    except Exception as exc:  # noqa: BLE001  (a failed case is a row, never a lost sweep)
        row.update(status="exception", error=f"{type(exc).__name__}: {exc}")
    row["wall"] = time.perf_counter() - start
    row["worker"] = f"{os.uname().nodename}:{os.getpid()}"
    return row


# --------------------------------------------------------------------------------------------
# The sweep
# --------------------------------------------------------------------------------------------

def local_client(workers: Optional[int] = None):
    """A dask.distributed Client on a LocalCluster: ``workers`` single-threaded worker
    processes (default: one per core), no dashboard (several sweeps may run side by side)."""
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    return Client(cluster)


def sweep(cases: Sequence[Mapping[str, Any]], fmu: Optional[str] = None, client=None, scheduler: Optional[str] = None,
          workers: Optional[int] = None, progress: bool = True):
    """Runs every case on a dask.distributed client and returns a pandas DataFrame, one row per
    case in the order given.

    client:    an existing Client (kept open); else ``scheduler`` (an address such as
               ``tcp://host:8786``) is connected to, else a LocalCluster of ``workers``
               processes is started and shut down afterwards
    fmu:       the FMU (default: :func:`locate_fmu`); its bytes are sent to the workers
    progress:  a progress bar over the cases

    A worker that dies while running a case (the FMU crashing the process) makes that case a
    row with status 'worker died'."""
    import pandas as pd
    from dask.distributed import Client, as_completed

    path = locate_fmu(fmu)
    with open(path, "rb") as f:
        blob = f.read()
    digest = hashlib.sha256(blob).hexdigest()
    own = client is None
    if own:
        client = Client(scheduler) if scheduler else local_client(workers)
    try:
        fmu_future = client.scatter(blob, broadcast=True)
        futures = [client.submit(run_case, dict(case), fmu_future, digest, i, pure=False, retries=0)
                   for i, case in enumerate(cases)]
        index_of = {f.key: i for i, f in enumerate(futures)}
        rows: List[Optional[Dict[str, Any]]] = [None] * len(futures)
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(futures), desc="sweep", unit="case", file=sys.stderr)
        for future in as_completed(futures):
            i = index_of[future.key]
            try:
                rows[i] = future.result()
            except Exception as exc:  # noqa: BLE001  (the worker died: a row, not a lost sweep)
                rows[i] = {"case": case_name(cases[i]), "index": i, "status": "worker died",
                           "error": f"{type(exc).__name__}: {exc}"}
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
    finally:
        if own:
            cluster = getattr(client, "cluster", None)
            client.close()
            if cluster is not None:
                cluster.close()
    return pd.DataFrame(rows)


def run_serial(cases: Sequence[Mapping[str, Any]], fmu: Optional[str] = None, progress: bool = False):
    """The same table as :func:`sweep`, the cases run one after the other in this process
    (the reference a sweep must reproduce, and the serial baseline of the scaling figure)."""
    import pandas as pd

    path = locate_fmu(fmu)
    with open(path, "rb") as f:
        blob = f.read()
    digest = hashlib.sha256(blob).hexdigest()
    cases = list(cases)
    if progress:
        from tqdm import tqdm

        cases_iter = tqdm(cases, desc="serial", unit="case", file=sys.stderr)
    else:
        cases_iter = cases
    return pd.DataFrame([run_case(dict(c), blob, digest, i) for i, c in enumerate(cases_iter)])


def write_table(frame, prefix: str) -> List[str]:
    """Writes the rows as ``<prefix>.parquet`` and ``<prefix>.csv``; returns the paths."""
    os.makedirs(os.path.dirname(os.path.abspath(prefix)), exist_ok=True)
    paths = [prefix + ".parquet", prefix + ".csv"]
    frame.to_parquet(paths[0], index=False)
    frame.to_csv(paths[1], index=False, float_format="%.17g")
    return paths


def plot(frame, path: str, x: str, y: str = "dP/P", color: Optional[str] = None, title: str = "") -> None:
    """One output ``y`` over the input ``x``, a line per value of ``color``; failed cases are
    marked at the bottom of the axes with a cross."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5))
    ok = frame[frame["status"] == "ok"]
    groups = [(None, ok)] if not color else list(ok.groupby(color))
    scale = 100.0 if y in ("dP/P", "front_rear", "left_right", "dQ/Q") else 1.0
    for value, g in groups:
        g = g.sort_values(x)
        ax.plot(g[x], scale * g[y], "o-", label=None if value is None else f"{color} = {value:g}"
                if isinstance(value, (int, float)) else f"{color} = {value}")
    failed = frame[frame["status"] != "ok"]
    if len(failed) and x in failed:
        ax.plot(failed[x], np.full(len(failed), ax.get_ylim()[0]), "x", color="red", label="failed case")
    ax.set_xlabel(x)
    ax.set_ylabel(f"{y} [%]" if scale == 100.0 else y)
    ax.grid(True, alpha=0.4)
    if color or len(failed):
        ax.legend(fontsize=8)
    ax.set_title(title or f"{y} over {x}", fontsize=10)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------

def _grid_option(items: Iterable[str]) -> Dict[str, List[Any]]:
    """``NAME=v1,v2,...`` options -> {NAME: [values]}."""
    out: Dict[str, List[Any]] = {}
    for item in items or ():
        name, sep, values = item.partition("=")
        if not sep or not values:
            raise SystemExit(f"--grid {item!r}: expected NAME=VALUE,VALUE,...")
        out[name.strip()] = [parse_value(v) for v in values.split(",")]
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description="A parameter study with TankSlosh.fmu on dask.distributed: the cross product of --grid "
                    "values, one row per case (inputs, peak and RMS outputs, axle-load transfer, run time, "
                    "status) into Parquet and CSV, and a plot.",
        epilog="Example: tankslosh-sweep --scene braking --grid fill.height=0.7,1.4,2.1 --grid decel=0.5,1,1.5 "
               "--set stop_time=10 --plot-x decel --plot-color fill.height")
    p.add_argument("--scene", default="braking", choices=sorted(motion.FACTORIES),
                   help="the scene of every case (default %(default)s)")
    p.add_argument("--grid", action="append", default=[], metavar="NAME=V1,V2,...",
                   help="values of one input (repeatable): an argument of the scene's factory (e.g. decel, "
                        "speed, stop_time) or else an FMU parameter (e.g. fill.height, liquid.density)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="an input with one value in every case (same naming as --grid)")
    p.add_argument("--cases", default=None, metavar="FILE.json",
                   help="a list of cases instead of the grid: [{\"scene\": ..., \"scene_args\": {...}, "
                        "\"parameters\": {...}}, ...]")
    p.add_argument("--fmu", default=None, help="the FMU (default: $TANKSLOSH_FMU or the build's)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a running dask scheduler, e.g. tcp://host:8786 (default: a LocalCluster)")
    p.add_argument("--workers", type=int, default=None, help="LocalCluster worker processes (default: cores)")
    p.add_argument("--out", default=os.path.join(REPO_ROOT or os.getcwd(), "out", "sweep"),
                   help="prefix of the output files (default %(default)s)")
    p.add_argument("--plot-x", default=None, help="input on the plot's x axis (default: the first --grid name)")
    p.add_argument("--plot-color", default=None, help="input with one line per value (default: the second --grid name)")
    p.add_argument("--plot-y", default="dP/P", help="output plotted (default %(default)s: peak bogie-load transfer)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)

    if args.cases:
        import json

        with open(args.cases) as f:
            cases = json.load(f)
        varied = []
    else:
        import inspect

        factory_args = set(inspect.signature(motion.FACTORIES[args.scene]).parameters)
        values = _grid_option(args.grid)
        fixed = parse_params(args.set)
        cases = grid(args.scene,
                     parameters={k: v for k, v in values.items() if k not in factory_args},
                     scene_args={k: v for k, v in values.items() if k in factory_args},
                     fixed_parameters={k: v for k, v in fixed.items() if k not in factory_args},
                     fixed_scene_args={k: v for k, v in fixed.items() if k in factory_args})
        varied = list(values)
    started = time.perf_counter()
    frame = sweep(cases, fmu=args.fmu, scheduler=args.scheduler, workers=args.workers,
                  progress=not args.no_progress)
    wall = time.perf_counter() - started
    paths = write_table(frame, args.out)
    x = args.plot_x or (varied[0] if varied else None)
    color = args.plot_color or (varied[1] if len(varied) > 1 else None)
    if x is not None and x in frame.columns and args.plot_y in frame.columns:
        plot(frame, args.out + ".png", x, args.plot_y, color,
             title=f"{args.scene}: {args.plot_y} over {x} ({len(frame)} cases)")
        paths.append(args.out + ".png")
    failed = int((frame["status"] != "ok").sum())
    print(f"{len(frame)} cases in {wall:.1f} s ({60 * len(frame) / wall:.1f} cases/min), {failed} failed; "
          f"wrote {', '.join(os.path.relpath(q) for q in paths)}")
    for _, row in frame[frame["status"] != "ok"].iterrows():
        print(f"  {row['case']}: {row['status']}: {row.get('error', '')}")
    return 0


def cleanup_extractions() -> None:
    """Removes this process's extracted FMUs (workers' folders go with their temp dirs)."""
    for folder in list(_EXTRACTED.values()):
        shutil.rmtree(os.path.dirname(folder), ignore_errors=True)
    _EXTRACTED.clear()


if __name__ == "__main__":
    sys.exit(main())
