"""Robots stepped ahead together (``envs._lockstep``) change no number, byte for byte.

Several envs of every walker variant family, mixed in one lockstep (as a population's units mix
parents and arms), take random actions (some beyond the box) for thousands of steps with their
resets, once each on its own and once stepped ahead together; every observation, reward,
termination, info, feet contact, the robot state a step leaves and the simulator's joint states
must be equal. A population trained a few updates both ways must end with equal parameters and
Adam state.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

import renaissance.envs  # noqa: F401  (registers the variants)
from renaissance.envs._lockstep import step_ahead
from renaissance.paper.configs import CONFIGS as TASKS
from renaissance.rl.taskconfig import kw

STEPS = 1200
LIMIT = 300  # shorter episodes than the tasks': more resets compared


def envs_of(tasks: tuple[str, ...]) -> list[gym.Env]:
    out = []
    for task in tasks:
        config = TASKS[task]()
        for env_kwargs in (kw(config.parent_kwargs[0]), kw(config.parent_kwargs[1]), kw(config.new_kwargs)):
            out.append(gym.make(config.env_id, max_episode_steps=LIMIT, **env_kwargs))
    return out


def robot_bytes(env: gym.Env) -> tuple:
    u = env.unwrapped
    r = u.robot
    joints = r._joints
    sim = u._p.getJointStates(joints.body, joints.indices)
    return (r.feet_contact.tobytes(), np.asarray(r.joint_speeds).tobytes(), r.joints_at_limit,
            np.array(r.body_xyz).tobytes(), r.body_real_xyz.tobytes(), r.body_rpy,
            np.float64(r.walk_target_dist).tobytes(), np.float64(r.walk_target_theta).tobytes(),
            np.float64(u.potential).tobytes(), repr(u.rewards), repr(u.reward), repr(sim))


def record(envs: list[gym.Env], together: bool, steps: int = STEPS) -> tuple[list, int]:
    rng = np.random.default_rng(0)
    out, resets = [], 0
    for k, env in enumerate(envs):
        obs, _ = env.reset(seed=k)
        out.append(obs.tobytes())
    for _ in range(steps):
        actions = [rng.uniform(-1.3, 1.3, e.action_space.shape).astype(np.float32) for e in envs]
        if together:
            assert all(step_ahead([e.unwrapped for e in envs], actions))
        for env, a in zip(envs, actions):
            obs, reward, terminated, truncated, info = env.step(a)
            out.append((obs.tobytes(), np.asarray(reward).tobytes(), terminated, truncated, repr(info), robot_bytes(env)))
            if terminated or truncated:
                obs, _ = env.reset()
                out.append(obs.tobytes())
                resets += 1
    for env in envs:
        env.close()
    return out, resets


def test_robots_stepped_ahead_together_equal_their_own_steps_byte_for_byte():
    # One mixed lockstep: both robot families, three variants each. It holds every case a lockstep of
    # one family would (the same robots, stepped together), so no per-family run repeats it.
    tasks = ("walker2d", "halfcheetah")
    alone, resets = record(envs_of(tasks), together=False)
    together, _ = record(envs_of(tasks), together=True)
    assert resets >= len(tasks) * 3 * (STEPS // LIMIT)
    assert len(alone) == len(together)
    first = next((i for i, (a, b) in enumerate(zip(alone, together)) if a != b), None)
    assert first is None, f"record {first} differs"


def test_a_step_with_another_action_than_the_one_stepped_ahead_is_refused():
    env = gym.make("renaissance/Walker2DPower-v0")
    env.reset(seed=0)
    a = np.zeros(6, dtype=np.float32)
    step_ahead([env.unwrapped], [a])
    with pytest.raises(RuntimeError, match="computed ahead"):
        env.step(np.ones(6, dtype=np.float32))
    env.reset(seed=0)  # a reset abandons a step computed ahead
    step_ahead([env.unwrapped], [a])
    env.reset(seed=0)
    env.step(np.ones(6, dtype=np.float32))


def test_envs_that_cannot_step_ahead_are_left_alone():
    stock = gym.make("renaissance/Walker2DPower-v0", fast=False)
    reacher = gym.make("renaissance/ReacherQuadrants-v0")
    fast = gym.make("renaissance/Walker2DPower-v0")
    for e in (stock, reacher, fast):
        e.reset(seed=0)
    actions = [np.zeros(6, np.float32), np.zeros(2, np.float32), np.zeros(6, np.float32)]
    assert step_ahead([e.unwrapped for e in (stock, reacher, fast)], actions) == [False, False, True]
    with pytest.raises(ValueError, match="2 envs but 1 actions"):
        step_ahead([stock.unwrapped, fast.unwrapped], actions[:1])


def test_a_population_trains_bitwise_the_same_with_its_robots_stepped_together():
    from stable_baselines3.common.env_util import make_vec_env

    from renaissance.rl.population.sb3 import ahead_groups
    from renaissance.rl.population.trainer import Population
    from renaissance.rl.training import PPOConfig, new_ppo, one_thread

    config = TASKS["walker2d"]()
    ppo = PPOConfig(n_steps=256, batch_size=64, n_epochs=2)

    def trained(together: bool) -> list:
        models = []
        for k, env_kwargs in enumerate((kw(config.parent_kwargs[0]), kw(config.new_kwargs), kw(config.new_kwargs))):
            venv = make_vec_env(config.env_id, env_kwargs=env_kwargs, seed=10 + k, n_envs=1)
            models.append(new_ppo(ppo, venv, seed=10 + k))
        pop = Population(models, seeds=[10, 11, 12], step_together=together)
        assert pop.step_together == together and len(ahead_groups([m.get_env() for m in models])) == 1  # the path runs
        with one_thread():  # as a sweep's unit runs (torch's threads would fight on 2 cores)
            pop.learn(3 * 256)
        return [(m.policy.state_dict(), m.policy.optimizer.state_dict()) for m in models]

    a, b = trained(False), trained(True)
    for (pa, oa), (pb, ob) in zip(a, b):
        assert pa.keys() == pb.keys()
        assert all(torch.equal(pa[n], pb[n]) for n in pa)
        for sa, sb in zip(oa["state"].values(), ob["state"].values()):
            assert all(torch.equal(torch.as_tensor(sa[n]), torch.as_tensor(sb[n])) for n in sa)
