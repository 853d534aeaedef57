# SPDX-License-Identifier: MIT
"""earshot.env.SafetyFilterEnv: the Gymnasium API (reset/step tuples, spaces), determinism for
a seed, termination, truncation, and safety under random actions."""
import numpy as np
import pytest

from earshot.env import Box, SafetyFilterEnv


def test_api_shapes_and_types():
    env = SafetyFilterEnv()
    obs, info = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape == (13,) and obs.dtype == np.float64
    assert env.action_space.shape == (2,)
    assert env.observation_space.contains(obs)
    a = env.action_space.sample()
    assert env.action_space.contains(a)
    obs2, reward, terminated, truncated, info = env.step(a)
    assert obs2.shape == obs.shape
    assert isinstance(reward, float) and isinstance(terminated, bool) and isinstance(truncated, bool)
    assert {"u", "u_nom", "status", "relaxation", "h1", "min_distance_m", "distance_to_goal_m"} <= set(info)
    assert info["u"].shape == (2,) and info["steps"] == 1


def test_same_seed_same_episode():
    def episode(seed):
        env = SafetyFilterEnv(perturbation=1.0, risk=lambda t: 1.0 if t > 2.0 else 0.0)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(50):
            obs, *_ = env.step(env.action_space.sample())
            out.append(obs)
        return np.array(out)

    np.testing.assert_array_equal(episode(3), episode(3))
    assert not np.array_equal(episode(3), episode(4))


def test_goal_reached_terminates():
    layout = {"obstacles": [], "walls": [], "start": (0.0, 0.0, 0.0, 0.0), "goal": (2.0, 0.0)}
    env = SafetyFilterEnv(layout)
    obs, _ = env.reset()
    total = 0.0
    for _ in range(200):
        obs, reward, terminated, truncated, info = env.step([1.0, 0.0])
        total += reward
        if terminated or truncated:
            break
    assert terminated and not truncated and info["distance_to_goal_m"] <= 0.25
    assert total > 10.0


def test_truncation_and_random_actions_stay_safe():
    env = SafetyFilterEnv(perturbation=1.5, risk=1.0, max_steps=120)
    rng = np.random.default_rng(1)
    for seed in range(5):
        env.reset(seed=seed)
        for k in range(120):
            _, _, terminated, truncated, info = env.step(rng.uniform(-1, 1, 2))
            assert info["min_distance_m"] > 0.0
            if terminated or truncated:
                break
        assert terminated or truncated


def test_from_scenario_file(scenarios):
    env = SafetyFilterEnv(scenarios / "paper-s2.toml")
    obs, _ = env.reset()
    assert obs.shape == (7 + 3 * 2,)
    np.testing.assert_allclose(obs[:4], [1.0, 1.0, 0.0, 0.0])


def test_bad_actions_and_settings():
    env = SafetyFilterEnv()
    env.reset()
    with pytest.raises(ValueError):
        env.step([np.nan, 0.0])
    with pytest.raises(ValueError):
        env.step([1.0, 0.0, 0.0])
    with pytest.raises(ValueError):
        SafetyFilterEnv(risk=2.0)
    with pytest.raises(ValueError):
        Box([0, 0], [1])
