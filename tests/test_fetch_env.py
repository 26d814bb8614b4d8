"""FetchReach goal regions: goals stay in their region, seeds reproduce, Table I's spaces, clear errors."""
import gymnasium as gym
import numpy as np
import pytest

import renaissance.envs  # noqa: F401
from renaissance.envs.fetch import view_coordinates

ID = "renaissance/FetchReachRegions-v0"
BOTTOM_LEFT = (((-1.0, 0.0), (-1.0, 0.0)),)
CORNERS = tuple(((h0, h1), (v0, v1)) for h0, h1 in ((-1, -0.5), (0.5, 1)) for v0, v1 in ((-1, -0.5), (0.5, 1)))


def goals(env, n=200):
    out = []
    for s in range(n):
        obs, _ = env.reset(seed=s)
        out.append(obs["desired_goal"] - env.unwrapped.initial_gripper_xpos)
    return view_coordinates(np.array(out))


def test_goals_stay_in_their_region():
    hv = goals(gym.make(ID, include=BOTTOM_LEFT))
    assert (hv[:, 0] <= 0).all() and (hv[:, 1] <= 0).all()
    hv = goals(gym.make(ID, include=(((-1.0, 1.0), (-1.0, 1.0)),), exclude=CORNERS))
    corner = (np.abs(hv[:, 0]) > 0.5) & (np.abs(hv[:, 1]) > 0.5)
    assert not corner.any()
    assert (hv[:, 0] < 0).mean() > 0.3 and (hv[:, 0] > 0).mean() > 0.3  # both sides visited


def test_same_seed_same_goal_and_spaces_of_table_1():
    env = gym.make(ID, include=BOTTOM_LEFT)
    a, _ = env.reset(seed=7)
    b, _ = env.reset(seed=7)
    assert np.array_equal(a["desired_goal"], b["desired_goal"])
    sizes = {k: s.shape[0] for k, s in env.observation_space.spaces.items()}
    assert sizes == {"achieved_goal": 3, "desired_goal": 3, "observation": 10} and sum(sizes.values()) == 16
    assert env.action_space.shape == (4,) and env.spec.max_episode_steps == 50
    _, reward, *_ = env.step(env.action_space.sample())
    assert reward in (0.0, -1.0)


@pytest.mark.parametrize("kwargs, message", [
    (dict(include=(((0.5, 0.2), (0, 1)),)), "must satisfy -1 <= h0 < h1 <= 1"),
    (dict(include=(((-2, 0), (0, 1)),)), "must satisfy"),
    (dict(include=((0, 1),)), "each box must be"),
    (dict(include=()), "at least one box"),
    (dict(include=BOTTOM_LEFT, exclude=BOTTOM_LEFT), "holds no goal"),
])
def test_invalid_regions_raise(kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make(ID, **kwargs)


def test_renders_headless():
    env = gym.make(ID, include=BOTTOM_LEFT, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.std() > 0


# The cached joint reads against the stock FetchReach-v4, byte for byte over 1,000 steps and 20 resets,
# with the simulator state they leave: tests/test_batched_envs.py.
