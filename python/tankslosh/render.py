"""Pictures of the liquid in the tank, like figures 3-5 of Shi, Wang & Wu (2018): for chosen
times, one PNG with three orthographic views of the liquid inside the outline of the tank,

    axial view  (y-z: looking along the tank axis, from its front end, x > 0),
    side view   (x-z: from the right-hand side, y < 0),
    top view    (x-y: from above),

all in the TANK frame (the frame the FMU writes its VTK files in, see README "VTK output"),
drawn from the `.vtu` snapshots TankSlosh.fmu writes when `vtk.directory` is set. The
liquid is drawn as its outer boundary (the faces of the sampled hexahedra that belong to one
cell only: walls, ends and free surface), painted back to front and coloured by the penalty
pressure p = -k(J - 1) (one colour scale for all frames of a series: its 0.5 to 99.5
percentiles); the dashed line is the free surface at rest (snapshot 0). Optionally an
animated GIF of the whole series (matplotlib's Pillow writer).

Usage:
    .venv/bin/tankslosh-render --scene lateral --times 1 2 3 4 --out out/frames
    .venv/bin/tankslosh-render --scene longitudinal --param mesh.nx=4 --gif
    .venv/bin/tankslosh-render --from-vtk out/vtk/lateral --times 2 4 --out out
        (render an existing series without running the FMU)

Running a scene writes its VTK series to <out>/vtk/<scene>/ (ParaView: open liquid.pvd and
tank.vtu there).
"""

from __future__ import annotations

import argparse
import os
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import motion
from .fmu import REPO_ROOT, default_fmu_path, parse_params, run_scene

#: Files of a series (src/output/series.rs).
COLLECTION_FILE = "liquid.pvd"
TANK_FILE = "tank.vtu"

#: VTK_HEXAHEDRON faces (corner numbers), each counter-clockwise seen from outside.
HEX_FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])

#: The views: (name, horizontal axis, vertical axis, depth axis, viewer on the + side of depth)
VIEWS = (
    ("axial view (from the front, x > 0)", 1, 2, 0, True),
    ("side view (from y < 0)", 0, 2, 1, False),
    ("top view (from above)", 0, 1, 2, True),
)
AXIS_NAMES = ("x", "y", "z")


# --------------------------------------------------------------------------------------------
# Reading the FMU's VTK output
# --------------------------------------------------------------------------------------------

@dataclass
class Liquid:
    """One snapshot: tank-frame points, hexahedra and point data."""
    time: float
    points: np.ndarray            # (n, 3) tank frame [m]
    hexahedra: np.ndarray         # (m, 8) point numbers, VTK order
    point_data: Dict[str, np.ndarray]
    field_data: Dict[str, np.ndarray]

    @property
    def pressure(self) -> np.ndarray:
        return self.point_data["pressure"]


def read_collection(pvd_path: str) -> List[Tuple[float, str]]:
    """(time, absolute path) of every snapshot of a ParaView .pvd collection, in file order."""
    root = ET.parse(pvd_path).getroot()
    base = os.path.dirname(os.path.abspath(pvd_path))
    out = []
    for ds in root.iter("DataSet"):
        out.append((float(ds.attrib["timestep"]), os.path.join(base, ds.attrib["file"])))
    return out


def read_liquid(path: str, time: Optional[float] = None) -> Liquid:
    """Reads a liquid snapshot with meshio."""
    import meshio

    mesh = meshio.read(path)
    hexes = [c.data for c in mesh.cells if c.type == "hexahedron"]
    if not hexes:
        raise ValueError(f"{path}: no hexahedra")
    field = {k: np.asarray(v) for k, v in mesh.field_data.items()}
    if time is None:
        time = float(np.ravel(field.get("TimeValue", [np.nan]))[0])
    return Liquid(time=time, points=np.asarray(mesh.points, dtype=float), hexahedra=np.vstack(hexes),
                  point_data={k: np.asarray(v) for k, v in mesh.point_data.items()}, field_data=field)


@dataclass
class TankOutline:
    """The tank's inner surface: radius R, cylinder half length, head depth a."""
    radius: float
    half_length: float
    head_depth: float

    def profile(self, n: int = 181) -> Tuple[np.ndarray, np.ndarray]:
        """Closed outline in a plane through the axis: (x, r) with r from -R to R."""
        r = self.radius * np.sin(np.linspace(-0.5 * np.pi, 0.5 * np.pi, n))
        head = self.head_depth * np.sqrt(np.clip(1.0 - (r / self.radius) ** 2, 0.0, 1.0))
        x_front = self.half_length + head
        x = np.concatenate([x_front, -x_front[::-1], x_front[:1]])
        rr = np.concatenate([r, r[::-1], r[:1]])
        return x, rr


def read_tank(path: str) -> TankOutline:
    """The tank outline from the FMU's tank.vtu (tank frame): R is the largest distance from
    the axis, the cylinder ends where the points at that distance end, the heads beyond."""
    import meshio

    p = np.asarray(meshio.read(path).points, dtype=float)
    rho = np.hypot(p[:, 1], p[:, 2])
    radius = float(rho.max())
    on_cylinder = rho > radius * (1.0 - 1e-9)
    half = float(np.abs(p[on_cylinder, 0]).max())
    head = float(np.abs(p[:, 0]).max()) - half
    return TankOutline(radius=radius, half_length=half, head_depth=max(head, 0.0))


def boundary_faces(hexahedra: np.ndarray) -> np.ndarray:
    """The faces (k, 4) of a conforming hexahedral mesh that belong to one cell only."""
    faces = hexahedra[:, HEX_FACES].reshape(-1, 4)
    keys = np.sort(faces, axis=1)
    _, first, counts = np.unique(keys, axis=0, return_index=True, return_counts=True)
    return faces[first[counts == 1]]


def mesh_volume(points: np.ndarray, hexahedra: np.ndarray) -> float:
    """Sum of the volumes of trilinear hexahedra (2x2x2 Gauss rule: exact for them) [m^3]."""
    corners = points[hexahedra]                         # (m, 8, 3)
    offsets = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                        [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], dtype=float)
    g = 0.5 / np.sqrt(3.0)
    total = 0.0
    for u in (0.5 - g, 0.5 + g):
        for v in (0.5 - g, 0.5 + g):
            for w in (0.5 - g, 0.5 + g):
                t = np.array([u, v, w])
                f = np.where(offsets > 0.5, t, 1.0 - t)  # (8, 3) 1D factors
                s = np.where(offsets > 0.5, 1.0, -1.0)   # their derivatives
                d = np.stack([s[:, 0] * f[:, 1] * f[:, 2], f[:, 0] * s[:, 1] * f[:, 2],
                              f[:, 0] * f[:, 1] * s[:, 2]], axis=1)  # (8, 3) dN/d(u,v,w)
                jac = np.einsum("mki,kj->mij", corners, d)
                total += 0.125 * np.linalg.det(jac).sum()
    return float(total)


# --------------------------------------------------------------------------------------------
# Pictures
# --------------------------------------------------------------------------------------------

def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def draw_frame(fig, liquid: Liquid, tank: TankOutline, faces: np.ndarray, rest_level: Optional[float],
               pressure_range: Tuple[float, float], title: str):
    """Draws the three views of one snapshot into a figure (cleared first)."""
    from matplotlib.collections import PolyCollection
    from matplotlib import cm, colors

    fig.clear()
    norm = colors.Normalize(vmin=pressure_range[0] / 1e3, vmax=pressure_range[1] / 1e3)
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    grid = fig.add_gridspec(2, 3, width_ratios=[1.0, 2.5, 0.05], height_ratios=[1, 1], wspace=0.08, hspace=0.15)
    axes = [fig.add_subplot(grid[:, 0]), fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, 1])]
    cax = fig.add_subplot(grid[:, 2])
    p = liquid.points
    face_pressure = liquid.pressure[faces].mean(axis=1) / 1e3
    R, h, a = tank.radius, tank.half_length, tank.head_depth
    xo, ro = tank.profile()
    for ax, (name, hor, ver, depth, viewer_plus) in zip(axes, VIEWS):
        order = np.argsort(p[faces, depth].mean(axis=1))
        if not viewer_plus:
            order = order[::-1]
        polygons = p[faces[order]][:, :, [hor, ver]]
        ax.add_collection(PolyCollection(polygons, facecolors=cmap(norm(face_pressure[order])),
                                         edgecolors="k", linewidths=0.15, alpha=1.0))
        if hor == 1:  # axial: the circle
            th = np.linspace(0, 2 * np.pi, 361)
            ax.plot(R * np.cos(th), R * np.sin(th), "k-", lw=1.2)
            ax.set_xlim(-1.1 * R, 1.1 * R)
        else:
            ax.plot(xo, ro, "k-", lw=1.2)
            ax.set_xlim(-1.04 * (h + a), 1.04 * (h + a))
        ax.set_ylim(-1.1 * R, 1.1 * R)
        if rest_level is not None and ver == 2:
            ax.axhline(rest_level, color="0.4", ls="--", lw=0.8)
        ax.set_aspect("equal")
        ax.set_xlabel(f"{AXIS_NAMES[hor]} [m] (tank frame)")
        ax.set_ylabel(f"{AXIS_NAMES[ver]} [m]")
        ax.set_title(name, fontsize=9)
        ax.grid(True, alpha=0.2)
    sm = cm.ScalarMappable(norm=norm, cmap=cmap)
    fig.colorbar(sm, cax=cax, label="pressure -k(J-1) [kPa]", extend="both")
    fig.suptitle(title, fontsize=10)


def rest_level_of(entries: Sequence[Tuple[float, str]]) -> Optional[float]:
    """Highest tank-frame z of the first snapshot: the free surface at rest."""
    if not entries:
        return None
    return float(read_liquid(entries[0][1], entries[0][0]).points[:, 2].max())


def pick(entries: Sequence[Tuple[float, str]], times: Sequence[float]) -> List[Tuple[float, str]]:
    """The snapshot nearest to each requested time."""
    ts = np.array([t for t, _ in entries])
    return [entries[int(np.argmin(np.abs(ts - t)))] for t in times]


def render_series(vtk_dir: str, times: Optional[Sequence[float]], out_dir: str, prefix: str,
                  title: str = "", gif: bool = False, progress: bool = True, dpi: int = 110,
                  max_gif_frames: int = 120) -> List[str]:
    """Renders the snapshots nearest to `times` (default: a quarter, half, three quarters and
    the end of the series) of the series in `vtk_dir` to <out_dir>/<prefix>_t<time>s.png, and
    with `gif` the whole series (at most `max_gif_frames` frames) to <out_dir>/<prefix>.gif.
    Returns the paths written."""
    plt = _pyplot()
    entries = read_collection(os.path.join(vtk_dir, COLLECTION_FILE))
    if not entries:
        raise ValueError(f"{vtk_dir}: the series is empty")
    tank = read_tank(os.path.join(vtk_dir, TANK_FILE))
    end = entries[-1][0]
    if not times:
        times = [end * f for f in (0.25, 0.5, 0.75, 1.0)]
    chosen = pick(entries, times)
    gif_entries = list(entries[:: max(1, int(np.ceil(len(entries) / max_gif_frames)))]) if gif else []
    liquids = {}
    for t, path in chosen + gif_entries:
        if path not in liquids:
            liquids[path] = read_liquid(path, t)
    first = next(iter(liquids.values()))
    faces = boundary_faces(first.hexahedra)
    rest = rest_level_of(entries)
    # colour range shared by all frames: 0.5 and 99.5 percentiles of the pressure (a few
    # points of a strongly distorted coarse mesh have |J - 1| of several per cent)
    pressures = np.concatenate([liq.pressure for liq in liquids.values()])
    low, high = np.percentile(pressures, [0.5, 99.5])
    prange = (min(0.0, float(low)), float(max(high, low + 1.0)))
    os.makedirs(out_dir, exist_ok=True)
    written = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(chosen) + len(gif_entries), desc=f"{prefix} frames", unit="frame", delay=2.0,
                   leave=False, file=sys.stderr)
    fig = plt.figure(figsize=(12, 4.8), layout="constrained")
    heading = (title + "\n") if title else ""
    for t, path in chosen:
        liq = liquids[path]
        draw_frame(fig, liq, tank, faces, rest, prange, f"{heading}t = {t:.2f} s (liquid in the tank frame)")
        out = os.path.join(out_dir, f"{prefix}_t{t:06.2f}s.png")
        fig.savefig(out, dpi=dpi)
        written.append(out)
        if bar:
            bar.update(1)
    if gif_entries:
        try:
            from matplotlib.animation import FuncAnimation, PillowWriter
        except ImportError:  # pragma: no cover - matplotlib without animation support
            PillowWriter = None
        if PillowWriter is not None and PillowWriter.isAvailable():
            def frame(i):
                t, path = gif_entries[i]
                draw_frame(fig, liquids[path], tank, faces, rest, prange, f"{heading}t = {t:.2f} s (tank frame)")
                if bar:
                    bar.update(1)
                return []

            out = os.path.join(out_dir, f"{prefix}.gif")
            duration = max(end, 1e-9)
            fps = max(2, min(25, int(round(len(gif_entries) / min(duration, 10.0)))))
            FuncAnimation(fig, frame, frames=len(gif_entries), blit=False).save(out, writer=PillowWriter(fps=fps), dpi=70)
            written.append(out)
        else:
            print("render_frames: no GIF writer (Pillow) available; GIF skipped", file=sys.stderr)
    plt.close(fig)
    if bar:
        bar.close()
    return written


# --------------------------------------------------------------------------------------------
# Running a scene with VTK output
# --------------------------------------------------------------------------------------------

def vtk_parameters(directory: str, interval: float, points_per_edge: Optional[int] = None) -> Dict[str, object]:
    """The FMU start values that switch the VTK output on."""
    params: Dict[str, object] = {"vtk.directory": os.path.abspath(directory), "vtk.interval": float(interval)}
    if points_per_edge is not None:
        params["vtk.pointsPerEdge"] = int(points_per_edge)
    return params


def clear_series(directory: str) -> None:
    """Removes the files of an earlier series from `directory` (liquid_*.vtu, liquid.pvd,
    tank.vtu and their .tmp files), so that a shorter run leaves no stale snapshots."""
    if not os.path.isdir(directory):
        return
    for name in os.listdir(directory):
        base = name[:-4] if name.endswith(".tmp") else name
        if base in (COLLECTION_FILE, TANK_FILE) or (base.startswith("liquid_") and base.endswith(".vtu")):
            os.remove(os.path.join(directory, name))


def default_interval(sc: "motion.Scene", snapshots: int = 40) -> float:
    """About `snapshots` snapshots over the scene, on whole communication steps."""
    steps = max(1, int(round(sc.stop_time / snapshots / sc.step)))
    return steps * sc.step


def run_and_render(fmu: str, scene_name: str, out_dir: str, times: Optional[Sequence[float]] = None,
                   parameters: Optional[Dict[str, object]] = None, stop_time: Optional[float] = None,
                   interval: Optional[float] = None, gif: bool = False, vtk_dir: Optional[str] = None,
                   progress: bool = True) -> List[str]:
    """Runs a scene through the FMU with VTK output into `vtk_dir` (default
    <out_dir>/vtk/<scene>) and renders its frames into `out_dir`."""
    sc = motion.scene(scene_name)
    if stop_time is not None:
        sc = sc.with_(stop_time=stop_time)
    vtk_dir = vtk_dir or os.path.join(out_dir, "vtk", sc.name)
    params = dict(parameters or {})
    params.update(vtk_parameters(vtk_dir, interval or default_interval(sc), params.pop("vtk.pointsPerEdge", None)))
    clear_series(vtk_dir)
    run_scene(fmu, sc, parameters=params, progress=progress, output=["liquid.volumeError"])
    return render_series(vtk_dir, times, out_dir, sc.name, title=sc.title, gif=gif, progress=progress)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scene", action="append", choices=list(motion.SCENES),
                        help="scene to run (repeatable; default: the paper's two)")
    parser.add_argument("--times", type=float, nargs="+", help="times of the frames [s] (default: T/4, T/2, 3T/4, T)")
    parser.add_argument("--out", default=os.path.join(REPO_ROOT or os.getcwd(), "out", "frames"),
                        help="folder of the PNG files (default: %(default)s)")
    parser.add_argument("--fmu", default=default_fmu_path(), help="the FMU (default: %(default)s)")
    parser.add_argument("--stop-time", type=float, help="shorter or longer runs [s]")
    parser.add_argument("--interval", type=float, help="time between snapshots [s] (default: about 40 per run)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="FMU parameter, e.g. --param mesh.nx=4 --param vtk.pointsPerEdge=8")
    parser.add_argument("--gif", action="store_true", help="also write an animated GIF of each series")
    parser.add_argument("--from-vtk", metavar="DIR", help="render an existing series (liquid.pvd, tank.vtu in DIR)")
    args = parser.parse_args(argv)

    parameters = parse_params(args.param)
    if args.from_vtk:
        prefix = os.path.basename(os.path.normpath(args.from_vtk))
        written = render_series(args.from_vtk, args.times, args.out, prefix, gif=args.gif)
    else:
        if not os.path.isfile(args.fmu):
            sys.exit(f"FMU not found: {args.fmu}: build it with `bash scripts/build_fmu.sh`")
        written = []
        for name in args.scene or motion.PAPER_SCENES:
            print(f"running {name} with VTK output ...", flush=True)
            written += run_and_render(args.fmu, name, args.out, args.times, parameters, args.stop_time,
                                      args.interval, args.gif)
    for path in written:
        print(f"written {os.path.relpath(path)} ({os.path.getsize(path) / 1024:.0f} KiB)")


if __name__ == "__main__":
    main()
