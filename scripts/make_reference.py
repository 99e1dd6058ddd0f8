#!/usr/bin/env python3
"""(Re)generates the reference CSVs of the regression test tests/test_paper_scenes.py.

Runs the paper's two scenes (scripts/scenes.py) through the built FMU with ``fmpy.simulate_fmu``
and the run settings at the top of tests/test_paper_scenes.py (imported from there, so the
test and its references cannot drift apart), and writes

    tests/reference/<scene>.csv    time and the compared columns (%.17g: exact doubles)
    tests/reference/<scene>.json   the settings of the run (stop time, step, every parameter's
                                   value), which the test checks, and provenance (commit,
                                   date, machine, fmpy version, FMU GUID)

Usage:  .venv/bin/python scripts/make_reference.py [--fmu PATH] [scene ...]

Only regenerate when a change of the results is intended, and say why in the commit.
"""

import argparse
import datetime
import importlib.util
import json
import os
import platform
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

import scenes  # noqa: E402


def load_test_module():
    path = os.path.join(ROOT, "tests", "test_paper_scenes.py")
    spec = importlib.util.spec_from_file_location("test_paper_scenes", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def git_commit():
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                                check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True, check=True).stdout.strip()
        return commit + ("+uncommitted changes" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenes", nargs="*", metavar="scene",
                        help=f"scenes to regenerate: {', '.join(scenes.PAPER_SCENES)} (default: both)")
    parser.add_argument("--fmu", default=scenes.default_fmu_path(), help="the FMU (default: %(default)s)")
    args = parser.parse_args(argv)
    args.scenes = args.scenes or list(scenes.PAPER_SCENES)
    unknown = [s for s in args.scenes if s not in scenes.PAPER_SCENES]
    if unknown:
        parser.error(f"unknown scene(s) {', '.join(unknown)}; choose from {', '.join(scenes.PAPER_SCENES)}")

    import fmpy

    if not os.path.isfile(args.fmu):
        sys.exit(f"FMU not found: {args.fmu}: build it with scripts/build_fmu.sh")
    test = load_test_module()
    md = fmpy.read_model_description(args.fmu)
    os.makedirs(test.REFERENCE_DIR, exist_ok=True)
    for name in args.scenes:
        sc, step = test.run_settings(name)
        t0 = time.perf_counter()
        result = test.run(args.fmu, name)
        wall = time.perf_counter() - t0
        csv_path, meta_path = test.reference_paths(name)
        scenes.write_csv(csv_path, result)
        meta = {
            "scene": name,
            "description": sc.title,
            "source": sc.source,
            "stop_time": sc.stop_time,
            "step": step,
            "reference_every": test.REFERENCE_EVERY,
            "parameters": test.effective_parameters(md, test.PARAMETERS),
            "columns": list(result.dtype.names),
            "made_by": "scripts/make_reference.py",
            "commit": git_commit(),
            "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "machine": f"{platform.machine()} {platform.processor() or ''} {platform.system()} {platform.release()}".strip(),
            "python": platform.python_version(),
            "fmpy": fmpy.__version__,
            "fmu_guid": md.guid,
            "wall_time_s": round(wall, 3),
        }
        with open(meta_path, "w") as f:
            json.dump(meta, f, indent=2, ensure_ascii=False)
            f.write("\n")
        print(f"{name}: {result.size} rows, {wall:.1f} s wall -> {os.path.relpath(csv_path, ROOT)}")


if __name__ == "__main__":
    main()
