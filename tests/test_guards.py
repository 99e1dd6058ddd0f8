"""Issue 17 through the FMU (fmpy FMU2Slave): the FMU says when its answer cannot be trusted,
and never takes the host down.

- a pose jump (x + 3 m, yaw 0.5 rad, roll 0.3 rad within one 10 ms step) is discarded at the
  step it happens, with a message naming the quantity, its value, the limit, the cause and the
  way out; the way out (fmi2SetFMUstate to a saved state, then smooth inputs) works;
- a car moving at 20 m/s whose tank.vx was not given at initialization warns on the first
  step that shows the motion, naming tank.vx and the value to set;
- mesh 16×16×16 is refused at fmi2ExitInitializationMode with its memory estimate (band
  Newton matrices) and the largest mesh that fits, after a warning of its estimated
  initialization time, and the process lives; the default mesh logs its estimate (dense
  matrices, time, step) under logEvents and does not warn;
- a 1 s communication step on the paper's lateral scene warns with the largest safe step;
- loggingOn with the default categories writes a few lines per run of the paper's scenes,
  and none of them is a warning.
"""

import pytest
from fmpy.fmi1 import FMICallException

import tankslosh as ts
from tankslosh.regression import PARAMETERS

WARNING, DISCARD, ERROR = 1, 2, 3


class Log:
    """The FMU's messages: (status, category, text)."""

    def __init__(self):
        self.lines = []

    def __call__(self, env, instance, status, category, message):
        text = message.decode(errors="replace") if isinstance(message, bytes) else str(message)
        cat = category.decode() if isinstance(category, bytes) else str(category)
        self.lines.append((status, cat, text))

    def with_status(self, status):
        return [t for s, _, t in self.lines if s == status]


def slave(fmu_path, log, debug_logging=False):
    return ts.Slave(fmu_path, logger=log, debug_logging=debug_logging)


def status_of(fmu, t, h):
    """fmi2DoStep's status (fmpy's doStep raises on Discard and up and hides a Warning)."""
    try:
        return int(fmu.fmi2DoStep(fmu.component, t, h, 1))
    except FMICallException as exc:
        return exc.status


def test_pose_jump_is_discarded_at_its_step_and_the_way_out_works(fmu_path):
    log = Log()
    h = 0.01
    with slave(fmu_path, log) as s:
        s.setup(parameters=PARAMETERS)
        t = 0.0
        for _ in range(10):
            assert status_of(s.fmu, t, h) == 0
            t += h
        saved = s.fmu.getFMUstate()
        s.set({"tank.x": 3.0, "tank.yaw": 0.5, "tank.roll": 0.3})
        assert status_of(s.fmu, t, h) == DISCARD
        message = log.with_status(DISCARD)[-1]
        assert "liquid.minJacobian" in message or "liquid.volumeError" in message or \
            "contact.maxPenetration" in message, message
        assert "limit" in message and "likely cause" in message, message
        assert "fmi2SetFMUstate" in message and "fmi2Reset" in message, message
        # the last good state is kept: the outputs are those of t
        assert s.get("liquid.minJacobian") > 0.9
        # the way out: restore, smooth inputs, go on
        s.fmu.setFMUstate(saved)
        s.set({"tank.x": 0.0, "tank.yaw": 0.0, "tank.roll": 0.0})
        for _ in range(5):
            assert status_of(s.fmu, t, h) == 0
            t += h
        s.fmu.freeFMUstate(saved)


def test_forgotten_initial_velocity_warns_on_the_first_step(fmu_path):
    log = Log()
    h, v = 0.01, 20.0
    with slave(fmu_path, log) as s:
        s.setup(parameters=PARAMETERS)  # tank.vx left at 0
        t = 0.0
        for n in range(2):
            s.set({"tank.x": v * t})
            status_of(s.fmu, t, h)
            t += h
        warnings = log.with_status(WARNING)
        assert any("tank.vx" in w and "set tank.vx = 20" in w for w in warnings), log.lines


def test_mesh_16_cubed_is_refused_with_its_estimate_and_the_process_lives(fmu_path):
    log = Log()
    with slave(fmu_path, log) as s:
        s.fmu.setupExperiment(startTime=0.0)
        s.set({"mesh.nx": 16, "mesh.ny": 16, "mesh.nz": 16})
        s.fmu.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.fmu.exitInitializationMode()
        message = log.with_status(ERROR)[-1]
        assert "58956 unknowns" in message and "GB" in message, message
        assert "band Newton matrices" in message, message
        assert "largest mesh" in message and "mesh.nx =" in message, message
        # the estimated initialization, far above the 10 s threshold, was a warning before
        warning = [w for w in log.with_status(WARNING) if "initialization is estimated" in w]
        assert warning and "more than 10 s" in warning[0], log.lines
        s._instantiated = True  # freed by close()
    # the process lives and a normal instance still works
    with slave(fmu_path, Log()) as s:
        s.setup(parameters=PARAMETERS)
        assert status_of(s.fmu, 0.0, 0.01) == 0


@pytest.mark.parametrize("rule", [2, 3])
def test_a_volumetric_rule_whose_rest_state_folds_is_refused_at_initialization(fmu_path, rule):
    """Rules 2 and 3 let the static solve settle into folded elements (min J < 0): the
    initialization fails, naming the output, its limit and the parameter to change, instead
    of a first step that fails blaming the tank's motion."""
    log = Log()
    with slave(fmu_path, log) as s:
        s.fmu.setupExperiment(startTime=0.0)
        s.set({"mesh.nx": 1, "mesh.ny": 1, "mesh.nz": 1, "solver.volumetricRule": rule})
        s.fmu.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.fmu.exitInitializationMode()
        message = log.with_status(ERROR)[-1]
        assert "the hydrostatic state is not a liquid at rest" in message, message
        assert "liquid.minJacobian = -" in message and "hard limit 0.5" in message, message
        assert f"solver.volumetricRule = {rule}" in message, message
        assert "use solver.volumetricRule = 1" in message, message
        s._instantiated = True  # freed by close()


def test_the_default_mesh_logs_its_estimate_and_does_not_warn(fmu_path):
    log = Log()
    with slave(fmu_path, log, debug_logging=True) as s:
        s.setup(parameters=PARAMETERS)
        assert status_of(s.fmu, 0.0, 0.01) == 0
    events = [text for _, category, text in log.lines if category == "logEvents"]
    estimate = [e for e in events if "fmi2ExitInitializationMode: mesh 1×3×2" in e]
    assert estimate and "288 unknowns" in estimate[0] and "dense Newton matrices" in estimate[0]
    assert "initialization about" in estimate[0] and "per 10 ms step" in estimate[0], estimate
    assert not log.with_status(WARNING), log.lines


def test_long_communication_step_on_the_lateral_scene_warns(fmu_path):
    log = Log()
    sc = ts.scene("lateral")
    with slave(fmu_path, log) as s:
        s.setup(parameters=PARAMETERS, inputs=sc.inputs_at(0.0))
        s.set(sc.inputs_at(0.0))
        status = status_of(s.fmu, 0.0, 1.0)
        assert status == WARNING, log.lines
        assert any("communication step 1 s" in w and "keep the documented accuracy" in w
                   for w in log.with_status(WARNING)), log.lines


@pytest.mark.parametrize("name", ts.PAPER_SCENES)
def test_logging_on_writes_a_few_lines_per_paper_scene(fmu_path, name):
    log = Log()
    sc = ts.scene(name)
    with slave(fmu_path, log, debug_logging=True) as s:
        stepper = ts.SceneStepper(s, sc, parameters=PARAMETERS, output=["force.x"])
        while not stepper.done:
            stepper.advance()
    assert 1 <= len(log.lines) <= 5, log.lines
    assert not [l for l in log.lines if l[0] >= WARNING], log.lines


def test_guard_limits_are_parameters(fmu_path):
    """A warning limit set just inside what the lateral scene reaches (min J < 1 from its
    first steps) warns; the same run with the defaults does not."""
    sc = ts.scene("lateral")

    def warnings(params):
        log = Log()
        with slave(fmu_path, log) as s:
            s.setup(parameters={**PARAMETERS, **params}, inputs=sc.inputs_at(0.0))
            t = 0.0
            for _ in range(20):
                s.set(sc.inputs_at(t))
                status_of(s.fmu, t, 0.01)
                t += 0.01
        return log.with_status(WARNING)

    assert warnings({}) == []
    tight = warnings({"guard.minJacobianWarning": 0.9999})
    assert any("liquid.minJacobian" in w for w in tight), tight
