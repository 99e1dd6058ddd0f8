"""Issue 7 through fmpy, across processes (items 4 and 7):

- the FMU declares canGetAndSetFMUstate and canSerializeFMUstate;
- a state serialized in one process (FMU2Slave) and deserialized in this one into a fresh
  instance continues bit-identically with the uninterrupted run of the saving process;
- fmpy's own path, ``simulate_fmu(..., fmu_state=bytes)`` (a fresh instance, the state set
  while instantiated, no initialization), continues a state saved by ``simulate_fmu`` in
  another process bit-identically with an uninterrupted ``simulate_fmu`` run;
- bytes that are not a state of this FMU (truncated, corrupted, foreign) raise fmpy's
  FMICallException with fmi2Error, and the instance stays usable;
- two processes with the same inputs give bit-identical outputs.

The child processes run tests/robustness_child.py. Steps are exact binary fractions (1/128 s),
so that fmpy's grid start + n·h is the same double in an interrupted and an uninterrupted run.
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import tankslosh as scenes

HERE = os.path.dirname(os.path.abspath(__file__))
CHILD = os.path.join(HERE, "robustness_child.py")
import robustness_child as child  # tests/ is on the path as the test's own folder (pytest's rootdir import)


def run_child(mode, fmu_path, tmp_path, state_file=None):
    out = tmp_path / f"{mode}-{len(os.listdir(tmp_path))}.json"
    args = [sys.executable, CHILD, mode, fmu_path, str(out)] + ([str(state_file)] if state_file else [])
    done = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, f"child {mode} failed:\n{done.stdout}\n{done.stderr}"
    result = json.loads(out.read_text())
    assert result["pid"] != os.getpid()
    return result


def test_state_capabilities_are_declared(model_description):
    cs = model_description.coSimulation
    assert cs.canGetAndSetFMUstate is True
    assert cs.canSerializeFMUstate is True


def test_state_serialized_in_another_process_continues_bit_identically(fmu_path, unzipdir, tmp_path):
    state_file = tmp_path / "state.bin"
    saved = run_child("slave-save", fmu_path, tmp_path, state_file)
    data = state_file.read_bytes()
    assert data[:8] == b"TSLOSHST"
    with scenes.Slave(None, instance_name="restorer", unzipdir=unzipdir) as slave:
        # a fresh instance of this process: only instantiated, never initialized
        state = slave.fmu.deserializeFMUState(data)
        slave.fmu.setFMUState(state)
        slave.fmu.freeFMUState(state)
        slave._initialized = True  # for close(): it is running now
        got = child.step_slave(slave, child.SAVE_STEPS, child.CONTINUE_STEPS)
    assert len(got) == len(saved["continuation"]) == child.CONTINUE_STEPS
    for n, (a, b) in enumerate(zip(got, saved["continuation"])):
        if a != b:
            i = next(k for k in range(len(a)) if a[k] != b[k])
            raise AssertionError(f"step {n} after the restore: {scenes.OUTPUTS[i]} = {a[i]} here, {b[i]} uninterrupted")


def test_fmpy_simulate_fmu_with_a_state_from_another_process(fmu_path, unzipdir, tmp_path):
    import fmpy

    state_file = tmp_path / "fmpy-state.bin"
    saved = run_child("fmpy-save", fmu_path, tmp_path, state_file)
    data = state_file.read_bytes()
    stop = child.T_SAVE + child.CONTINUE_STEPS * child.H
    table = child.input_table(stop)
    continued = fmpy.simulate_fmu(unzipdir, start_time=child.T_SAVE, stop_time=stop, output_interval=child.H,
                                  input=table, fmu_state=data, output=scenes.OUTPUTS)
    reference = fmpy.simulate_fmu(unzipdir, start_time=0.0, stop_time=stop, output_interval=child.H,
                                  start_values=child.SMALL, input=table, output=scenes.OUTPUTS)
    ref = reference[reference["time"] >= child.T_SAVE]
    assert len(continued) == len(ref) == child.CONTINUE_STEPS + 1
    # the first row is the restored state itself: the last row of the saving run
    assert [float(x).hex() for x in continued[0].tolist()] == saved["last_row"]
    for name in continued.dtype.names:
        a, b = continued[name], ref[name]
        assert np.all(np.isfinite(a)), name
        same = a.view(np.uint64) == b.view(np.uint64)
        assert same.all(), f"{name} differs first at t = {ref['time'][int(np.argmin(same))]}: {a} vs {b}"


@pytest.mark.parametrize("damage", ["truncated", "flipped", "foreign", "empty", "garbage"])
def test_bad_state_bytes_are_an_fmi_error_not_a_crash(fmu_path, unzipdir, tmp_path, damage):
    from fmpy.fmi1 import FMICallException

    with scenes.Slave(None, instance_name="source", unzipdir=unzipdir) as slave:
        slave.setup(parameters=child.SMALL)
        slave.do_step(child.H)
        state = slave.fmu.getFMUState()
        data = bytearray(slave.fmu.serializeFMUState(state))
        slave.fmu.freeFMUState(state)
    if damage == "truncated":
        bad = bytes(data[: len(data) // 2])
    elif damage == "flipped":
        data[len(data) // 3] ^= 0x04
        bad = bytes(data)
    elif damage == "foreign":
        data[20] = ord("0") if data[20] != ord("0") else ord("1")  # inside the GUID
        bad = bytes(data)
    elif damage == "empty":
        bad = b""
    else:
        bad = bytes(np.random.default_rng(7).integers(0, 256, 5000, dtype=np.uint8))
    with scenes.Slave(None, instance_name="target", unzipdir=unzipdir) as target:
        with pytest.raises(FMICallException) as info:
            target.fmu.deserializeFMUState(bad)
        assert info.value.status == 3  # fmi2Error
        # still usable
        target.setup(parameters=child.SMALL)
        target.do_step(child.H)
        assert np.isfinite(target.get("force.z"))


def test_two_processes_with_the_same_inputs_are_bit_identical(fmu_path, tmp_path):
    first = run_child("run", fmu_path, tmp_path)
    second = run_child("run", fmu_path, tmp_path)
    assert first["pid"] != second["pid"]
    assert len(first["outputs"]) == child.RUN_STEPS
    assert first["outputs"] == second["outputs"]
    # and the run moved (else equality proves little)
    assert first["outputs"][0] != first["outputs"][-1]
