"""Population checkpoints: a unit's whole training state on disk every few rollouts, resumed bitwise.

A killed population unit (a session that ends, a Ctrl-C, a SIGKILL) used to lose every agent of
the unit: up to 25 jobs and two hours. ``Checkpoint`` saves, every ``every`` rollouts, all that
the rest of the training reads:

- the stacked parameters, Adam's state, each agent's noise and minibatch generators;
- each agent's SB3 bookkeeping (timesteps, updates, progress, last observation and episode start,
  episode-info buffers) and its training episodes so far;
- each env's wrappers by value: the ``Monitor``'s episode lists, ``VecNormalize``'s statistics;
- and each simulator where it stands, by replay: the env's random state before its last reset
  (or that the last reset was its first, seeded one) and the actions since. A resume builds the
  envs as the job always does, resets them, puts back the random state, resets again and replays
  those actions (at most one episode), which lands every simulator bitwise where it was:
  pybullet's resets restore one saved state and MuJoCo's set it whole, so a reset does not depend
  on the episodes before it (``tests/test_checkpoints.py`` checks the observations, and a killed
  and resumed unit's results against an uninterrupted one's, bitwise).

``Population.learn(..., checkpoint=...)`` calls ``attach`` before its first reset, ``load`` to
resume, and ``save`` after each rollout that is due. A file is written whole or not at all.
"""
from __future__ import annotations

import copy
import io
from collections import deque
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from renaissance.sweeps import cache

EVERY = 4
"""rollouts between checkpoints: a locomotion unit of 8 agents makes a rollout in about 10 s"""


class Recorder(gym.Wrapper):
    """Between a one-env VecEnv and its (Monitor-wrapped) env: what a replay needs to put the env
    back where it is. Changes no number: it passes every call through."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self.resets = 0
        self.rng_before: dict | None = None
        """the env's random state before its last reset (None: the last reset was its first here)"""
        self.actions: list[np.ndarray] = []
        """the actions since the last reset"""

    def reset(self, **kwargs):
        self.rng_before = None if self.resets == 0 else copy.deepcopy(self.env.unwrapped.np_random.bit_generator.state)
        self.resets += 1
        self.actions = []
        return self.env.reset(**kwargs)

    def step(self, action):
        self.actions.append(np.array(action, copy=True))
        return self.env.step(action)


def _dummy(venv) -> DummyVecEnv:
    inner = venv.venv if isinstance(venv, VecNormalize) else venv
    if type(inner) is not DummyVecEnv or len(inner.envs) != 1:
        raise ValueError(f"a checkpoint needs one-env DummyVecEnvs (or VecNormalize over one), got {type(inner).__name__}")
    return inner


def _one_env(obs):
    """A one-env VecEnv's observation (a batch of one, or a dict of them) without its batch axis."""
    return {key: v[0] for key, v in obs.items()} if isinstance(obs, dict) else obs[0]


def _monitor(env: gym.Env):
    while not hasattr(env, "episode_returns"):
        if not hasattr(env, "env"):
            return None
        env = env.env
    return env


class Checkpoint:
    """One unit's checkpoint file at ``path``, saved every ``every`` rollouts."""

    def __init__(self, path: str | Path, every: int | None = None):
        every = EVERY if every is None else every
        if every < 1:
            raise ValueError(f"a checkpoint interval is at least one rollout, got {every}")
        self.path, self.every, self.rollouts = Path(path), every, 0

    def exists(self) -> bool:
        return self.path.exists()

    def attach(self, population) -> None:
        """Put a ``Recorder`` between each agent's VecEnv and its env (before any reset)."""
        for m in population.models:
            inner = _dummy(m.get_env())
            if not isinstance(inner.envs[0], Recorder):
                inner.envs[0] = Recorder(inner.envs[0])

    def due(self) -> bool:
        self.rollouts += 1
        return self.rollouts % self.every == 0

    def save(self, population, target: int, episodes: list, seconds: float) -> None:
        """The population's whole state, written atomically."""
        agents = []
        for m in population.models:
            venv = m.get_env()
            recorder = _dummy(venv).envs[0]
            monitor = _monitor(recorder)
            agents.append({
                "num_timesteps": m.num_timesteps, "episode_num": m._episode_num, "n_updates": m._n_updates,
                "progress": m._current_progress_remaining, "last_obs": copy.deepcopy(m._last_obs),
                "last_episode_starts": m._last_episode_starts.copy(),
                "ep_info_buffer": list(m.ep_info_buffer), "ep_success_buffer": list(m.ep_success_buffer),
                "rng_before": recorder.rng_before, "resets": recorder.resets, "actions": list(recorder.actions),
                "monitor": None if monitor is None else {k: copy.deepcopy(getattr(monitor, k)) for k in
                                                         ("episode_returns", "episode_lengths", "episode_times",
                                                          "total_steps")},
                "vecnormalize": None if not isinstance(venv, VecNormalize) else {
                    k: copy.deepcopy(getattr(venv, k)) for k in ("obs_rms", "ret_rms", "returns", "old_obs", "old_reward")},
            })
        state = {
            "target": target, "episodes": episodes, "seconds": seconds,
            "params": {n: p.detach().clone() for n, p in population.params.items()},
            "optimizer": population.optimizer.state_dict(),
            "noise": [g.get_state() for g in population.noise],
            "order": [g.bit_generator.state for g in population.order],
            "agents": agents,
        }
        buffer = io.BytesIO()
        torch.save(state, buffer)
        cache.atomic_write_bytes(self.path, buffer.getvalue())

    def load(self) -> dict[str, Any]:
        return torch.load(self.path, weights_only=False)

    def restore(self, population, state: dict[str, Any]) -> tuple[int, list, float]:
        """Put ``population`` (fresh from the same starts, its envs ``attach``-ed) in ``state``:
        ``(target, episodes, seconds)``. Raises if a replayed observation is not the saved one."""
        with torch.no_grad():
            for n, p in population.params.items():
                p.copy_(state["params"][n])
        population.optimizer.load_state_dict(state["optimizer"])
        for g, s in zip(population.noise, state["noise"]):
            g.set_state(s)
        for g, s in zip(population.order, state["order"]):
            g.bit_generator.state = s
        for k, (m, a) in enumerate(zip(population.models, state["agents"])):
            venv = m.get_env()
            inner = _dummy(venv)
            recorder = inner.envs[0]
            obs = inner.reset()  # the seeded first reset, as the population's first one
            if a["rng_before"] is not None:
                recorder.unwrapped.np_random.bit_generator.state = a["rng_before"]
                obs, _ = recorder.reset()
            else:
                obs = _one_env(obs)
            for action in a["actions"]:
                obs, *_ = recorder.step(action)
            recorder.resets = a["resets"]
            if isinstance(venv, VecNormalize):
                for key, v in a["vecnormalize"].items():
                    setattr(venv, key, v)
                saved = a["vecnormalize"]["old_obs"]  # the raw last observation
            else:
                saved = a["last_obs"]
            raw = _one_env(saved)
            same = all(np.array_equal(np.asarray(obs[key]), raw[key]) for key in raw) if isinstance(raw, dict) \
                else np.array_equal(np.asarray(obs), raw)
            if not same:
                raise RuntimeError(f"agent {k}: the replayed simulator is not where the checkpoint left it")
            monitor = _monitor(recorder)
            if monitor is not None and a["monitor"] is not None:
                for key, v in a["monitor"].items():
                    setattr(monitor, key, v)
            m.num_timesteps, m._episode_num, m._n_updates = a["num_timesteps"], a["episode_num"], a["n_updates"]
            m._current_progress_remaining = a["progress"]
            m._last_obs, m._last_episode_starts = a["last_obs"], a["last_episode_starts"]
            m.ep_info_buffer = deque(a["ep_info_buffer"], maxlen=m._stats_window_size)
            m.ep_success_buffer = deque(a["ep_success_buffer"], maxlen=m._stats_window_size)
        return state["target"], state["episodes"], state["seconds"]

    def remove(self) -> None:
        self.path.unlink(missing_ok=True)


__all__ = ["Checkpoint", "EVERY", "Recorder"]
