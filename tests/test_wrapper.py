"""The FMU wrapper of tankslosh.fmu: the locator, variables by name, the fixed grid, results as
numpy structured arrays and pandas DataFrames, and guarded runs that report a refused
parameter instead of raising. Runs of 0.2 s on the 1×1×1 mesh."""

import os

import numpy as np
import pytest

import tankslosh as ts

SMALL = {"mesh.nx": 1, "mesh.ny": 1, "mesh.nz": 1, "motion.velocityInputs": True}


def test_locator(fmu_path, tmp_path, monkeypatch):
    assert ts.locate_fmu() == fmu_path
    assert ts.locate_fmu(fmu_path) == fmu_path
    with pytest.raises(FileNotFoundError, match="build_fmu.sh"):
        ts.locate_fmu(str(tmp_path / "missing.fmu"))
    monkeypatch.setenv("TANKSLOSH_FMU", str(tmp_path / "elsewhere.fmu"))
    assert ts.default_fmu_path() == str(tmp_path / "elsewhere.fmu")


def test_run_scene_results_as_array_and_dataframe(fmu_path):
    sc = ts.scene("lateral", stop_time=0.2)
    res = ts.run_scene(fmu_path, sc, parameters=SMALL, output=["force.y", "centroidTank.y"])
    np.testing.assert_allclose(res["time"], ts.time_grid(0.2, 0.01), rtol=0, atol=1e-12)
    frame = ts.to_dataframe(res)
    assert list(frame.columns) == ["force.y", "centroidTank.y"] and frame.index.name == "time"
    np.testing.assert_array_equal(frame["force.y"].to_numpy(), res["force.y"])


def test_slave_by_name_on_a_fixed_grid(fmu_path):
    with ts.Slave(fmu_path, instance_name="car") as s:
        s.setup(parameters=SMALL, inputs={"tank.y": 0.0})
        assert s.get("liquid.mass") > 1000.0
        assert s.get_many(["mesh.nx", "motion.velocityInputs"]) == [1, True]
        times = [s.step_on_grid(0.01) for _ in range(3)]
        assert times == [0.01, 0.02, 0.03]
        with pytest.raises(KeyError, match="no variable"):
            s.get("no.such.variable")


def test_guarded_run_reports_a_refused_parameter(fmu_path):
    r = ts.guarded_run(fmu_path, ts.scene("lateral", stop_time=0.1), {**SMALL, "fill.height": -1.0}, progress=False)
    assert r["status"] == "init failed" and "fill.height" in r["error"]
    ok = ts.guarded_run(fmu_path, ts.scene("lateral", stop_time=0.1), SMALL, progress=False)
    assert ok["status"] == "ok" and ok["t_end"] == pytest.approx(0.1) and ok["result"].size == 11



def default_logging_survives(fmu_path, own_logger_run: str):
    """Runs `own_logger_run` (code using its own logger) in a child process, then a default
    fmpy instance that logs (a refused state); True when the child lived. fmpy's native
    logger proxy keeps one Python logger for the whole process: what used a logger of its own
    must hand fmpy's default back, or the default instance calls freed memory (it crashed the
    test process with a segmentation fault, hence the child)."""
    import subprocess
    import sys

    script = f"""
import gc, fmpy, tankslosh
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi1 import FMICallException
def run_with_own_logger():
    {own_logger_run}
run_with_own_logger()
gc.collect()
d = fmpy.extract({fmu_path!r})
md = fmpy.read_model_description(d)
fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="TankSlosh", instanceName="x")
fmu.instantiate()
try:
    fmu.deserializeFMUState(b"not a state")  # logs an error through fmpy's default logger
except FMICallException:
    pass
fmu.freeInstance()
print("alive")
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and "alive" in done.stdout, done.stderr[-2000:]


def test_a_slave_with_its_own_logger_leaves_default_logging_working(fmu_path):
    default_logging_survives(
        fmu_path, f"tankslosh.Slave({fmu_path!r}, logger=lambda *args: None).close()")


def test_a_logger_given_to_simulate_fmu_leaves_default_logging_working(fmu_path):
    default_logging_survives(
        fmu_path, f"tankslosh.run_scene({fmu_path!r}, tankslosh.scene('lateral')"
        ".with_(stop_time=0.05), logger=lambda *args: None)")
