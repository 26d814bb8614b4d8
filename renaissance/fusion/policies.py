"""Fuse whole stable-baselines3 PPO policies with ``renaissance.fusion``.

A PPO ``MlpPolicy`` holds two MLPs that share only the input:

- actor: ``mlp_extractor.policy_net`` (Linear, Tanh, Linear, Tanh) then ``action_net`` (Linear)
- critic: ``mlp_extractor.value_net`` (same shape) then ``value_net`` (Linear -> 1)

plus the state-independent ``log_std`` of the Gaussian. ``fuse_policies`` aligns and
averages actor and critic separately (each has its own hidden neurons, so each gets its
own transport maps) and averages ``log_std``. The fused model is a copy of the first
parent (same hyperparameters) with fused parameters, a fresh optimiser and zero timesteps.

Observation normalisation (``VecNormalize`` statistics folded into the first layer, fused in raw
observation space, unfolded into merged statistics) lives in ``renaissance.fusion.observations``.

Length: SB3's policy layout in one place (actor, critic, shared extractor, log-std, observation
statistics, the optimizer's fresh start); each function is short, their common knowledge is SB3's
module names.
"""
from __future__ import annotations

import io
import json
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Literal

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.torch_layers import CombinedExtractor, FlattenExtractor
from stable_baselines3.common.vec_env import VecNormalize
from torch import nn

from renaissance.fusion.layers import LayerList, linear_layers
from renaissance.fusion.observations import (
    ObsStats,
    fold_normalization,
    merge_stats,
    obs_layout,
    unfold_normalization,
)
from renaissance.fusion.transport import align_layers, fuse

Method = Literal["ot", "average"]


# ---------------------------------------------------------------------------
# Policy <-> layer lists
# ---------------------------------------------------------------------------

def _check_mlp_policy(model: PPO, name: str) -> None:
    if not isinstance(model, PPO):
        raise ValueError(f"{name}: expected a stable-baselines3 PPO model, got {type(model).__name__}")
    space, extractor = model.observation_space, model.policy.features_extractor
    if isinstance(space, spaces.Dict):
        flat = all(isinstance(s, spaces.Box) and len(s.shape) == 1 for s in space.spaces.values())
        if not flat or not isinstance(extractor, CombinedExtractor) or not all(
                isinstance(e, nn.Flatten) for e in extractor.extractors.values()):
            raise ValueError(f"{name}: only MultiInputPolicy over flat Box keys is supported for Dict observations, "
                             f"got {space}")
    elif not isinstance(space, spaces.Box) or len(space.shape) != 1 or not isinstance(extractor, FlattenExtractor):
        raise ValueError(f"{name}: only flat Box observations (MlpPolicy) or Dicts of them (MultiInputPolicy) "
                         f"are supported, got {space} with {type(extractor).__name__}")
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
# Fusion
# ---------------------------------------------------------------------------

def _check_parents(models: Sequence[PPO], normalizers: Sequence[VecNormalize | ObsStats | None] | None,
                   names: Sequence[str], method: str = "ot") -> list[ObsStats] | None:
    """Every check ``fuse_policies`` needs, before anything is computed; errors name the parent."""
    if isinstance(models, PPO) or len(models) < 2:
        raise ValueError("fuse_policies needs at least two parent models")
    if len(names) != len(models):
        raise ValueError(f"got {len(names)} names for {len(models)} parents")
    for m, name in zip(models, names):
        _check_mlp_policy(m, name)
        for pname, p in m.policy.named_parameters():
            if not torch.isfinite(p).all():
                raise ValueError(f"{name}: parameter {pname} contains NaN or infinite values")
    ref, ref_name = models[0], names[0]
    for m, name in zip(models[1:], names[1:]):
        if obs_layout(m.observation_space) != obs_layout(ref.observation_space) or (
                m.observation_space.shape != ref.observation_space.shape):
            what = lambda x: obs_layout(x.observation_space) or x.observation_space.shape  # noqa: E731
            raise ValueError(f"{name} observes {what(m)} but {ref_name} {what(ref)} (different observation spaces)")
        if m.action_space.shape != ref.action_space.shape:
            raise ValueError(f"{name} acts with shape {m.action_space.shape} but {ref_name} "
                             f"{ref.action_space.shape} (different action spaces)")
        if m.policy.activation_fn is not ref.policy.activation_fn or not _same_depth(m, ref) or (
                method != "ot" and m.policy.net_arch != ref.policy.net_arch):
            raise ValueError(f"{name} has architecture {m.policy.net_arch} ({m.policy.activation_fn.__name__}) but "
                             f"{ref_name} has {ref.policy.net_arch} ({ref.policy.activation_fn.__name__}) "
                             f"(different architectures; method='ot' fuses unequal widths of the same depth)")
    if normalizers is None or all(n is None for n in normalizers):
        if normalizers is not None and len(normalizers) != len(models):
            raise ValueError(f"got {len(normalizers)} normalisation statistics for {len(models)} parents")
        return None
    if len(normalizers) != len(models):
        raise ValueError(f"got {len(normalizers)} normalisation statistics for {len(models)} parents")
    if any(n is None for n in normalizers):
        raise ValueError("either every parent or none has normalisation statistics")
    return [ObsStats.of(n, name).check(name, m.observation_space) for n, m, name in zip(normalizers, models, names)]


def _same_depth(a: PPO, b: PPO) -> bool:
    """Actor and critic have as many hidden layers in ``a`` as in ``b`` (widths may differ)."""
    depth = lambda m, net: len(linear_layers(getattr(m.policy.mlp_extractor, net)))  # noqa: E731
    return all(depth(a, net) == depth(b, net) for net in ("policy_net", "value_net"))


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


def _normalized_env(env, stats: ObsStats, parents: Sequence[VecNormalize | ObsStats]) -> VecNormalize:
    """``env`` under a VecNormalize that starts from ``stats`` (``env`` itself if it is one)."""
    if isinstance(env, VecNormalize):
        if not env.norm_obs:
            raise ValueError("env: the parents normalise observations but this VecNormalize does not (norm_obs=False)")
        if env.epsilon != stats.epsilon:
            raise ValueError(f"env: VecNormalize epsilon {env.epsilon} differs from the parents' {stats.epsilon}")
        venv = env
    else:
        venv = PPO._wrap_env(env, verbose=0)  # Monitor + DummyVecEnv for a gym.Env, as SB3 does
        first = parents[0]
        norm_reward = first.norm_reward if isinstance(first, VecNormalize) else False
        gamma = first.gamma if isinstance(first, VecNormalize) else 0.99
        venv = VecNormalize(venv, norm_obs=True, norm_reward=norm_reward, clip_obs=stats.clip_obs,
                            epsilon=stats.epsilon, gamma=gamma)
    return stats.apply_to(venv)


def _load_model(path: str | Path) -> PPO:
    path = Path(path)
    if not path.is_file() and path.with_suffix(".zip").is_file():
        path = path.with_suffix(".zip")  # SB3 appends ".zip" when saving
    if not path.is_file():
        raise ValueError(f"{path}: no such PPO zip")
    return PPO.load(path, device="cpu")


def _layers_to_fuse(models, normalizers, names, method):
    """The checked parents, their actors' and critics' layers in raw-observation space (each
    parent's normalisation folded into its first layer), the per-parent and the merged statistics."""
    names = list(names) if names is not None else [f"parent {i + 1}" for i in range(len(models))]  # from 1, as everywhere
    models = [_load_model(m) if isinstance(m, (str, Path)) else m for m in models]
    per_parent = _check_parents(models, normalizers, names, method)
    stats = merge_stats(per_parent) if per_parent is not None else None
    actors = [actor_layers(m) for m in models]
    critics = [critic_layers(m) for m in models]
    if stats is not None:
        actors = [fold_normalization(a, s) for a, s in zip(actors, per_parent)]
        critics = [fold_normalization(c, s) for c, s in zip(critics, per_parent)]
    return models, actors, critics, per_parent, stats


def _bias_in_cost(actor_only: bool, bias_in_cost: bool | None) -> bool:
    """The notebook matches the actor's weight matrices alone: no bias coordinate with ``actor_only``."""
    return (not actor_only) if bias_in_cost is None else bias_in_cost


def actor_transport_maps(
    models: Sequence[PPO | str | Path],
    normalizers: Sequence[VecNormalize | ObsStats | None] | None = None,
    actor_only: bool = False,
    align_output: bool = False,
    reorder: str = "map",
    bias_in_cost: bool | None = None,
) -> list[list[torch.Tensor]]:
    """The transport maps with which ``fuse_policies(models, method="ot", ...)`` aligns each
    parent's actor onto the first parent's: per parent after the first, one map ``(n, n)`` per
    aligned layer (the hidden layers, and the action layer with ``align_output``). The options
    mean what they mean there; ``fusion.neurons_moved`` counts what each map moves."""
    _, actors, _, _, _ = _layers_to_fuse(models, normalizers, None, "ot")
    options = dict(align_output=align_output, reorder=reorder, bias_in_cost=_bias_in_cost(actor_only, bias_in_cost))
    return [align_layers(a, actors[0], **options)[1] for a in actors[1:]]


def fuse_policies(
    models: Sequence[PPO | str | Path],
    method: Method = "ot",
    env=None,
    weights: Sequence[float] | None = None,
    normalizers: Sequence[VecNormalize | ObsStats | None] | None = None,
    actor_only: bool = False,
    seed: int | None = None,
    names: Sequence[str] | None = None,
    match: str = "weights",
    inputs: np.ndarray | torch.Tensor | None = None,
    correct: bool = False,
    align_output: bool = False,
    reorder: str = "map",
    bias_in_cost: bool | None = None,
) -> PPO:
    """Fuse PPO parents into a new PPO, ready to ``.learn()`` when ``env`` is given.

    ``fused = fuse_policies([ppo_a, ppo_b], method="ot", env=new_env)``

    ``models``: trained PPO models, or paths of SB3 PPO zips (loaded on the CPU).

    ``normalizers``: each parent's ``VecNormalize`` (or its ``ObsStats``), or None. The fused
    model reads observations normalised by the parents' pooled statistics (``merge_stats``):
    with ``env`` given, the fused model's env is a ``VecNormalize`` starting from them, so
    ``fused.get_vec_normalize_env()`` holds them (``env`` is wrapped, or updated in place if it is
    a ``VecNormalize`` already; reward normalisation follows the first parent, with fresh return
    statistics). Without ``env``, ``merge_stats(normalizers)`` gives them.

    ``actor_only=True`` reproduces the paper author's public notebook: only the actor's
    weight matrices are fused, into a freshly initialised PPO (biases, ``log_std`` and the
    critic stay at their random initialisation); ``seed`` seeds that fresh PPO. The notebook
    matches the weight matrices alone, so ``bias_in_cost`` defaults to False with
    ``actor_only`` (True otherwise). ``align_output`` and ``reorder="notebook"``: the rest of the
    notebook's alignment (``fusion.align_layers``).
    ``names`` label the parents in error messages (default ``"parent 0"``, ...).
    ``match``, ``inputs``, ``correct``: the one-shot options of ``fusion.fuse`` (activation
    matching, the REPAIR-style correction), with ``inputs`` raw observations ``(N, obs_dim)`` as
    the env emits them (for example the new domain's, from the parents' own rollouts); Dict
    observations flattened by ``flatten_obs``.
    Every input is checked before anything is computed; a bad one raises one ``ValueError``.
    """
    models, actors, critics, per_parent, stats = _layers_to_fuse(models, normalizers, names, method)
    one_shot = dict(match=match, correct=correct, activation=models[0].policy.activation_fn(),
                    inputs=None if inputs is None else torch.as_tensor(np.asarray(inputs), dtype=torch.float64),
                    align_output=align_output, reorder=reorder,
                    bias_in_cost=_bias_in_cost(actor_only, bias_in_cost))
    fused_actor = fuse(actors, method=method, weights=weights, **one_shot)
    fused_critic = fuse(critics, method=method, weights=weights, **one_shot)
    if stats is not None:
        fused_actor = unfold_normalization(fused_actor, stats)
        fused_critic = unfold_normalization(fused_critic, stats)

    if env is not None and stats is not None:
        env = _normalized_env(env, stats, normalizers)
    fused = copy_model(models[0], env=env)
    fused.num_timesteps = 0
    if seed is not None:
        fused.set_random_seed(seed)
    if actor_only:
        # A freshly initialised policy (new optimiser too); only the actor's matrices are fused.
        fused.policy = fused.policy_class(fused.observation_space, fused.action_space, fused.lr_schedule,
                                          **fused.policy_kwargs).to(fused.device)
        set_actor(fused, fused_actor, weights_only=True)
        return fused
    set_actor(fused, fused_actor)
    set_critic(fused, fused_critic)
    w = np.full(len(models), 1 / len(models)) if weights is None else np.asarray(weights, dtype=np.float64)
    with torch.no_grad():
        fused.policy.log_std.copy_(sum(float(wi) * m.policy.log_std.detach().double() for wi, m in zip(w, models)))
    fresh_optimizer(fused)
    return fused


# ---------------------------------------------------------------------------
# Files
# ---------------------------------------------------------------------------

def _first_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return f"{type(e).__name__}: {text[0]}" if text else type(e).__name__


def load_ppo_zip(path: str | Path, env=None) -> PPO:
    """Load an SB3 PPO zip; anything else raises one ``ValueError`` line naming the file."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    if not zipfile.is_zipfile(path):
        raise ValueError(f"{path}: not an SB3 model zip (not a zip archive)")
    try:
        with zipfile.ZipFile(path) as zf:
            names = set(zf.namelist())
            if not {"data", "policy.pth"} <= names:
                raise ValueError(f"{path}: not an SB3 model zip (no 'data' and 'policy.pth' inside)")
            bad = zf.testzip()
            if bad is not None:
                raise ValueError(f"{path}: corrupt zip archive ({bad} fails its checksum)")
            members = {n: zf.read(n) for n in names if n == "data" or n.endswith(".pth")}
    except zipfile.BadZipFile as e:
        raise ValueError(f"{path}: corrupt zip archive ({e})") from None
    try:
        description = json.loads(members["data"])
        if not isinstance(description, dict):
            raise TypeError("not a JSON object")
    except Exception as e:
        raise ValueError(f"{path}: corrupt model description 'data' ({_first_line(e)})") from None
    if "clip_range" not in description or "n_epochs" not in description:
        raise ValueError(f"{path}: not a PPO model (its 'data' has no PPO hyperparameters); only PPO is supported")
    for name in sorted(n for n in members if n.endswith(".pth")):
        try:
            state = torch.load(io.BytesIO(members[name]), map_location="cpu", weights_only=True)
        except Exception:  # torch's own message advises weights_only=False, which would be unsafe
            raise ValueError(f"{path}: corrupt model weights ({name} is not a readable torch file)") from None
        if name == "policy.pth" and not (isinstance(state, dict) and all(isinstance(v, torch.Tensor) for v in state.values())):
            raise ValueError(f"{path}: corrupt model weights (policy.pth is not a state dict of tensors)")
    try:
        return PPO.load(path, env=env, device="cpu")
    except Exception as e:
        raise ValueError(f"{path}: cannot be loaded as an SB3 PPO ({_first_line(e)})") from None


__all__ = [
    "actor_layers", "critic_layers", "copy_model", "fresh_optimizer", "actor_transport_maps", "fuse_policies",
    "load_ppo_zip", "set_actor", "set_critic"
]
