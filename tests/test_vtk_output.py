"""VTK output of the FMU and the pictures of the liquid.

- With ``vtk.directory`` set, the FMU writes ``tank.vtu`` once, ``liquid_NNNNNN.vtu`` at
  t0 and every ``vtk.interval``, and the series ``liquid.pvd``; every file parses with
  meshio (a real VTK XML reader) and has the expected numbers of points and cells
  ((nx(n-1)+1)(ny(n-1)+1)(nz(n-1)+1) points and nx ny nz (n-1)^3 hexahedra for n =
  ``vtk.pointsPerEdge``), finite point data, and p = -k(J - 1).
- The liquid volume of the written mesh (sum of its trilinear hexahedra) agrees with
  ``liquid.mass / liquid.density`` within 1 %. Two effects make up the difference, both
  negative: the penalty compression (``liquid.volumeError`` ≈ -0.6 % at rest with k = 1e6 Pa:
  J < 1 under the hydrostatic pressure) and the straight sampling segments inscribed in the
  curved wall (≈ -0.1 % at 15 segments per element edge; -0.4 % at 8). Measured 2026-12-14,
  mesh 1×1×1, pointsPerEdge 16: written mesh -0.12 % from liquid.volume, -0.69 % from
  mass/density. The test checks both parts.
- With ``vtk.directory`` empty (the default) nothing is written (run in an empty working
  directory: it stays empty). A relative directory is relative to the working directory.
- ``tankslosh.render`` writes non-empty PNG files for both paper scenes.

Runs are short (a few tenths of a second simulated) on the coarsest mesh: the whole file takes
well under a minute.
"""

import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import tankslosh as scenes
from tankslosh import render as render_frames

# --- Run settings -----------------------------------------------------------------------------
MESH = {"mesh.nx": 1, "mesh.ny": 1, "mesh.nz": 1}
POINTS_PER_EDGE = 16        # the finest sampling: the chord error of the walls is ~0.1 %
INTERVAL = 0.1              # [s]
STOP_TIME = 0.3             # [s]: snapshots at 0, 0.1, 0.2, 0.3
VOLUME_TOLERANCE = 0.01     # written mesh vs liquid.mass / liquid.density (the 1 %)
SAMPLING_TOLERANCE = 0.003  # written mesh vs liquid.volume (the chord error of the sampling)
# -----------------------------------------------------------------------------------------------

RECORDED = ["liquid.mass", "liquid.volume", "liquid.volumeError"]


@pytest.fixture(scope="module")
def series(fmu_path, tmp_path_factory):
    """The lateral scene with VTK output: (directory, fmpy result)."""
    directory = tmp_path_factory.mktemp("vtk") / "lateral"
    sc = scenes.scene("lateral", stop_time=STOP_TIME)
    params = dict(MESH, **render_frames.vtk_parameters(str(directory), INTERVAL, POINTS_PER_EDGE))
    result = scenes.run_scene(fmu_path, sc, parameters=params, output=RECORDED)
    return str(directory), result


def default(model_description, name):
    v = {v.name: v for v in model_description.modelVariables}[name]
    return float(v.start)


def test_the_series_lists_every_snapshot_with_its_time(series):
    directory, _ = series
    names = sorted(os.listdir(directory))
    expected_vtu = [f"liquid_{i:06d}.vtu" for i in range(4)]
    assert names == sorted(["liquid.pvd", "tank.vtu"] + expected_vtu), names
    root = ET.parse(os.path.join(directory, "liquid.pvd")).getroot()
    assert root.tag == "VTKFile" and root.attrib["type"] == "Collection"
    datasets = list(root.iter("DataSet"))
    assert [d.attrib["file"] for d in datasets] == expected_vtu
    times = [float(d.attrib["timestep"]) for d in datasets]
    assert times == pytest.approx([0.0, 0.1, 0.2, 0.3], abs=1e-9)
    assert [t for t, _ in render_frames.read_collection(os.path.join(directory, "liquid.pvd"))] == times


def test_snapshots_parse_with_the_expected_size_and_finite_data(series, model_description):
    import meshio

    directory, _ = series
    n = POINTS_PER_EDGE
    points = (MESH["mesh.nx"] * (n - 1) + 1) * (MESH["mesh.ny"] * (n - 1) + 1) * (MESH["mesh.nz"] * (n - 1) + 1)
    cells = MESH["mesh.nx"] * MESH["mesh.ny"] * MESH["mesh.nz"] * (n - 1) ** 3
    k = default(model_description, "liquid.bulkModulus")
    for t, path in render_frames.read_collection(os.path.join(directory, "liquid.pvd")):
        mesh = meshio.read(path)
        assert mesh.points.shape == (points, 3)
        assert [c.type for c in mesh.cells] == ["hexahedron"]
        assert mesh.cells[0].data.shape == (cells, 8)
        assert mesh.cells[0].data.min() >= 0 and mesh.cells[0].data.max() < points
        pd = mesh.point_data
        for name, shape in [("velocity", (points, 3)), ("relativeVelocity", (points, 3)), ("J", (points,)),
                            ("pressure", (points,)), ("worldPosition", (points, 3))]:
            assert name in pd, f"{path}: no point data {name}"
            assert pd[name].shape == shape, name
            assert np.all(np.isfinite(pd[name])), f"{path}: non-finite {name}"
        assert np.all(np.isfinite(mesh.points))
        np.testing.assert_allclose(pd["pressure"], -k * (pd["J"] - 1.0), atol=1e-3 * k * 1e-3)
        assert 0.9 < pd["J"].min() and pd["J"].max() < 1.1
        assert float(np.ravel(mesh.field_data["TimeValue"])[0]) == pytest.approx(t, abs=1e-12)
        # tank frame: the points lie inside the tank (contact penetration: millimetres)
        assert np.hypot(mesh.points[:, 1], mesh.points[:, 2]).max() < 1.4 + 0.01
        # world = tank pose applied to the tank-frame points
        pos = np.ravel(mesh.field_data["tankPosition"])
        rot = np.ravel(mesh.field_data["tankRotation"]).reshape(3, 3)
        np.testing.assert_allclose(pd["worldPosition"], mesh.points @ rot.T + pos, atol=1e-6)
        assert pos[1] == pytest.approx(0.1 * np.sin(np.pi * t), abs=1e-6), "tank.y of the lateral scene"


def test_written_volume_agrees_with_mass_over_density(series, model_description):
    directory, result = series
    density = default(model_description, "liquid.density")
    mass = float(result["liquid.mass"][0])
    reference = mass / density
    rows = []
    for t, path in render_frames.read_collection(os.path.join(directory, "liquid.pvd")):
        liquid = render_frames.read_liquid(path, t)
        volume = render_frames.mesh_volume(liquid.points, liquid.hexahedra)
        i = int(np.argmin(np.abs(result["time"] - t)))
        current = float(result["liquid.volume"][i])
        rows.append((t, volume / reference - 1.0, volume / current - 1.0, float(result["liquid.volumeError"][i])))
    report = "\n".join(f"t = {t:.2f} s: vs mass/density {a:+.4%}, vs liquid.volume {b:+.4%}, volumeError {c:+.4%}"
                       for t, a, b, c in rows)
    print(report)
    for t, vs_reference, vs_current, _ in rows:
        assert abs(vs_reference) < VOLUME_TOLERANCE, report
        assert abs(vs_current) < SAMPLING_TOLERANCE, report


def test_the_tank_surface_is_written_once_in_the_tank_frame(series, model_description):
    import meshio

    directory, _ = series
    tank = meshio.read(os.path.join(directory, "tank.vtu"))
    assert {c.type for c in tank.cells} <= {"quad", "triangle"}
    assert sum(len(c.data) for c in tank.cells) > 100
    assert np.all(np.isfinite(tank.points))
    outline = render_frames.read_tank(os.path.join(directory, "tank.vtu"))
    assert outline.radius == pytest.approx(default(model_description, "tank.radius"), rel=1e-9)
    assert 2 * outline.half_length == pytest.approx(default(model_description, "tank.length"), rel=1e-9)
    assert outline.head_depth == pytest.approx(default(model_description, "tank.headDepth"), abs=1e-9)


def test_nothing_is_written_when_the_directory_is_empty(fmu_path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sc = scenes.scene("lateral", stop_time=0.05)
    scenes.run_scene(fmu_path, sc, parameters=dict(MESH), output=["force.y"])
    scenes.run_scene(fmu_path, sc, parameters=dict(MESH, **{"vtk.directory": "", "vtk.interval": 0.01}),
                     output=["force.y"])
    assert os.listdir(tmp_path) == [], "the default (empty vtk.directory) writes nothing"
    # a relative directory is relative to the working directory
    scenes.run_scene(fmu_path, sc, parameters=dict(MESH, **{"vtk.directory": "rel/vtk", "vtk.interval": 0.02}),
                     output=["force.y"])
    assert sorted(os.listdir(tmp_path / "rel" / "vtk")) == [
        "liquid.pvd", "liquid_000000.vtu", "liquid_000001.vtu", "liquid_000002.vtu", "tank.vtu"]


@pytest.mark.parametrize("scene", scenes.PAPER_SCENES)
def test_the_picture_script_writes_pngs_for_both_scenes(fmu_path, tmp_path, scene):
    times = [0.1, 0.2]
    written = render_frames.run_and_render(fmu_path, scene, str(tmp_path), times=times, parameters=dict(MESH),
                                           stop_time=0.2, interval=0.05, gif=(scene == "lateral"), progress=False)
    pngs = [p for p in written if p.endswith(".png")]
    assert len(pngs) == len(times)
    for path in written:
        with open(path, "rb") as f:
            head = f.read(8)
        assert head[:4] in (b"\x89PNG", b"GIF8"), path
        assert os.path.getsize(path) > 10_000, f"{path}: {os.path.getsize(path)} bytes"
    if scene == "lateral":
        assert any(p.endswith(".gif") for p in written)
    assert os.path.isfile(os.path.join(tmp_path, "vtk", scene, "liquid.pvd"))
