"""The scenes module alone (no FMU needed): the paper's scenes and the input tables fmpy takes."""

import math

import numpy as np
import pytest

import tankslosh as scenes


def test_paper_scenes_as_in_the_paper():
    """§5.1: lateral 0.5 Hz, 0.1 m, 4 s; §5.2: longitudinal 0.1 Hz, 1 m, 20 s."""
    lat = scenes.scene("lateral")
    assert (lat.axis, lat.frequency, lat.amplitude, lat.stop_time) == ("tank.y", 0.5, 0.1, 4.0)
    lon = scenes.scene("longitudinal")
    assert (lon.axis, lon.frequency, lon.amplitude, lon.stop_time) == ("tank.x", 0.1, 1.0, 20.0)
    assert scenes.PAPER_SCENES == ("lateral", "longitudinal")


@pytest.mark.parametrize("name", scenes.PAPER_SCENES)
def test_input_table_columns_and_values(name):
    sc = scenes.scene(name)
    table = scenes.input_table(sc, 0.01)
    assert table.dtype.names == ("time", *scenes.INPUTS)
    t = table["time"]
    assert t[0] == 0.0 and t[-1] == sc.stop_time and t.size == round(sc.stop_time / 0.01) + 1
    assert np.all(np.diff(t) > 0)  # no duplicate times: fmpy would see them as input events
    omega = 2 * math.pi * sc.frequency
    np.testing.assert_allclose(table[sc.axis], sc.amplitude * np.sin(omega * t), rtol=0, atol=1e-15)
    vcol = scenes.VELOCITY_INPUTS[scenes.POSE_INPUTS.index(sc.axis)]
    np.testing.assert_allclose(table[vcol], sc.amplitude * omega * np.cos(omega * t), rtol=0, atol=1e-15)
    for col in scenes.INPUTS:
        if col not in (sc.axis, vcol):
            assert np.all(table[col] == 0.0), col


@pytest.mark.parametrize("name", scenes.PAPER_SCENES)
def test_velocity_columns_are_the_derivative_of_the_pose(name):
    sc = scenes.scene(name)
    dt = 1e-4
    table = scenes.input_table(sc.with_(stop_time=1.0), dt)
    for p, v in zip(scenes.POSE_INPUTS, scenes.VELOCITY_INPUTS):
        fd = np.gradient(table[p], dt)
        scale = max(1.0, np.max(np.abs(table[v])))
        assert np.max(np.abs(fd[1:-1] - table[v][1:-1])) < 1e-6 * scale, p


def test_scene_overrides_and_inputs_at():
    sc = scenes.scene("lateral", stop_time=1.0, step=0.005)
    assert sc.stop_time == 1.0 and sc.step == 0.005 and scenes.scene("lateral").stop_time == 4.0
    values = sc.inputs_at(0.5)
    assert set(values) == set(scenes.INPUTS)
    assert values["tank.y"] == pytest.approx(0.1 * math.sin(math.pi * 0.5))
    with pytest.raises(KeyError):
        scenes.scene("no-such-scene")
    with pytest.raises(ValueError):
        scenes.input_table(sc, 0.3)  # 1 s is not a multiple of 0.3 s


def test_csv_round_trip(tmp_path):
    sc = scenes.scene("lateral", stop_time=0.1)
    table = scenes.input_table(sc)
    path = tmp_path / "t.csv"
    scenes.write_csv(str(path), table)
    back = scenes.read_csv(str(path))
    assert back.dtype.names == table.dtype.names
    for n in table.dtype.names:
        assert np.array_equal(back[n], table[n]), n  # %.17g round-trips exactly
