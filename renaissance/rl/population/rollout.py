"""A population's rollout: one ``n_steps`` rollout per agent of a ``population.Population`` into
one SB3 ``RolloutBuffer`` (``n_envs=K``), with each agent's own action noise, env steps (the walker
robots stepped ahead together: ``envs._lockstep``), episode records and GAE; SB3's bootstrap of a
truncated episode. The loop that calls it is ``Population.learn``."""
from __future__ import annotations

import time

import numpy as np
import torch
from stable_baselines3.common.buffers import RolloutBuffer

from renaissance.rl.population.policy import LOG_SQRT_2PI
from renaissance.rl.population.sb3 import ahead_groups, batched, flat_obs, step_one_env, unbatched

Episodes = list[tuple[int, float, int]]


def collect(pop, buffer: RolloutBuffer, episodes: list[Episodes]) -> None:
    """One rollout of ``n_steps`` per agent into ``buffer`` (``n_envs=K``), with GAE."""
    envs = [m.get_env() for m in pop.models]
    ref = pop.models[0]
    low, high = ref.action_space.low, ref.action_space.high
    act_dim = ref.action_space.shape[0]
    buffer.reset()
    space = ref.observation_space
    raw = [unbatched(m._last_obs) for m in pop.models]
    obs = np.stack([flat_obs(o, space) for o in raw])
    starts = np.concatenate([m._last_episode_starts for m in pop.models])
    dones = np.zeros(pop.K, dtype=bool)
    ahead = ahead_groups(envs) if pop.step_together else []
    clock = time.perf_counter
    for _ in range(ref.n_steps):
        t0 = clock()
        with torch.inference_mode():
            mean, values = pop.forward(torch.as_tensor(obs).unsqueeze(1))
            mean, values = mean.squeeze(1), values.squeeze(1)
            eps = torch.stack([torch.randn(act_dim, generator=g) for g in pop.noise])
            log_std = pop.params["log_std"]
            actions = mean + eps * log_std.exp()
            # = log_prob(actions, mean), since (actions - mean) / std = eps (equal to rounding)
            log_probs = (-0.5 * eps ** 2 - log_std - LOG_SQRT_2PI).sum(-1)
        actions_np = actions.numpy()
        t1 = clock()
        pop.seconds["forward"] += t1 - t0
        clipped = list(np.clip(actions_np, low, high))  # each agent's row, the very object its env steps by
        for step_ahead, members in ahead:
            step_ahead([envs[k].envs[0].unwrapped for k in members], [clipped[k] for k in members])
        rewards = np.zeros(pop.K, dtype=np.float32)
        new_obs = np.empty_like(obs)
        terminal: list[tuple[int, np.ndarray]] = []
        for k, (m, env) in enumerate(zip(pop.models, envs)):
            raw[k], rewards[k], dones[k], info = step_one_env(env, clipped[k])
            new_obs[k] = flat_obs(raw[k], space)
            m.num_timesteps += 1
            if "episode" in info:
                episodes[k].append((int(m.num_timesteps), round(float(info["episode"]["r"]), 4),
                                    int(info["episode"]["l"])))
                m.ep_info_buffer.extend([info["episode"]])
            if dones[k] and info.get("terminal_observation") is not None and info.get("TimeLimit.truncated", False):
                terminal.append((k, info["terminal_observation"]))
        pop.seconds["env"] += clock() - t1
        for k, t_obs in terminal:  # SB3's bootstrap of a truncated episode (its issue #633)
            with torch.inference_mode():
                x = torch.as_tensor(flat_obs(t_obs, space)).view(1, 1, -1).expand(pop.K, 1, -1)
                rewards[k] += ref.gamma * float(pop.values(x)[k, 0])
        buffer.add(obs, actions_np, rewards, starts, values, log_probs)
        obs, starts = new_obs, dones.copy()
    with torch.inference_mode():
        last_values = pop.values(torch.as_tensor(obs).unsqueeze(1)).squeeze(1)
    buffer.compute_returns_and_advantage(last_values=last_values, dones=dones)
    for k, m in enumerate(pop.models):
        m._last_obs, m._last_episode_starts = batched(raw[k]), starts[k: k + 1].copy()


__all__ = ["Episodes", "collect"]
