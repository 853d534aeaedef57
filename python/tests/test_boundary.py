# SPDX-License-Identifier: MIT
"""The binding boundary's edge cases: byte order, returned arrays a caller changes, argument
kinds that look alike (numpy integers, non-string keys, type attributes), shapes of empty
arrays, and messages that stay one line whatever the caller's names hold."""
import numpy as np
import pytest

import earshot

STATE = [2.6, 2.7, 0.5, 0.0]
GOAL = [8.0, 2.75]
OBSTACLES = [[3.5, 2.75, 0.4, 0.0]]


def elliptical():
    return earshot.SafetyFilter(earshot.FilterParams(mode="elliptical"))


@pytest.mark.parametrize("dtype", [">f8", ">f4", "<f8", "<f4"])
def test_byte_order_does_not_change_a_step(dtype):
    want, _ = elliptical().step(STATE, GOAL, obstacles=OBSTACLES)
    got, _ = elliptical().step(np.array(STATE, dtype), np.array(GOAL, dtype),
                               obstacles=np.array(OBSTACLES, dtype))
    assert np.array_equal(got, want)
    assert want[0] < 0.0  # the obstacle ahead makes the filter brake: the inputs were read


@pytest.mark.parametrize("dtype", [">f8", ">f4"])
def test_byte_order_does_not_change_a_qp(dtype):
    want = earshot.qp.solve([0.5, 0.5], normals=[[1.0, 0.0]], offsets=[0.8]).u
    got = earshot.qp.solve(np.array([0.5, 0.5], dtype), normals=np.array([[1.0, 0.0]], dtype),
                           offsets=np.array([0.8], dtype)).u
    assert np.array_equal(got, want)
    assert want[0] == pytest.approx(0.8)


def test_a_returned_command_changed_by_its_holder_never_reaches_the_next_step():
    f = elliptical()
    want, _ = elliptical().step(STATE, GOAL, obstacles=OBSTACLES)
    for change in ("freeze", "retype", "resize"):
        u, info = f.step(STATE, GOAL, obstacles=OBSTACLES)
        if change == "freeze":
            u.flags.writeable = False
        elif change == "retype":
            u.dtype = np.float32
        else:
            u.resize((0,), refcheck=False)
        del u, info
        f.reset()
        got, _ = f.step(STATE, GOAL, obstacles=OBSTACLES)
        assert got.dtype == np.float64 and got.shape == (2,) and got.flags.writeable
        assert np.array_equal(got, want), change


def test_numpy_integers_are_integers():
    earshot.SafetyFilter(period_us=np.int64(50000))
    earshot.Detector("robust", np.int32(16000))
    with pytest.raises(ValueError, match="period_us must be an integer"):
        earshot.SafetyFilter(period_us=True)
    with pytest.raises(ValueError, match="period_us must be an integer"):
        earshot.SafetyFilter(period_us=100000.0)


def test_parameter_names_are_the_filters_own():
    with pytest.raises(ValueError, match="unknown parameter 'mro'"):
        earshot.FilterParams(mro=1)
    with pytest.raises(ValueError, match="keys must be strings"):
        earshot.SafetyFilter({1: 2})
    assert earshot.FilterParams(c1=2.0).c1 == 2.0


@pytest.mark.parametrize("shape", [(2, 0), (0, 5, 7), (0, 2)])
def test_empty_arrays_of_the_wrong_shape_are_not_no_obstacles(shape):
    with pytest.raises(ValueError, match="obstacles must have shape"):
        elliptical().step(STATE, GOAL, obstacles=np.zeros(shape))


@pytest.mark.parametrize("shape", [(0,), (0, 3), (0, 4)])
def test_empty_arrays_of_the_right_shape_are_no_obstacles(shape):
    u, info = elliptical().step(STATE, GOAL, obstacles=np.zeros(shape))
    assert len(info.obstacles["h1"]) == 0
    assert np.array_equal(u, elliptical().step(STATE, GOAL)[0])


@pytest.mark.parametrize("name", ["a\nb", "a\rb", "a\0b"])
def test_messages_stay_one_whole_line(name):
    with pytest.raises(ValueError) as e:
        earshot.FilterParams(**{name: 1})
    text = str(e.value)
    assert "\n" not in text and "\r" not in text and "\0" not in text
    assert text.endswith("'") and "b'" in text  # nothing after the odd character is lost


@pytest.mark.parametrize("path", ["/no\0such.toml", "/no\udcffsuch.toml", b"/bytes.toml"])
def test_paths_the_product_cannot_take(path):
    with pytest.raises(ValueError, match="scenario (path|must be a TOML file path)"):
        earshot.sim.run(path, trials=1)  # a ValueError naming what is wrong with the path


def test_environment_layouts():
    with pytest.raises(ValueError, match="needs 'start'"):
        earshot.env.SafetyFilterEnv({"goal": (1.0, 1.0)})
    with pytest.raises(ValueError, match="layout"):
        earshot.env.SafetyFilterEnv({"goal": (8, 2.75), "start": (1, 2.75, 0, 0), "obstacles": [[1, 2]]})
    env = earshot.env.SafetyFilterEnv({"goal": (8, 2.75), "start": (1, 2.75, 0, 0),
                                       "obstacles": [[3.5, 2.75, 0.4]]}, max_steps=np.int64(5))
    obs, info = env.reset(seed=1)
    assert np.all(np.isfinite(obs))


def test_detector_samples_the_product_cannot_take():
    d = earshot.Detector("robust", 16000)
    with pytest.raises(ValueError, match="not None"):
        d.process(None)
    with np.errstate(over="ignore"), pytest.raises(ValueError, match=r"samples\[1\] is not a finite float32"):
        d.process(np.array([0.0, 1e300]))  # finite in float64, beyond float32
    assert d.process(np.zeros(16000, np.float32)).dtype == np.uint8
