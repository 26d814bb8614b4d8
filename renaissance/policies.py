"""Fuse whole stable-baselines3 PPO policies with ``renaissance.fusion``.

A PPO ``MlpPolicy`` holds two MLPs that share only the input:

- actor: ``mlp_extractor.policy_net`` (Linear, Tanh, Linear, Tanh) then ``action_net`` (Linear)
- critic: ``mlp_extractor.value_net`` (same shape) then ``value_net`` (Linear -> 1)

plus the state-independent ``log_std`` of the Gaussian. ``fuse_policies`` aligns and
averages actor and critic separately (each has its own hidden neurons, so each gets its
own transport maps) and averages ``log_std``. The fused model is a copy of the first
parent (same hyperparameters) with fused parameters, a fresh optimiser and zero timesteps.

Observation normalisation: a parent trained under ``VecNormalize`` reads
``z = (x - mean) / sqrt(var + eps)`` (then clipped to ``+-clip_obs``). Its first layer
``W z + b`` equals ``(W / s) x + (b - W (mean / s))`` with ``s = sqrt(var + eps)``: we fold
each parent's statistics into its first layer (``fold_normalization``), fuse in raw
observation space, then unfold the result into merged statistics (the parents' running
statistics pooled by count), which the fused model's ``VecNormalize`` starts from. The
folding is exact wherever no observation is clipped (``|z| < clip_obs``, 10 std by default).
"""
from __future__ import annotations

import io
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.vec_env import VecNormalize
from torch import nn

from .fusion import LayerList, fuse, linear_layers

Method = Literal["ot", "average"]


# ---------------------------------------------------------------------------
# Policy <-> layer lists
# ---------------------------------------------------------------------------

def _check_mlp_policy(model: PPO, name: str) -> None:
    if not isinstance(model, PPO):
        raise ValueError(f"{name}: expected a stable-baselines3 PPO model, got {type(model).__name__}")
    if not isinstance(model.observation_space, spaces.Box) or len(model.observation_space.shape) != 1:
        raise ValueError(f"{name}: only flat Box observations (MlpPolicy) are supported, "
                         f"got {model.observation_space}")
    if not isinstance(model.action_space, spaces.Box):
        raise ValueError(f"{name}: only Box (Gaussian) action spaces are supported, got {model.action_space}")


def actor_layers(model: PPO) -> LayerList:
    """The actor as ``[(W, b), ...]``: policy_net's Linear layers then action_net."""
    p = model.policy
    return linear_layers(p.mlp_extractor.policy_net, "actor") + [(p.action_net.weight.detach(), p.action_net.bias.detach())]


def critic_layers(model: PPO) -> LayerList:
    """The critic as ``[(W, b), ...]``: value_net's Linear layers (in mlp_extractor) then value_net."""
    p = model.policy
    return linear_layers(p.mlp_extractor.value_net, "critic") + [(p.value_net.weight.detach(), p.value_net.bias.detach())]


def _load_layers(linears: Sequence[nn.Linear], layers: LayerList, weights_only: bool = False) -> None:
    with torch.no_grad():
        for m, (w, b) in zip(linears, layers):
            m.weight.copy_(w)
            if not weights_only and m.bias is not None:
                m.bias.copy_(b)


def set_actor(model: PPO, layers: LayerList, weights_only: bool = False) -> None:
    p = model.policy
    _load_layers([m for m in p.mlp_extractor.policy_net if isinstance(m, nn.Linear)] + [p.action_net], layers, weights_only)


def set_critic(model: PPO, layers: LayerList) -> None:
    p = model.policy
    _load_layers([m for m in p.mlp_extractor.value_net if isinstance(m, nn.Linear)] + [p.value_net], layers)


# ---------------------------------------------------------------------------
# Observation normalisation
# ---------------------------------------------------------------------------

@dataclass
class ObsStats:
    """Running observation statistics of a VecNormalize: ``mean``, ``var`` of shape ``(obs_dim,)``."""

    mean: np.ndarray
    var: np.ndarray
    count: float
    epsilon: float = 1e-8
    clip_obs: float = 10.0

    @classmethod
    def of(cls, venv: VecNormalize) -> "ObsStats":
        if not venv.norm_obs:
            raise ValueError("VecNormalize does not normalise observations (norm_obs=False)")
        rms = venv.obs_rms
        if not isinstance(rms, RunningMeanStd):
            raise ValueError("dict observation statistics are not supported yet")
        return cls(rms.mean.copy(), rms.var.copy(), float(rms.count), float(venv.epsilon), float(venv.clip_obs))

    @property
    def std(self) -> np.ndarray:
        return np.sqrt(self.var + self.epsilon)


def fold_normalization(layers: LayerList, stats: ObsStats) -> LayerList:
    """First layer rewritten to read raw observations: ``W' = W / s``, ``b' = b - W (mean / s)``."""
    (w, b), rest = layers[0], layers[1:]
    s = torch.as_tensor(stats.std, dtype=torch.float64)
    m = torch.as_tensor(stats.mean, dtype=torch.float64)
    w64 = w.double() / s
    b64 = b.double() - w.double() @ (m / s)
    return [(w64.to(w.dtype), b64.to(b.dtype))] + list(rest)


def unfold_normalization(layers: LayerList, stats: ObsStats) -> LayerList:
    """Inverse of ``fold_normalization``: first layer reads ``(x - mean) / s`` again."""
    (w, b), rest = layers[0], layers[1:]
    s = torch.as_tensor(stats.std, dtype=torch.float64)
    m = torch.as_tensor(stats.mean, dtype=torch.float64)
    w64 = w.double() * s
    b64 = b.double() + w.double() @ m
    return [(w64.to(w.dtype), b64.to(b.dtype))] + list(rest)


def merge_stats(stats: Sequence[ObsStats]) -> ObsStats:
    """Pool running statistics by count (parallel mean/variance combination)."""
    rms = RunningMeanStd(shape=stats[0].mean.shape)
    rms.mean, rms.var, rms.count = stats[0].mean.copy(), stats[0].var.copy(), stats[0].count
    for st in stats[1:]:
        rms.update_from_moments(st.mean, st.var, st.count)
    return ObsStats(rms.mean, rms.var, rms.count, stats[0].epsilon, stats[0].clip_obs)


# ---------------------------------------------------------------------------
# Fusion
# ---------------------------------------------------------------------------

def _check_parents(models: Sequence[PPO], normalizers: Sequence[VecNormalize | ObsStats | None] | None) -> None:
    if len(models) < 2:
        raise ValueError("fuse_policies needs at least two parent models")
    for i, m in enumerate(models):
        _check_mlp_policy(m, f"parent {i}")
    ref = models[0]
    for i, m in enumerate(models[1:], start=1):
        if m.observation_space.shape != ref.observation_space.shape:
            raise ValueError(f"parent {i} observes shape {m.observation_space.shape} but parent 0 "
                             f"{ref.observation_space.shape} (different observation spaces)")
        if m.action_space.shape != ref.action_space.shape:
            raise ValueError(f"parent {i} acts with shape {m.action_space.shape} but parent 0 "
                             f"{ref.action_space.shape} (different action spaces)")
        if m.policy.net_arch != ref.policy.net_arch or m.policy.activation_fn is not ref.policy.activation_fn:
            raise ValueError(f"parent {i} has architecture {m.policy.net_arch} ({m.policy.activation_fn.__name__}) but "
                             f"parent 0 has {ref.policy.net_arch} ({ref.policy.activation_fn.__name__}) "
                             f"(different architectures)")
    if normalizers is not None:
        if len(normalizers) != len(models):
            raise ValueError(f"got {len(normalizers)} VecNormalize statistics for {len(models)} parents")
        if any(n is None for n in normalizers) and not all(n is None for n in normalizers):
            raise ValueError("either every parent or none has VecNormalize statistics")


def copy_model(model: PPO, env=None) -> PPO:
    """A deep copy of ``model`` through SB3's own save/load (hyperparameters included)."""
    buf = io.BytesIO()
    model.save(buf)
    buf.seek(0)
    return PPO.load(buf, env=env, device="cpu")


def fresh_optimizer(model: PPO) -> None:
    """Replace the policy's optimiser with a new one (no Adam moments carried over)."""
    p = model.policy
    p.optimizer = p.optimizer_class(p.parameters(), lr=model.lr_schedule(1.0), **p.optimizer_kwargs)


def fuse_policies(
    models: Sequence[PPO],
    method: Method = "ot",
    env=None,
    weights: Sequence[float] | None = None,
    normalizers: Sequence[VecNormalize | ObsStats | None] | None = None,
    actor_only: bool = False,
    seed: int | None = None,
) -> tuple[PPO, ObsStats | None]:
    """Fuse PPO parents into a new PPO ready to ``.learn()`` on ``env``.

    ``normalizers``: each parent's ``VecNormalize`` (or its ``ObsStats``), or None.
    Returns ``(fused, stats)``: ``stats`` is the merged observation statistics to start the
    fused model's ``VecNormalize`` from (``None`` when the parents had no normalisation).
    ``actor_only=True`` reproduces the paper author's public notebook: only the actor's
    weight matrices are fused, into a freshly initialised PPO (biases, ``log_std`` and the
    critic stay at their random initialisation); ``seed`` seeds that fresh PPO.
    """
    _check_parents(models, normalizers)
    stats = None
    actors = [actor_layers(m) for m in models]
    critics = [critic_layers(m) for m in models]
    if normalizers is not None and normalizers[0] is not None:
        per_parent = [n if isinstance(n, ObsStats) else ObsStats.of(n) for n in normalizers]
        actors = [fold_normalization(a, s) for a, s in zip(actors, per_parent)]
        critics = [fold_normalization(c, s) for c, s in zip(critics, per_parent)]
        stats = merge_stats(per_parent)
    fused_actor = fuse(actors, method=method, weights=weights)
    fused_critic = fuse(critics, method=method, weights=weights)
    if stats is not None:
        fused_actor = unfold_normalization(fused_actor, stats)
        fused_critic = unfold_normalization(fused_critic, stats)

    fused = copy_model(models[0], env=env)
    fused.num_timesteps = 0
    if seed is not None:
        fused.set_random_seed(seed)
    if actor_only:
        # A freshly initialised policy (new optimiser too); only the actor's matrices are fused.
        fused.policy = fused.policy_class(fused.observation_space, fused.action_space, fused.lr_schedule,
                                          **fused.policy_kwargs).to(fused.device)
        set_actor(fused, fused_actor, weights_only=True)
        return fused, stats
    set_actor(fused, fused_actor)
    set_critic(fused, fused_critic)
    w = np.full(len(models), 1 / len(models)) if weights is None else np.asarray(weights, dtype=np.float64)
    with torch.no_grad():
        fused.policy.log_std.copy_(sum(float(wi) * m.policy.log_std.detach().double() for wi, m in zip(w, models)))
    fresh_optimizer(fused)
    return fused, stats


# ---------------------------------------------------------------------------
# Files
# ---------------------------------------------------------------------------

def load_ppo_zip(path: str | Path, env=None) -> PPO:
    """Load an SB3 PPO zip with clear errors for anything else."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    if not zipfile.is_zipfile(path):
        raise ValueError(f"{path}: not an SB3 model zip (not a zip archive)")
    with zipfile.ZipFile(path) as zf:
        names = set(zf.namelist())
    if not {"data", "policy.pth"} <= names:
        raise ValueError(f"{path}: not an SB3 model zip (no 'data' and 'policy.pth' inside)")
    data, _, _ = load_from_zip_file(path, device="cpu", load_data=True)
    if "clip_range" not in data or "n_epochs" not in data:
        policy = data.get("policy_class")
        raise ValueError(f"{path}: not a PPO model (policy class {getattr(policy, '__name__', policy)}); "
                         f"only PPO is supported")
    return PPO.load(path, env=env, device="cpu")


__all__ = [
    "ObsStats", "actor_layers", "critic_layers", "copy_model", "fold_normalization", "fresh_optimizer",
    "fuse_policies", "load_ppo_zip", "merge_stats", "set_actor", "set_critic", "unfold_normalization",
]
