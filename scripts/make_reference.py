"""(Re)generates the reference CSVs of the regression test tests/test_paper_scenes.py.

Runs the paper's two scenes through the built FMU with ``fmpy.simulate_fmu`` and the run
settings of tankslosh.regression (which the test uses too, so the test and its references
cannot drift apart), and writes

    tests/reference/<scene>.csv    time and the compared columns (%.17g: exact doubles)
    tests/reference/<scene>.json   the settings of the run (stop time, step, every parameter's
                                   value), which the test checks, and provenance (commit,
                                   date, machine, fmpy version, FMU GUID)

Usage:  .venv/bin/python scripts/make_reference.py [--fmu PATH] [scene ...]

Only regenerate when a change of the results is intended, and say why in the commit.
"""

import argparse
import datetime
import json
import os
import platform
import sys
import time

import tankslosh as ts
from tankslosh import regression
from tankslosh.perf import ROOT, git_commit


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenes", nargs="*", metavar="scene",
                        help=f"scenes to regenerate: {', '.join(ts.PAPER_SCENES)} (default: both)")
    parser.add_argument("--fmu", default=ts.default_fmu_path(), help="the FMU (default: %(default)s)")
    args = parser.parse_args(argv)
    args.scenes = args.scenes or list(ts.PAPER_SCENES)
    unknown = [s for s in args.scenes if s not in ts.PAPER_SCENES]
    if unknown:
        parser.error(f"unknown scene(s) {', '.join(unknown)}; choose from {', '.join(ts.PAPER_SCENES)}")

    import fmpy

    if not os.path.isfile(args.fmu):
        sys.exit(f"FMU not found: {args.fmu}: build it with scripts/build_fmu.sh")
    md = fmpy.read_model_description(args.fmu)
    os.makedirs(regression.REFERENCE_DIR, exist_ok=True)
    for name in args.scenes:
        sc, step = regression.run_settings(name)
        t0 = time.perf_counter()
        result = regression.run(args.fmu, name)
        wall = time.perf_counter() - t0
        csv_path, meta_path = regression.reference_paths(name)
        ts.write_csv(csv_path, result)
        meta = {
            "scene": name,
            "description": sc.title,
            "source": sc.source,
            "stop_time": sc.stop_time,
            "step": step,
            "reference_every": regression.REFERENCE_EVERY,
            "parameters": regression.effective_parameters(md, regression.PARAMETERS),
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
