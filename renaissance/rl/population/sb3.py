"""The population trainer's bridge to SB3: which PPO agents can train together, their envs, their rollouts.

``check_models`` says, before anything trains, why a set of SB3 ``PPO`` models cannot share a
population (one line naming the agent and the setting). The rest is what SB3's own loop does
per agent, kept per agent: its one-env ``VecEnv`` stepped as ``DummyVecEnv.step_wait`` steps it
(without the deep copy of its infos), its observation flattened as the policy reads it, its
episodes logged, and the ``RolloutBuffer`` of all K agents read back agent-major (``Rollout``).
"""
from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.vec_env import DummyVecEnv

from renaissance.fusion.observations import flatten_obs, obs_layout
from renaissance.fusion.policies import _check_mlp_policy

#: hyperparameters every agent of a population must share
SHARED = ("n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "ent_coef", "vf_coef", "max_grad_norm",
          "normalize_advantage")


def check_models(models: Sequence[PPO]) -> None:
    """A ``ValueError`` naming the first agent (and setting) that cannot train in lockstep with agent 0."""
    if len(models) < 1:
        raise ValueError("a population needs at least one agent")
    ref = models[0]
    for k, m in enumerate(models):
        name = f"agent {k}"
        _check_mlp_policy(m, name)  # SB3 PPO, MlpPolicy or MultiInputPolicy over flat Boxes, Box actions
        if m.get_env() is None or m.get_env().num_envs != 1:
            raise ValueError(f"{name}: needs its own env with exactly one environment (model.set_env)")
        if m.use_sde or m.target_kl is not None or m.clip_range_vf is not None or m.policy.squash_output:
            raise ValueError(f"{name}: gSDE, target_kl, clip_range_vf and squashed actions are not supported")
        if m.policy.optimizer_class is not torch.optim.Adam:
            raise ValueError(f"{name}: only Adam is supported, got {m.policy.optimizer_class.__name__}")
        for attr in SHARED:
            if getattr(m, attr) != getattr(ref, attr):
                raise ValueError(f"{name} has {attr}={getattr(m, attr)} but agent 0 has {getattr(ref, attr)}: "
                                 f"a population shares its hyperparameters")
        if m.policy.optimizer_kwargs != ref.policy.optimizer_kwargs:
            raise ValueError(f"{name}: Adam settings {m.policy.optimizer_kwargs} differ from agent 0's")
        if (obs_layout(m.observation_space) != obs_layout(ref.observation_space)
                or m.observation_space.shape != ref.observation_space.shape or m.action_space.shape != ref.action_space.shape):
            raise ValueError(f"{name}: observation/action shapes differ from agent 0's")
        if m.policy.net_arch != ref.policy.net_arch or m.policy.activation_fn is not ref.policy.activation_fn:
            raise ValueError(f"{name}: architecture {m.policy.net_arch} differs from agent 0's {ref.policy.net_arch}")
        for s in (m.lr_schedule, m.clip_range):
            if s(1.0) != s(0.0) or s(1.0) != (ref.lr_schedule if s is m.lr_schedule else ref.clip_range)(1.0):
                raise ValueError(f"{name}: learning rate and clip range must be constant and shared")


@dataclass
class Rollout:
    """One rollout of every agent, agent-major: ``observations (K, n, obs)``, ``actions (K, n, act)``,
    ``old_values``, ``old_log_prob``, ``advantages``, ``returns`` ``(K, n)`` (float32 tensors)."""

    observations: torch.Tensor
    actions: torch.Tensor
    old_values: torch.Tensor
    old_log_prob: torch.Tensor
    advantages: torch.Tensor
    returns: torch.Tensor

    @classmethod
    def of(cls, buffer: RolloutBuffer) -> "Rollout":
        """From an SB3 buffer with ``n_envs=K`` after ``compute_returns_and_advantage``."""
        t = lambda a: torch.as_tensor(np.ascontiguousarray(np.swapaxes(a, 0, 1)), dtype=torch.float32)  # noqa: E731
        return cls(t(buffer.observations), t(buffer.actions), t(buffer.values), t(buffer.log_probs),
                   t(buffer.advantages), t(buffer.returns))


def flat_space(model: PPO) -> spaces.Box:
    """The policy's flat input space ``(obs_dim,)`` float32 (a Dict's keys concatenated, as SB3's
    ``CombinedExtractor`` does): the space of the population's rollout buffer."""
    layout = obs_layout(model.observation_space)
    n_obs = sum(n for _, n in layout) if layout else int(np.prod(model.observation_space.shape))
    return spaces.Box(-np.inf, np.inf, (n_obs,), np.float32)


def flat_obs(obs, space: spaces.Space) -> np.ndarray:
    """One observation (a Box's array, or a Dict's arrays) as the flat ``(obs_dim,)`` float32 vector."""
    return np.asarray(flatten_obs(obs, space), dtype=np.float32).reshape(-1)


def unbatched(obs):
    """The one observation in a one-env VecEnv's batch (``model._last_obs``)."""
    return {k: v[0] for k, v in obs.items()} if isinstance(obs, dict) else obs[0]


def batched(obs):
    """One observation in a one-env VecEnv's layout (``model._last_obs``)."""
    return {k: np.asarray(v)[None] for k, v in obs.items()} if isinstance(obs, dict) else np.asarray(obs)[None]


def reset_models(models: Sequence[PPO]) -> None:
    """As SB3's ``_setup_learn`` with ``reset_num_timesteps``: reset each env, fresh episode logs."""
    for m in models:
        m.ep_info_buffer = deque(maxlen=m._stats_window_size)
        m.ep_success_buffer = deque(maxlen=m._stats_window_size)
        m._last_obs = m.get_env().reset()
        m._last_episode_starts = np.ones((1,), dtype=bool)


def step_one_env(venv, action: np.ndarray) -> tuple[np.ndarray, float, bool, dict]:
    """One step of a one-env VecEnv by ``action`` ``(act_dim,)``: ``(obs, reward, done, info)``
    as SB3's VecEnv gives them."""
    if type(venv) is not DummyVecEnv:  # VecNormalize and others: their own step
        o, r, d, infos = venv.step(action[None])
        return unbatched(o), r[0], d[0], infos[0]
    # DummyVecEnv.step_wait for one env, without its deep copy of the info dicts
    env = venv.envs[0]
    obs, reward, terminated, truncated, info = env.step(action)
    done = terminated or truncated
    info["TimeLimit.truncated"] = truncated and not terminated
    if done:
        info["terminal_observation"] = obs
        obs, venv.reset_infos[0] = env.reset()
    return obs, reward, done, info


def ahead_groups(envs: Sequence) -> list[tuple[Callable, list[int]]]:
    """The agents whose envs can be stepped ahead together: ``(step_ahead, agent indices)`` per env
    class family offering ``step_ahead`` (``envs._lockstep``; plain one-env ``DummyVecEnv`` only:
    VecNormalize steps its own way)."""
    groups: dict[Callable, list[int]] = {}
    for k, venv in enumerate(envs):
        hook = getattr(type(venv.envs[0].unwrapped), "step_ahead", None) if type(venv) is DummyVecEnv else None
        if hook is not None:
            groups.setdefault(hook, []).append(k)
    return list(groups.items())


__all__ = ["Rollout", "SHARED", "ahead_groups", "batched", "check_models", "flat_obs", "flat_space", "reset_models",
           "step_one_env", "unbatched"]
