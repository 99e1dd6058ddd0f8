"""Two instances of the FMU in one process, stepped alternately (the library is loaded once,
so any shared mutable state, a static or a global pool, would mix their results), give
bit-identical outputs to each instance run alone.

Instance A runs the lateral scene, instance B the longitudinal one with different
parameters, so that they differ in every respect a shared state could leak through.
"""

import numpy as np

import tankslosh as scenes

# --- Run settings (shorten or coarsen here if the runs are too slow for CI) --------------------
STOP_TIME = 0.5  # [s] of each scene
STEP = 0.01  # communication step [s]
PARAMETERS_A = {"mesh.nx": 1, "mesh.ny": 1, "mesh.nz": 1}
PARAMETERS_B = {"mesh.nx": 1, "mesh.ny": 3, "mesh.nz": 2, "fill.height": 1.0, "motion.velocityInputs": True}
# -----------------------------------------------------------------------------------------------


def scene_a():
    return scenes.scene("lateral", stop_time=STOP_TIME, step=STEP)


def scene_b():
    return scenes.scene("longitudinal", stop_time=STOP_TIME, step=STEP)


def alone(unzipdir, sc, parameters, instance_name):
    with scenes.Slave(None, instance_name=instance_name, unzipdir=unzipdir) as slave:
        return scenes.drive(slave, sc, parameters=parameters)


def assert_bit_identical(got, want, label):
    assert got.dtype.names == want.dtype.names
    for name in want.dtype.names:
        a, b = got[name], want[name]
        assert np.all(np.isfinite(b)), f"{label}: {name} not finite"
        same = a.view(np.uint64) == b.view(np.uint64)
        if not same.all():
            i = int(np.argmin(same))
            raise AssertionError(f"{label}: {name} differs first at t = {want['time'][i]} s: "
                                 f"{a[i]!r} against {b[i]!r} alone")


def test_two_instances_stepped_alternately_match_each_alone(unzipdir):
    ref_a = alone(unzipdir, scene_a(), PARAMETERS_A, "A")
    ref_b = alone(unzipdir, scene_b(), PARAMETERS_B, "B")

    with scenes.Slave(None, instance_name="A", unzipdir=unzipdir) as slave_a, \
            scenes.Slave(None, instance_name="B", unzipdir=unzipdir) as slave_b:
        a = scenes.SceneStepper(slave_a, scene_a(), parameters=PARAMETERS_A)
        b = scenes.SceneStepper(slave_b, scene_b(), parameters=PARAMETERS_B)
        while not (a.done and b.done):
            if not a.done:
                a.advance()
            if not b.done:
                b.advance()
        got_a, got_b = a.result(), b.result()

    assert_bit_identical(got_a, ref_a, "instance A (lateral)")
    assert_bit_identical(got_b, ref_b, "instance B (longitudinal)")
    # the two runs really differ (else the test would prove little)
    assert not np.array_equal(got_a["force.y"], got_b["force.y"])
