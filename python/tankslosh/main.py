"""The main job: runs the paper's two scenes (:data:`tankslosh.motion.SCENES`) through TankSlosh.fmu with
``fmpy.simulate_fmu``, prints a summary and writes, for each scene,

    out/<scene>.csv            time and every output of the FMU
    out/<scene>_centroid.png   liquid centroid shift against time (tank frame)
    out/<scene>_force.png      force of the liquid on the tank (world frame)
    out/<scene>_moment.png     its moment about the tank origin (world frame)
    out/<scene>_t<T>s.png      the liquid in the tank at T = 1/4, 1/2, 3/4 and all of the run:
                               axial, side and top view (tankslosh.render)
    out/<scene>.gif            the same views animated over the run
    out/vtk/<scene>/           the FMU's VTK snapshots (ParaView: liquid.pvd and tank.vtu)
    out/summary.txt            the printed summary

and then the axle-load analysis of the longitudinal scene (tankslosh.loads, with the same
--fmu, --out, --stop-time and --param; its failure fails the job).

Usage:  .venv/bin/tankslosh-main [--fmu PATH] [--out DIR] [--scene NAME ...]
                                   [--step S] [--stop-time S] [--param NAME=VALUE ...]
                                   [--no-frames] [--no-gif]
(`bash scripts/main.sh` sets up the environment, builds the FMU and runs this.)
"""

import argparse
import os
import sys
import time

import numpy as np

from . import loads, motion, render
from .fmu import REPO_ROOT, default_fmu_path, parse_params, run_scene, summary, write_csv
from .variables import AXES, CENTROID_TANK, FORCE, MOMENT


def plot(result, sc, columns, labels, ylabel, title, path, relative=False):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = result["time"]
    fig, axes = plt.subplots(len(columns), 1, sharex=True, figsize=(8, 2.2 * len(columns) + 0.8))
    for ax, col, label in zip(np.atleast_1d(axes), columns, labels):
        y = np.asarray(result[col], dtype=float)
        if relative:
            y = y - y[0]
        ax.plot(t, y, lw=1.2)
        ax.set_ylabel(f"{label}\n{ylabel}")
        ax.grid(True, alpha=0.3)
    np.atleast_1d(axes)[-1].set_xlabel("time [s]")
    fig.suptitle(f"{title}\n{sc.title}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def run(fmu, sc, parameters, step, out_dir, vtk_dir=None):
    """Runs one scene (with the FMU's VTK output into vtk_dir unless None), writes its CSV and
    plots; returns the result and the wall time of the run."""
    if vtk_dir is not None:  # the FMU writes its VTK snapshots during the same run
        parameters = {**parameters, **render.vtk_parameters(vtk_dir, render.default_interval(sc))}
        render.clear_series(vtk_dir)
    t0 = time.perf_counter()
    result = run_scene(fmu, sc, parameters=parameters, step=step, progress=True)
    wall = time.perf_counter() - t0
    write_csv(os.path.join(out_dir, f"{sc.name}.csv"), result, fmt="%.10g")
    names = result.dtype.names
    if all(c in names for c in CENTROID_TANK):
        plot(result, sc, CENTROID_TANK, ["Δx (along the tank)", "Δy (lateral)", "Δz (vertical)"], "[m]",
             "Liquid centroid shift from its initial position, tank frame",
             os.path.join(out_dir, f"{sc.name}_centroid.png"), relative=True)
    if all(c in names for c in FORCE):
        plot(result, sc, FORCE, ["Fx (track)", "Fy (lateral)", "Fz (up)"], "[N]",
             "Force of the liquid on the tank, world frame", os.path.join(out_dir, f"{sc.name}_force.png"))
    if all(c in names for c in MOMENT):
        plot(result, sc, MOMENT, ["Mx (roll)", "My (pitch)", "Mz (yaw)"], "[N·m]",
             "Moment of the liquid on the tank about the tank origin, world frame",
             os.path.join(out_dir, f"{sc.name}_moment.png"))
    return result, wall


def format_summary(sc, result, wall):
    s = summary(result)
    lines = [sc.title, f"  source: {sc.source}",
             f"  wall time {wall:.1f} s for {sc.stop_time:g} s simulated (real-time factor {wall / sc.stop_time:.3g})"]
    if "liquid.mass" in s:
        lines.append(f"  liquid mass                       {s['liquid.mass']:12.1f} kg")
    labels = {"x": "longitudinal", "y": "lateral", "z": "vertical"}
    for a in AXES:
        key = f"max |ΔcentroidTank.{a}|"
        if key in s:
            lines.append(f"  peak {labels[a]:>12} centroid shift  {s[key]:12.4f} m   (tank frame, from t = 0)")
    for a in AXES:
        key, dkey = f"max |force.{a}|", f"max |Δforce.{a}|"
        if key in s:
            lines.append(f"  peak |force.{a}|                   {s[key]:12.4g} N   (dynamic part {s[dkey]:.4g} N)")
    for a in AXES:
        key, dkey = f"max |moment.{a}|", f"max |Δmoment.{a}|"
        if key in s:
            lines.append(f"  peak |moment.{a}|                  {s[key]:12.4g} N.m (dynamic part {s[dkey]:.4g} N.m)")
    if "max |liquid.volumeError|" in s:
        lines.append(f"  max |volume error|                {s['max |liquid.volumeError|']:12.3e}")
    if "min liquid.minJacobian" in s:
        lines.append(f"  min J                             {s['min liquid.minJacobian']:12.4f}")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description="Runs the paper's scenes through TankSlosh.fmu.")
    parser.add_argument("--fmu", default=default_fmu_path(), help="the FMU (default: %(default)s)")
    parser.add_argument("--out", default=os.path.join(REPO_ROOT or os.getcwd(), "out"), help="output folder (default: %(default)s)")
    parser.add_argument("--scene", action="append", choices=list(motion.SCENES),
                        help="scene to run (repeatable; default: the paper's two)")
    parser.add_argument("--step", type=float, help="communication step [s] (default: the scene's, 0.01)")
    parser.add_argument("--stop-time", type=float, help="shorter or longer runs [s] (default: the paper's)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="FMU parameter, e.g. --param mesh.nx=4 --param motion.velocityInputs=true")
    parser.add_argument("--no-frames", action="store_true",
                        help="no VTK snapshots and no pictures of the liquid")
    parser.add_argument("--no-gif", action="store_true", help="pictures, but no animated GIF")
    args = parser.parse_args(argv)

    if not os.path.isfile(args.fmu):
        sys.exit(f"FMU not found: {args.fmu}: build it with `bash scripts/build_fmu.sh`")
    parameters = parse_params(args.param)
    os.makedirs(args.out, exist_ok=True)

    texts = []
    for name in args.scene or motion.PAPER_SCENES:
        sc = motion.scene(name)
        if args.stop_time is not None:
            sc = sc.with_(stop_time=args.stop_time)
        print(f"running {sc.title} ...", flush=True)
        vtk_dir = None if args.no_frames else os.path.join(args.out, "vtk", sc.name)
        try:
            result, wall = run(args.fmu, sc, parameters, args.step, args.out, vtk_dir)
        except Exception as e:  # fmpy raises FMICallException; the FMU's message is logged above
            sys.exit(f"{sc.name}: the run through {args.fmu} failed: {e}")
        if vtk_dir is not None:
            frames = render.render_series(vtk_dir, None, args.out, sc.name, title=sc.title, gif=not args.no_gif)
            print("  pictures: " + ", ".join(os.path.basename(f) for f in frames), flush=True)
        text = format_summary(sc, result, wall)
        print(text, flush=True)
        texts.append(text)
    header = "TankSlosh main job" + (f" (parameters {parameters})" if parameters else "")
    with open(os.path.join(args.out, "summary.txt"), "w") as f:
        f.write(header + "\n\n" + "\n\n".join(texts) + "\n")
    run_axle_load(args)
    print(f"\nwritten to {os.path.relpath(args.out)}/: " + ", ".join(sorted(os.listdir(args.out))))


def run_axle_load(args):
    """The axle-load analysis (tankslosh.loads) with this job's --fmu, --out, --stop-time and
    --param; a failure of it fails the main job."""
    command = ["--fmu", args.fmu, "--out", args.out]
    if args.stop_time is not None:
        command += ["--stop-time", str(args.stop_time)]
    for item in args.param:
        command += ["--param", item]
    print("\nrunning tankslosh-axle-load " + " ".join(os.path.relpath(c) if os.path.isabs(c) else c for c in command)
          + " ...", flush=True)
    status = loads.main(command)
    if status != 0:
        sys.exit(f"tankslosh-axle-load failed (exit code {status}): the main job fails with it")


if __name__ == "__main__":
    main()
