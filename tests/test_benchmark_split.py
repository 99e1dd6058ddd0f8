"""tankslosh.perf's split (the one scripts/benchmark.py reports) of a run through fmpy into fmpy's own work, initialization,
steps and output reads (the "Where the wall time of this run goes" table of
docs/performance.md): the parts must add up to the measured total, every FMI call kind fmpy
makes must be caught by the wrapper, and the wrapper must be removed afterwards."""

import fmpy
import fmpy.fmi2 as fmi2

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
