"""Child process of tests/test_robustness.py (not a test module): runs one leg of a simulation
in a process of its own and writes what the parent compares, as JSON with every float in
``float.hex`` form (bit-exact).

    python robustness_child.py MODE FMU_PATH OUT_JSON [STATE_FILE]

MODE:
  slave-save   FMU2Slave: run SAVE_STEPS steps, serialize the state to STATE_FILE, then continue
               CONTINUE_STEPS steps uninterrupted; writes the continuation's outputs.
  fmpy-save    fmpy.simulate_fmu from 0 to T_SAVE on an FMU2Slave it keeps (terminate=False),
               then serializes the state to STATE_FILE.
  run          FMU2Slave: the whole run of RUN_STEPS steps; writes every output after each step.
"""

import json
import os
import sys

import numpy as np

import tankslosh as scenes

# Communication steps that are exact binary fractions, so that t0 + n·h is the same double
# whether a run starts at 0 or at a saved time (fmpy computes its grid as start + n·h).
H = 1.0 / 128.0
SAVE_STEPS = 16          # the state is saved at t = 0.125 s
CONTINUE_STEPS = 12
RUN_STEPS = 24
T_SAVE = SAVE_STEPS * H
SMALL = {"mesh.nx": 1, "mesh.ny": 1, "mesh.nz": 1}


def lateral(t: float) -> float:
    return 0.1 * float(np.sin(np.pi * t))


def input_table(stop: float) -> np.ndarray:
    """tank.y at every communication point up to stop (fmpy interpolates between rows; at the
    rows themselves it passes the exact values)."""
    n = int(round(stop / H))
    times = [k * H for k in range(n + 1)]
    return np.array([(t, lateral(t)) for t in times], dtype=[("time", np.float64), ("tank.y", np.float64)])


def hexes(values):
    return [float(x).hex() for x in values]


def step_slave(slave: "scenes.Slave", n0: int, steps: int):
    rows = []
    for n in range(n0, n0 + steps):
        t = n * H
        slave.set({"tank.y": lateral(t)})
        slave.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        rows.append(hexes(slave.get_many(scenes.OUTPUTS)))
    return rows


def main() -> None:
    mode, fmu_path, out_json = sys.argv[1:4]
    state_file = sys.argv[4] if len(sys.argv) > 4 else None
    result = {"pid": os.getpid()}
    if mode == "slave-save":
        with scenes.Slave(fmu_path, instance_name="saver") as slave:
            slave.setup(parameters=SMALL, inputs={"tank.y": 0.0})
            step_slave(slave, 0, SAVE_STEPS)
            state = slave.fmu.getFMUState()
            data = slave.fmu.serializeFMUState(state)
            slave.fmu.freeFMUState(state)
            with open(state_file, "wb") as f:
                f.write(bytes(data))
            result["continuation"] = step_slave(slave, SAVE_STEPS, CONTINUE_STEPS)
    elif mode == "fmpy-save":
        import fmpy
        from fmpy.fmi2 import FMU2Slave

        unzipdir = fmpy.extract(fmu_path)
        md = fmpy.read_model_description(unzipdir)
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName="fmpy-saver")
        fmu.instantiate()
        res = fmpy.simulate_fmu(unzipdir, start_time=0.0, stop_time=T_SAVE, output_interval=H, start_values=SMALL,
                                input=input_table(T_SAVE), fmu_instance=fmu, model_description=md, terminate=False,
                                output=scenes.OUTPUTS)
        state = fmu.getFMUState()
        data = fmu.serializeFMUState(state)
        fmu.freeFMUState(state)
        fmu.terminate()
        fmu.freeInstance()
        with open(state_file, "wb") as f:
            f.write(bytes(data))
        result["last_row"] = hexes(res[-1].tolist())
    elif mode == "run":
        with scenes.Slave(fmu_path, instance_name="run") as slave:
            slave.setup(inputs={"tank.y": 0.0})
            result["outputs"] = step_slave(slave, 0, RUN_STEPS)
    else:
        raise SystemExit(f"unknown mode {mode}")
    with open(out_json, "w") as f:
        json.dump(result, f)


if __name__ == "__main__":
    main()
