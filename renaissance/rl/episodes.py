"""Playing the project's envs: making them, deterministic episodes, evaluation returns, rollouts.

What ``renaissance.rl.protocol`` evaluates with, and what the renders, kinematics and benches replay:
episode ``k`` of an evaluation is reset with ``seed + k``, and an episode is its ``Step``s.
"""
from __future__ import annotations

from collections.abc import Iterator
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from renaissance.fusion.observations import ObsStats, flatten_obs


def make_env(env_id: str, env_kwargs: dict[str, Any], render_mode: str | None = None) -> gym.Env:
    """``gym.make`` of one of the project's registered variants."""
    import renaissance.envs  # noqa: F401  (registers the variants)

    return gym.make(env_id, render_mode=render_mode, **env_kwargs)


def make_vec_env(env_id: str, env_kwargs: dict[str, Any], seed: int, normalize: bool,
                 stats: ObsStats | None = None) -> DummyVecEnv | VecNormalize:
    """One Monitor-wrapped env in a DummyVecEnv (optionally VecNormalize, started from ``stats``)."""
    venv = DummyVecEnv([lambda: Monitor(make_env(env_id, env_kwargs))])
    venv.seed(seed)
    if normalize:
        venv = VecNormalize(venv, norm_obs=True, norm_reward=False)
        if stats is not None:
            stats.apply_to(venv)
    return venv


def normalize_obs(obs: np.ndarray | dict[str, np.ndarray], stats: ObsStats | None) -> np.ndarray | dict[str, np.ndarray]:
    """What a VecNormalize with ``stats`` would feed the policy (``obs`` unchanged for None; a
    Dict observation key by key)."""
    if stats is None:
        return obs
    if stats.keys is not None:
        return {k: np.clip((np.asarray(obs[k]) - m) / np.sqrt(v + stats.epsilon), -stats.clip_obs,
                           stats.clip_obs).astype(np.float32) for k, (m, v) in stats.per_key().items()}
    return np.clip((obs - stats.mean) / stats.std, -stats.clip_obs, stats.clip_obs).astype(np.float32)


class Step(NamedTuple):
    """One step of an episode: the observation acted on, the action, what the env returned."""
    obs: Any
    action: np.ndarray
    reward: float
    done: bool
    info: dict[str, Any]
    next_obs: Any


def play_episode(env: gym.Env, model: PPO, seed: int, stats: ObsStats | None = None) -> Iterator[Step]:
    """One deterministic episode of ``model`` (anything with SB3's ``predict``) in ``env``, reset
    with ``seed``: its ``Step``s, one at a time."""
    obs, _ = env.reset(seed=seed)
    done = False
    while not done:
        action, _ = model.predict(normalize_obs(obs, stats), deterministic=True)
        next_obs, reward, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        yield Step(obs, action, float(reward), done, info, next_obs)
        obs = next_obs


def _torso_x(env: gym.Env) -> float | None:
    """The walker's torso position along the track (pybullet's walkers), else None."""
    robot = getattr(env.unwrapped, "robot", None)
    xyz = getattr(robot, "body_xyz", None)
    return None if xyz is None else float(xyz[0])


def evaluate_episodes(model: PPO, env_id: str, env_kwargs: dict[str, Any], episodes: int, seed: int,
                      stats: ObsStats | None = None, behaviour: list[dict[str, Any]] | None = None
                      ) -> tuple[list[float], list[float] | None]:
    """Returns of ``episodes`` deterministic episodes (episode ``k`` is reset with ``seed + k``), and
    each episode's final ``info["is_success"]`` where the env reports one (FetchReach), else None.

    ``behaviour``: a list that gets, per episode, what the body did beside the return (it changes no
    number): ``steps``, ``terminated`` (the simulator ended it early), ``positive reward steps``
    (Reacher: steps at the target), and where the env has them ``metres`` (a walker's torso travel
    along the track) and ``success steps`` (steps with ``info["is_success"]``)."""
    env = make_env(env_id, env_kwargs)
    returns, successes = [], []
    for k in range(episodes):
        total, info, steps, positive, success_steps, terminated = 0.0, {}, 0, 0, 0, False
        obs, _ = env.reset(seed=seed + k)  # play_episode's loop, with the torso read at the reset
        x0 = _torso_x(env)
        done = False
        while not done:
            action, _ = model.predict(normalize_obs(obs, stats), deterministic=True)
            obs, reward, terminated, truncated, info = env.step(action)
            done = terminated or truncated
            total += float(reward)
            steps += 1
            positive += float(reward) > 0
            success_steps += bool(info.get("is_success", False))
        returns.append(total)
        if "is_success" in info:
            successes.append(float(info["is_success"]))
        if behaviour is not None:
            row: dict[str, Any] = {"steps": steps, "terminated": bool(terminated), "positive reward steps": int(positive)}
            if x0 is not None:
                row["metres"] = _torso_x(env) - x0
            if "is_success" in info:
                row["success steps"] = int(success_steps)
            behaviour.append(row)
    env.close()
    return returns, (successes if len(successes) == episodes else None)


def evaluate(model: PPO, env_id: str, env_kwargs: dict[str, Any], episodes: int, seed: int,
             stats: ObsStats | None = None) -> list[float]:
    """Returns of ``episodes`` deterministic episodes; episode ``k`` is reset with ``seed + k``."""
    return evaluate_episodes(model, env_id, env_kwargs, episodes, seed, stats)[0]


def rollout_observations(model: PPO, env_id: str, env_kwargs: dict[str, Any], episodes: int, seed: int,
                         stats: ObsStats | None = None) -> np.ndarray:
    """Raw observations ``(T, obs_dim)`` of ``episodes`` deterministic episodes of ``model`` (Dict
    observations flattened as the policy reads them, ``policies.flatten_obs``)."""
    env = make_env(env_id, env_kwargs)
    out = [flatten_obs(step.obs, env.observation_space)
           for k in range(episodes) for step in play_episode(env, model, seed + k, stats)]
    env.close()
    return np.asarray(out, dtype=np.float64)
