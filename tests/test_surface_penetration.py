"""The liquid stays in the tank everywhere, not only at the contact points (issue 15, item 7).

``contact.maxPenetration`` is the largest penetration of the whole liquid boundary into the
wall: the surface of the liquid's ANCF field sampled on 9 points per element edge (the edges
and corners of the faces included; src/output/surface.rs), and the contact sample points.
Three runs: the paper's lateral and longitudinal scenes (``fmpy.simulate_fmu`` with an input
table) and the braking step of tests/test_step_response.py (12 m tank, flat ends, 95 % full,
1.5 m/s² along x raised over 50 ms, FMU2Slave loop), each with VTK output at the same density
(``vtk.pointsPerEdge`` = 9).

- The output equals the largest penetration of the written liquid's boundary, computed here
  from the VTK files alone: the boundary faces of the hexahedra (faces of one cell only), their
  tank-frame points, and the flat-ended tank's depth max(√(y² + z²) − R, |x| − L/2, 0). (That it
  is never below the contact points' value, which the FMU does not output, is checked at every
  step in tests/surface_penetration.rs.)
- The issue's target: the largest penetration below 5 mm throughout. The default penalty
  liquid misses it by more than an order of magnitude (strict xfail; the values measured are in
  the reason), so a pass fails the suite and the marker must go.
"""

import os

import numpy as np
import pytest

import tankslosh
from tankslosh import motion
from tankslosh import render

POINTS_PER_EDGE = 9          # the density of contact.maxPenetration (src/output/surface.rs)
VTK_INTERVAL = 0.5           # [s]
TARGET = 5e-3                # [m], issue 15 item 7
#: VTK points are written with 11 significant digits: ~1e-10 of the 6 m half length
VTK_TOLERANCE = 1e-8         # [m]
BRAKING = {"tank.radius": 1.4, "tank.length": 12.0, "tank.headDepth": 0.0, "fill.height": 2.0 * 1.4 * 0.95}
RUNS = ("lateral", "longitudinal", "braking")


def run(fmu_path, name, directory):
    """One of the three runs with VTK output into `directory`: (parameters, fmpy result)."""
    params = dict(BRAKING) if name == "braking" else {}
    params.update(render.vtk_parameters(str(directory), VTK_INTERVAL, POINTS_PER_EDGE))
    out = ["contact.maxPenetration"]
    if name == "braking":
        sc = motion.acceleration_ramp("tank.x", 1.5, 0.05, 5.05, step=0.01)
        return params, tankslosh.run_scene_slave(fmu_path, sc, parameters=params, output=out)
    return params, tankslosh.run_scene(fmu_path, tankslosh.scene(name), parameters=params, output=out)


@pytest.fixture(scope="module")
def runs(fmu_path, model_description, tmp_path_factory):
    defaults = {v.name: v.start for v in model_description.modelVariables}
    results = {}
    for name in RUNS:
        directory = tmp_path_factory.mktemp(name)
        params, result = run(fmu_path, name, directory)
        radius = float(params.get("tank.radius", defaults["tank.radius"]))
        half_length = 0.5 * float(params.get("tank.length", defaults["tank.length"]))
        assert float(params.get("tank.headDepth", defaults["tank.headDepth"])) == 0.0, "flat ends"
        results[name] = (result, str(directory), radius, half_length)
    return results


def vtk_surface_penetration(path, radius, half_length):
    """The largest penetration of the boundary of a written liquid into the flat-ended tank."""
    liquid = render.read_liquid(path)
    faces = render.boundary_faces(liquid.hexahedra)
    u = liquid.points[np.unique(faces)]
    depth = np.maximum(np.hypot(u[:, 1], u[:, 2]) - radius, np.abs(u[:, 0]) - half_length)
    return max(float(depth.max()), 0.0)


@pytest.mark.parametrize("name", RUNS)
def test_output_is_the_largest_penetration_of_the_written_surface(runs, name):
    result, directory, radius, half_length = runs[name]
    rows = []
    for t, path in render.read_collection(os.path.join(directory, "liquid.pvd")):
        i = int(np.argmin(np.abs(result["time"] - t)))
        assert abs(result["time"][i] - t) < 1e-9, f"no output at the snapshot time {t}"
        rows.append((t, float(result["contact.maxPenetration"][i]),
                     vtk_surface_penetration(path, radius, half_length)))
    report = "\n".join(f"t = {t:5.2f} s: contact.maxPenetration {1e3 * got:8.3f} mm, VTK surface {1e3 * vtk:8.3f} mm"
                       for t, got, vtk in rows)
    print(f"{name}:\n{report}")
    assert len(rows) >= 9, report
    for t, got, vtk in rows:
        assert got == pytest.approx(vtk, abs=VTK_TOLERANCE), f"t = {t}\n{report}"
    assert max(vtk for _, _, vtk in rows) > TARGET, "the runs reach the wall far beyond the static penetration"


@pytest.mark.xfail(strict=True, reason=(
    "the default penalty liquid leaves the tank between the contact points: largest surface "
    "penetration 88.8 mm (lateral, t 3.72 s), 128.5 mm (longitudinal, t 15.92 s), 109.6 mm "
    "(braking step, t 2.33 s), where the contact points see 22.8, 34.5 and 43.4 mm "
    "(examples/surface_penetration.rs, docs/decisions.md 2026-12-18 'The liquid's whole surface')"))
@pytest.mark.parametrize("name", RUNS)
def test_the_liquid_stays_within_5_mm_of_the_wall_throughout(runs, name):
    result = runs[name][0]
    pen = result["contact.maxPenetration"]
    worst = int(np.argmax(pen))
    assert pen[worst] < TARGET, f"{1e3 * pen[worst]:.1f} mm at t = {result['time'][worst]:.2f} s"
