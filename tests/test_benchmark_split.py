"""tankslosh.perf's split (the one scripts/benchmark.py reports) of a run through fmpy into fmpy's own work, initialization,
steps and output reads (the "Where the wall time of this run goes" table of
docs/performance.md): the parts must add up to the measured total, every FMI call kind fmpy
makes must be caught by the wrapper, and the wrapper must be removed afterwards; and the
compiled driver and examples/timing.rs run the input table that run_scene hands fmpy."""

import fmpy
import fmpy.fmi2 as fmi2

import tankslosh
from tankslosh import perf


def test_split_parts_add_up_and_wrappers_are_removed(fmu_path):
    before = {name: getattr(fmi2.FMU2Slave, name) for name in perf.FMI_CALLS if hasattr(fmi2.FMU2Slave, name)}
    unzipped = fmpy.extract(fmu_path)
    split = perf.fmpy_split(unzipped, repeats=1)
    after = {name: getattr(fmi2.FMU2Slave, name) for name in before}
    assert after == before, "fmpy_split left FMU2Slave's methods wrapped"

    assert split["steps"] == 400 and split["simulated"] == 4.0 and split["repeats"] >= 9
    # the calls a co-simulation run through fmpy.simulate_fmu makes, each one timed
    for name in ("instantiate", "exitInitializationMode", "doStep", "getReal", "terminate", "freeInstance"):
        assert split.get(name, 0.0) > 0.0, name
    parts = sum(v for k, v in split.items() if k in perf.FMI_CALLS) + split["fmpy"]
    assert abs(parts - split["total"]) <= 1e-9 * split["total"]
    assert split["fmpy"] > 0.0

    text = "\n".join(perf.fmpy_split_lines(split))
    assert "400 × fmi2DoStep" in text and "RTF" in text


def test_driver_and_timing_run_the_table_that_fmpy_runs(unzipdir, tmp_path):
    """benches/fmu_driver.c --table and examples/timing.rs --table (what scripts/benchmark.py's
    per-scene costs come from) run the scene that run_scene hands fmpy: the same last force.y
    to the bit, with a start value of each type applied (each one changes the run)."""
    import os
    import subprocess

    from tankslosh import motion

    root = perf.ROOT
    sc = motion.mixed_scene().with_(stop_time=0.3)
    params = {"mesh.nx": 2, "solver.maxStep": 0.005, "motion.velocityInputs": True}
    table = perf.write_table(str(tmp_path / "mixed.table"), sc, unzipdir, params)
    driver = str(tmp_path / "fmu_driver")
    subprocess.run(["cc", "-O2", "-Wall", "-I" + os.path.join(root, "scripts"), "-o", driver,
                    os.path.join(root, "benches", "fmu_driver.c"), "-ldl", "-lm"], check=True)
    guid = fmpy.read_model_description(unzipdir).guid
    so = os.path.join(unzipdir, "binaries", "linux64", "TankSlosh.so")
    drv = perf.run_json([driver, so, guid, "--table", table, "1"])
    subprocess.run(["cargo", "build", "--release", "--example", "timing"], cwd=root, check=True,
                   capture_output=True)
    target = os.environ.get("CARGO_TARGET_DIR") or os.path.join(root, "target")
    prof = perf.run_json([os.path.join(target, "release", "examples", "timing"), "--table", table])
    res = fmpy.simulate_fmu(unzipdir, stop_time=sc.stop_time, step_size=sc.step, output_interval=sc.step,
                            input=tankslosh.input_table(sc), start_values=params, output=["force.y", "solver.steps"])
    assert drv["steps"] == prof["communication_steps"] == 30
    assert drv["internal_steps"] == prof["steps"] == int(res["solver.steps"][-1]) == 60  # maxStep 0.005
    assert drv["force_y"] == prof["force_y"] == float(res["force.y"][-1])
    assert prof["elements"] == 2 * 3 * 2 and 0 < prof["touching_mean"] <= prof["samples"]
    # without the start values the run differs (so the equality above checks that they are applied)
    bare = perf.run_json([driver, so, guid, "--table",
                          perf.write_table(str(tmp_path / "bare.table"), sc, unzipdir), "1"])
    assert bare["force_y"] != drv["force_y"]
