"""How the trained policies move: joint motion (HalfCheetah's kinematics claims) and where a
FetchReach policy takes the gripper.

**Joint motion.** The paper says of HalfCheetah that "the retrained parent agents still exhibit very similar
kinematics to what they learned from their original training domain", while "both the fused agent
and the new agent display the desired kinematics of the new domain, which has less joint
rigidity". It shows renders and gives no number. Here a policy's kinematics is its **joint-motion
profile**: per joint, the standard deviation of the joint's position (pybullet's position scaled
to ``[-1, 1]`` between the joint's limits) over deterministic evaluation episodes. A rigid joint
moves little. Parents are measured on their own variant and the arms after retraining on the new
domain, on the episodes of the protocol's own evaluation (the same seeds).
``summaries.profile_distances`` and ``claims.halfcheetah_kinematics`` compare the profiles.

**Reach.** FetchReach's sparse reward says only whether the gripper ended within 5 cm of the goal.
A policy's reach profile says where it went instead: the gripper's distance to the goal at the
episode's end and at its closest, how far the gripper travelled from where it started, and the
share of action components at the bounds of the action box (a policy that keeps its actions at their
bounds is not reaching for anything). Parents and arms are measured as for joint motion.
"""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from renaissance.envs.locomotion import joint_positions
from renaissance.paper.configs import ARMS, PARENTS
from renaissance.rl.episodes import make_env, play_episode, rollout_observations
from renaissance.rl.protocol import evaluated_on
from renaissance.rl.taskconfig import TaskConfig
from renaissance.sweeps.folder import SweepFolder

VERSION = 1  # of the procedure; part of the cache file name
EPISODES = 2  # per policy: the first two of its evaluation episodes
REACH_MEASURES = ("final distance", "closest distance", "travel", "success", "saturated")


def joint_motion(model, env_id: str, env_kwargs: dict, episodes: int, seed: int, stats=None) -> dict[str, float]:
    """``{joint name: std of its scaled position}`` over ``episodes`` deterministic episodes of
    ``model`` (episode ``k`` reset with ``seed + k``), joints in action order."""
    env = make_env(env_id, env_kwargs)
    env.reset(seed=seed)
    names = list(env.unwrapped.power_coefficients())
    env.close()
    positions = joint_positions(rollout_observations(model, env_id, env_kwargs, episodes, seed, stats), len(names))
    return dict(zip(names, positions.std(axis=0).astype(float).tolist()))


def reach_profile(model, env_id: str, env_kwargs: dict, episodes: int, seed: int, stats=None) -> dict[str, float]:
    """Means over ``episodes`` deterministic episodes (episode ``k`` reset with ``seed + k``) of a
    goal env (FetchReach): ``final distance`` and ``closest distance`` of the gripper
    (``achieved_goal``) to the goal, in m; ``travel``, the gripper's distance from its start at the
    end, in m; ``success``, the final ``is_success``; ``saturated``, the share of action components
    (``model.predict``'s, clipped to the action box) within 1e-3 of a bound."""
    env = make_env(env_id, env_kwargs)
    low, high = env.action_space.low, env.action_space.high
    rows = []
    for k in range(episodes):
        steps = list(play_episode(env, model, seed + k, stats))
        distances = [float(np.linalg.norm(s.next_obs["achieved_goal"] - s.next_obs["desired_goal"])) for s in steps]
        actions = np.clip(np.array([s.action for s in steps], dtype=np.float64), low, high)
        start = np.asarray(steps[0].obs["achieved_goal"], dtype=np.float64)
        rows.append([distances[-1], min(distances), float(np.linalg.norm(steps[-1].next_obs["achieved_goal"] - start)),
                     float(steps[-1].info.get("is_success", np.nan)),
                     np.mean((actions <= low + 1e-3) | (actions >= high - 1e-3))])
    env.close()
    return dict(zip(REACH_MEASURES, np.mean(rows, axis=0).astype(float).tolist()))


def scripted_reach(task: TaskConfig, episodes: int | None = None, seed: int = 0) -> dict[str, dict[str, float]]:
    """Reach profiles of the scripted ``envs.fetch.TowardGoal`` controller on each domain of ``task``
    (``parent 1``, ``parent 2``, ``new domain``), over ``episodes`` (default ``task.eval_episodes``)."""
    from renaissance.envs.fetch import TowardGoal  # here: importing this module should not load MuJoCo

    episodes = task.eval_episodes if episodes is None else episodes
    return {name: reach_profile(TowardGoal(), task.env_id, kwargs, episodes, seed) for name, kwargs in task.domains().items()}


def _seed_profiles(task: TaskConfig, scale: str, seed: int, measure: Callable[..., dict[str, float]],
                   path_name: str, labels: tuple[str, str], episodes: int) -> dict[str, dict[str, float]]:
    """``measure`` of seed ``seed``'s parents (own variant) and arms after retraining (new domain),
    on the first ``episodes`` of their evaluation episodes: ``{job name: {key: value}}``, cached as
    ``path_name`` next to the seed's jobs (``labels`` name the stored key and value lists)."""
    keys_label, values_label = labels
    run = SweepFolder(task, scale)

    def profiles() -> dict[str, dict[str, float]]:
        out: dict[str, dict[str, float]] = {}
        for name in PARENTS + ARMS:
            model, stats = run.model(seed, name)
            env_kwargs, first, _ = evaluated_on(task, seed, name)
            out[name] = measure(model, task.env_id, env_kwargs, episodes, first, stats)
        return out

    def encode(out: dict[str, dict[str, float]]) -> dict[str, Any]:
        keys = list(out["parent 1"])  # as lists: JSON files here sort their keys; jobs and keys keep their order
        return {keys_label: keys, values_label: [[job, [p[k] for k in keys]] for job, p in out.items()]}

    def decode(stored: dict[str, Any]) -> dict[str, dict[str, float]]:
        return {job: dict(zip(stored[keys_label], values)) for job, values in stored[values_label]}

    return run.derived(seed, path_name, profiles, encode, decode)


def seed_motion(task: TaskConfig, scale: str, seed: int) -> dict[str, dict[str, float]]:
    """Joint-motion profiles of seed ``seed``'s parents (own variant) and arms after retraining
    (new domain): ``{job name: {joint: std}}`` over their first ``EPISODES`` evaluation episodes
    (fewer if the task evaluates fewer), cached next to the seed's jobs."""
    # late-bound (a lambda, not the function): a test's monkeypatch of the module's name reaches it
    return _seed_profiles(task, scale, seed, lambda *a: joint_motion(*a), f"kinematics_v{VERSION}.json",
                          ("joints", "std"), min(EPISODES, task.eval_episodes))


def seed_reach(task: TaskConfig, scale: str, seed: int) -> dict[str, dict[str, float]]:
    """Reach profiles of seed ``seed``'s parents (own variant) and arms after retraining (new
    domain): ``{job name: {measure: mean}}`` (``REACH_MEASURES``) over all ``task.eval_episodes`` of
    the protocol's evaluation episodes (50 steps each: cheap), cached next to the seed's jobs."""
    return _seed_profiles(task, scale, seed, lambda *a: reach_profile(*a), f"reach_v{VERSION}.json",
                          ("measures", "mean"), task.eval_episodes)


__all__ = ["EPISODES", "REACH_MEASURES", "joint_motion", "reach_profile", "scripted_reach", "seed_motion", "seed_reach"]
