"""The faster simulators change no number: every variant family, byte for byte, against the stock calls.

Each run takes random actions (some beyond the action box, which the envs clip) for thousands of
steps with the resets its episodes end in, and records every observation, reward, termination,
truncation, info and, for the locomotion robots, the feet contacts; the batched env's record must
equal the stock one's exactly.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import renaissance.envs  # noqa: F401  (registers the variants)
from renaissance.paper.configs import CONFIGS as TASKS
from renaissance.rl.taskconfig import kw

STEPS = 1500


def record(env: gym.Env, steps: int = STEPS, seed: int = 0) -> list:
    rng = np.random.default_rng(seed)
    u = env.unwrapped

    def obs_bytes(obs):
        return tuple(np.asarray(v).tobytes() for v in obs.values()) if isinstance(obs, dict) else obs.tobytes()

    obs, _ = env.reset(seed=seed)
    out, resets = [obs_bytes(obs)], 0
    for _ in range(steps):
        action = rng.uniform(-1.3, 1.3, env.action_space.shape).astype(env.action_space.dtype)
        obs, reward, terminated, truncated, info = env.step(action)
        out.append((obs_bytes(obs), np.asarray(reward).tobytes(), terminated, truncated, repr(info)))
        if hasattr(u, "robot") and hasattr(u.robot, "feet_contact"):
            out.append(u.robot.feet_contact.tobytes())
        if terminated or truncated:
            obs, _ = env.reset()
            out.append(obs_bytes(obs))
            resets += 1
    env.close()
    return out, resets


def variants(task: str) -> list[dict]:
    config = TASKS[task]()
    return [kw(config.parent_kwargs[0]), kw(config.parent_kwargs[1]), kw(config.new_kwargs)]


@pytest.mark.parametrize("task", ["walker2d", "halfcheetah", "reacher"])
def test_batched_pybullet_envs_equal_the_stock_calls_byte_for_byte(task):
    env_id = TASKS[task]().env_id
    limit = min(300, gym.spec(env_id).max_episode_steps)  # shorter episodes: more resets compared
    for k, env_kwargs in enumerate(variants(task)):
        fast, resets = record(gym.make(env_id, max_episode_steps=limit, **env_kwargs), seed=k)
        stock, _ = record(gym.make(env_id, max_episode_steps=limit, fast=False, **env_kwargs), seed=k)
        assert resets >= STEPS // limit
        assert len(fast) == len(stock)
        first = next((i for i, (a, b) in enumerate(zip(fast, stock)) if a != b), None)
        assert first is None, f"{task} {env_kwargs}: record {first} differs"


@pytest.mark.parametrize("ours, stock", [("Walker2DPower-v0", "Walker2DBulletEnv"),
                                         ("HalfCheetahPower-v0", "HalfCheetahBulletEnv")])
def test_batched_robots_with_stock_coefficients_equal_pybullet_envs_gymnasium(ours, stock):
    from gymnasium.wrappers import TimeLimit
    from pybullet_envs_gymnasium import gym_locomotion_envs

    fast, _ = record(gym.make(f"renaissance/{ours}"), 500)
    theirs, _ = record(TimeLimit(getattr(gym_locomotion_envs, stock)(), 1000), 500)
    assert fast == theirs


def test_fast_false_gives_the_stock_robot():
    env = gym.make("renaissance/Walker2DPower-v0", fast=False).unwrapped
    from renaissance.envs._batched import BatchedWalker

    assert not isinstance(env.robot, BatchedWalker)
    assert isinstance(gym.make("renaissance/Walker2DPower-v0").unwrapped.robot, BatchedWalker)


def test_fetchreach_utils_equal_the_stock_env_byte_for_byte_and_leave_the_same_state():
    from renaissance.envs.fetch import CachedJointReads

    ours, stock = gym.make("renaissance/FetchReachRegions-v0"), gym.make("FetchReach-v4")  # whole cube: same goals
    assert isinstance(ours.unwrapped._utils, CachedJointReads)
    assert not isinstance(gym.make("renaissance/FetchReachRegions-v0", fast=False).unwrapped._utils, CachedJointReads)
    a, resets = record(ours, 1000)
    b, _ = record(stock, 1000)
    assert resets == 20 and a == b
    for field in ("qpos", "qvel", "mocap_pos", "mocap_quat", "ctrl"):
        assert getattr(ours.unwrapped.data, field).tobytes() == getattr(stock.unwrapped.data, field).tobytes(), field


def test_fetchreach_utils_refuse_nothing_the_stock_ones_take():
    env = gym.make("renaissance/FetchReachRegions-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises(AssertionError, match="not part of the model"):
        env._utils.get_site_xpos(env.model, env.data, "no such site")
    with pytest.raises(AssertionError, match="not part of the model"):
        env._utils.set_joint_qpos(env.model, env.data, "no such joint", 0.0)
