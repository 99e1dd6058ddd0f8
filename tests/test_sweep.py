"""tankslosh.sweep on a real dask.distributed LocalCluster with 2 worker processes: a 6-case
sweep whose rows equal the same cases run alone, to the bit, including a case the FMU refuses
(fill higher than the tank) whose row carries the FMU's error; the FMU is extracted once per
worker; the table round-trips through Parquet and CSV and plots.

Small scenes (0.5 s of braking on the 1×1×1 mesh) keep the file at a few tens of seconds.
"""

import math
import os

import pandas as pd
import pytest

from tankslosh import sweep

MESH = {"mesh.nx": 1, "mesh.ny": 1, "mesh.nz": 1}
SCENE_ARGS = {"stop_time": 0.5, "ramp": 0.3}
REFUSED_FILL = 3.5  # [m] > 2 R = 2.8 m: the FMU refuses to initialize


def cases():
    """Five good cases (fill × deceleration) and one refused one, in a mixed order."""
    good = sweep.grid("braking", parameters={"fill.height": [0.7, 1.4, 2.1]}, scene_args={"decel": [0.5, 1.5]},
                      fixed_parameters=MESH, fixed_scene_args=SCENE_ARGS)[:5]
    bad = sweep.grid("braking", parameters={"fill.height": [REFUSED_FILL]}, scene_args={"decel": [1.0]},
                     fixed_parameters=MESH, fixed_scene_args=SCENE_ARGS)
    return good[:2] + bad + good[2:]


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


def without_run_columns(frame):
    return frame.drop(columns=[c for c in sweep.RUN_COLUMNS if c in frame.columns])


def test_sweep_rows_equal_single_runs_bit_for_bit(client, fmu_path, tmp_path):
    cs = cases()
    assert len(cs) == 6
    got = sweep.sweep(cs, fmu=fmu_path, client=client, progress=False)
    alone = sweep.run_serial(cs, fmu=fmu_path)
    assert list(got["case"]) == [sweep.case_name(c) for c in cs], "rows not in the order of the cases"
    pd.testing.assert_frame_equal(without_run_columns(got), without_run_columns(alone), check_exact=True)

    # the refused case is a row with the FMU's reason; the others ran to the end
    bad = got[got["fill.height"] == REFUSED_FILL]
    assert len(bad) == 1 and bad.iloc[0]["status"] == "init failed"
    assert "fill.height" in bad.iloc[0]["error"], bad.iloc[0]["error"]
    assert math.isnan(bad.iloc[0]["dP/P"])
    ok = got[got["fill.height"] != REFUSED_FILL]
    assert (ok["status"] == "ok").all(), ok[["case", "status", "error"]]
    assert (ok["t_end"] == SCENE_ARGS["stop_time"]).all()
    # braking harder moves more load to the front bogie, at every fill
    for fill, g in ok.groupby("fill.height"):
        if len(g) == 2:
            g = g.sort_values("decel")
            assert g["front_rear"].iloc[1] > g["front_rear"].iloc[0] > 0.0, fill

    # both workers took part, each extracted the FMU exactly once
    counts = client.run(sweep.extraction_count)
    assert len(counts) == 2 and set(counts.values()) == {1}, counts
    assert got["worker"].nunique() == 2

    paths = sweep.write_table(got, str(tmp_path / "sweep"))
    back = pd.read_parquet(paths[0])
    pd.testing.assert_frame_equal(back, got, check_exact=True)
    csv = pd.read_csv(paths[1])
    assert list(csv["status"]) == list(got["status"])
    assert (csv["dP/P"].dropna().to_numpy() == got["dP/P"].dropna().to_numpy()).all()  # %.17g round-trips
    sweep.plot(got, str(tmp_path / "sweep.png"), x="decel", color="fill.height")
    assert os.path.getsize(tmp_path / "sweep.png") > 1000


def test_a_raising_case_is_a_row_not_a_lost_sweep(client, fmu_path):
    """A case whose scene cannot even be built (unknown factory) is reported in its row."""
    cs = [{"scene": "no-such-scene", "parameters": MESH}, cases()[0]]
    got = sweep.sweep(cs, fmu=fmu_path, client=client, progress=False)
    assert list(got["status"]) == ["exception", "ok"]
    assert "no-such-scene" in got.iloc[0]["error"]


def test_command_line_writes_table_and_plot(fmu_path, tmp_path):
    out = tmp_path / "cli"
    status = sweep.main(["--scene", "braking", "--grid", "decel=0.5,1.5", "--set", "stop_time=0.5",
                         "--set", "ramp=0.3", "--set", "mesh.nx=1", "--set", "mesh.ny=1", "--set", "mesh.nz=1",
                         "--workers", "1", "--fmu", fmu_path, "--out", str(out), "--no-progress"])
    assert status == 0
    frame = pd.read_parquet(str(out) + ".parquet")
    assert list(frame["decel"]) == [0.5, 1.5] and (frame["status"] == "ok").all()
    assert os.path.isfile(str(out) + ".csv") and os.path.isfile(str(out) + ".png")
