"""Reacher variants: registered ids, targets in their quadrants, clear errors, headless renders."""
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import renaissance.envs  # noqa: F401

ID = "renaissance/ReacherQuadrants-v0"


@pytest.mark.parametrize(
    "quadrants, ok",
    [((1,), lambda x, y: (x >= 0) & (y >= 0)), ((2,), lambda x, y: (x <= 0) & (y >= 0)),
     ((1, 2), lambda x, y: y >= 0), ((3, 4), lambda x, y: y <= 0)],
)
def test_targets_stay_in_their_quadrants(quadrants, ok):
    env = gym.make(ID, quadrants=quadrants)
    targets = np.array([env.reset(seed=s)[0][:2] for s in range(300)])
    assert ok(targets[:, 0], targets[:, 1]).all()
    assert (np.abs(targets) <= 0.27 + 1e-6).all()
    if quadrants == (1, 2):  # both quadrants are actually visited
        assert (targets[:, 0] > 0).mean() > 0.3 and (targets[:, 0] < 0).mean() > 0.3
    # the observation's target matches the simulator's target
    env.reset(seed=0)
    obs = env.unwrapped.robot.calc_state()
    np.testing.assert_allclose(obs[:2], env.unwrapped.target_position())


def test_spaces_and_episode_length_match_table_1():
    env = gym.make(ID, quadrants=(1,))
    assert env.observation_space.shape == (9,) and env.action_space.shape == (2,)
    env.reset(seed=0)
    steps, done = 0, False
    while not done:
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        steps, done = steps + 1, term or trunc
    assert steps == 150


def test_same_seed_same_target():
    env = gym.make(ID, quadrants=(1, 2))
    assert np.array_equal(env.reset(seed=5)[0], env.reset(seed=5)[0])


@pytest.mark.parametrize("bad", [(5,), (), (1, 1), (0,)])
def test_invalid_quadrants_raise(bad):
    with pytest.raises(ValueError, match="quadrants must be distinct values among 1, 2, 3, 4"):
        gym.make(ID, quadrants=bad)


def test_headless_render_and_check_env():
    env = gym.make(ID, quadrants=(1,), render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8 and frame.std() > 0
    check_env(gym.make(ID, quadrants=(2,)).unwrapped, skip_render_check=True)
