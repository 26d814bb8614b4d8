"""Observations as a policy reads them: Dict layouts flattened, and ``VecNormalize`` statistics
folded into a first layer and back.

Observation normalisation: a parent trained under ``VecNormalize`` reads
``z = (x - mean) / sqrt(var + eps)`` (then clipped to ``+-clip_obs``). Its first layer
``W z + b`` equals ``(W / s) x + (b - W (mean / s))`` with ``s = sqrt(var + eps)``: we fold
each parent's statistics into its first layer (``fold_normalization``), fuse in raw
observation space, then unfold the result into merged statistics (the parents' running
statistics pooled by count), which the fused model's ``VecNormalize`` starts from. The
folding is exact wherever no observation is clipped (``|z| < clip_obs``, 10 std by default).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecNormalize

from renaissance.fusion.layers import LayerList


def obs_layout(space: spaces.Space) -> tuple[tuple[str, int], ...] | None:
    """For a Dict observation space, its keys and flat sizes in the order SB3's ``CombinedExtractor``
    concatenates them (the space's own order); None for a Box."""
    if isinstance(space, spaces.Dict):
        return tuple((k, int(np.prod(sub.shape))) for k, sub in space.spaces.items())
    return None


def flatten_obs(obs: np.ndarray | dict[str, np.ndarray], space: spaces.Space) -> np.ndarray:
    """One observation (or a batch) as the policy's flat input ``(..., obs_dim)``: a Dict's keys
    concatenated in ``obs_layout`` order, as ``CombinedExtractor`` does; a Box's as it is."""
    layout = obs_layout(space)
    if layout is None:
        return np.asarray(obs)
    if not isinstance(obs, dict) or set(obs) != {k for k, _ in layout}:
        raise ValueError(f"expected a Dict observation with keys {[k for k, _ in layout]}, got "
                         f"{sorted(obs) if isinstance(obs, dict) else type(obs).__name__}")
    parts = [np.asarray(obs[k]) for k, _ in layout]
    lead = parts[0].shape[:-1] if parts[0].ndim > 1 else ()
    return np.concatenate([x.reshape(*lead, n) for x, (_, n) in zip(parts, layout)], axis=-1)


# ---------------------------------------------------------------------------
# Observation normalisation
# ---------------------------------------------------------------------------

@dataclass
class ObsStats:
    """Running observation statistics of a VecNormalize: ``mean``, ``var`` of shape ``(obs_dim,)``.

    For Dict observations ``keys`` holds the layout ``((key, size), ...)`` in the order the policy
    concatenates them, and ``mean``/``var`` are the per-key statistics concatenated the same way
    (a Dict VecNormalize normalises each key with its own statistics: folding them into the first
    layer is exact exactly as for a Box)."""

    mean: np.ndarray
    var: np.ndarray
    count: float
    epsilon: float = 1e-8
    clip_obs: float = 10.0
    keys: tuple[tuple[str, int], ...] | None = None

    def per_key(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """``{key: (mean, var)}`` slices for Dict statistics."""
        if self.keys is None:
            raise ValueError("these statistics are for a Box observation, not a Dict")
        out, start = {}, 0
        for k, n in self.keys:
            out[k] = (self.mean[start: start + n], self.var[start: start + n])
            start += n
        return out

    def apply_to(self, venv: VecNormalize) -> VecNormalize:
        """Start ``venv``'s observation statistics from these (per key for a Dict)."""
        if self.keys is None:
            venv.obs_rms.mean, venv.obs_rms.var, venv.obs_rms.count = self.mean.copy(), self.var.copy(), self.count
            return venv
        for k, (m, v) in self.per_key().items():
            rms = venv.obs_rms[k]
            rms.mean, rms.var, rms.count = m.reshape(rms.mean.shape).copy(), v.reshape(rms.var.shape).copy(), self.count
        return venv

    @classmethod
    def of(cls, venv: VecNormalize | "ObsStats", name: str = "statistics") -> "ObsStats":
        """The observation statistics of a ``VecNormalize`` (an ``ObsStats`` is returned as is)."""
        if isinstance(venv, ObsStats):
            return venv
        if not isinstance(venv, VecNormalize):
            raise ValueError(f"{name}: not a VecNormalize (got {type(venv).__name__})")
        if not venv.norm_obs:
            raise ValueError(f"{name}: this VecNormalize does not normalise observations (norm_obs=False)")
        rms = venv.obs_rms
        if isinstance(rms, dict):
            layout = obs_layout(venv.observation_space)
            missing = [k for k, _ in layout if k not in rms]
            if missing:
                raise ValueError(f"{name}: every Dict key must be normalised, but {missing} are not (norm_obs_keys)")
            counts = {float(rms[k].count) for k, _ in layout}
            if len(counts) != 1:
                raise ValueError(f"{name}: the Dict keys' statistics have different counts {sorted(counts)}")
            mean = np.concatenate([np.ravel(rms[k].mean) for k, _ in layout])
            var = np.concatenate([np.ravel(rms[k].var) for k, _ in layout])
            return cls(mean, var, counts.pop(), float(venv.epsilon), float(venv.clip_obs), layout)
        return cls(rms.mean.copy(), rms.var.copy(), float(rms.count), float(venv.epsilon), float(venv.clip_obs))

    def check(self, name: str, space: spaces.Space | tuple[int, ...] | None = None) -> "ObsStats":
        """Raise a one-line ``ValueError`` naming ``name`` unless these statistics are usable for
        observations of ``space`` (a Box's shape, or the space itself)."""
        mean, var = np.asarray(self.mean, dtype=float), np.asarray(self.var, dtype=float)
        layout = obs_layout(space) if isinstance(space, spaces.Space) else None
        if layout is not None or self.keys is not None:
            if layout != self.keys:
                raise ValueError(f"{name}: normalisation statistics are for observations {self.keys} but the model "
                                 f"observes {layout}")
        else:
            obs_shape = space.shape if isinstance(space, spaces.Space) else space
            if obs_shape is not None and (mean.shape != tuple(obs_shape) or var.shape != tuple(obs_shape)):
                raise ValueError(f"{name}: normalisation statistics have shape {mean.shape} but the model observes "
                                 f"{tuple(obs_shape)}")
        if not (np.isfinite(mean).all() and np.isfinite(var).all()):
            raise ValueError(f"{name}: normalisation statistics contain NaN or infinite values")
        if (var < 0).any():
            raise ValueError(f"{name}: normalisation statistics have a negative variance")
        if not (np.isfinite(self.count) and self.count > 0):
            raise ValueError(f"{name}: normalisation statistics have count {self.count}; expected a positive number")
        if not (np.isfinite(self.epsilon) and self.epsilon >= 0 and self.clip_obs > 0):
            raise ValueError(f"{name}: normalisation statistics have epsilon {self.epsilon} and clip_obs "
                             f"{self.clip_obs}; expected epsilon >= 0 and clip_obs > 0")
        return self

    def to_json(self) -> dict:
        d = {"mean": np.asarray(self.mean).tolist(), "var": np.asarray(self.var).tolist(), "count": self.count,
             "epsilon": self.epsilon, "clip_obs": self.clip_obs}
        if self.keys is not None:  # only then: Box statistics keep the exact file they always had
            d["keys"] = [list(k) for k in self.keys]
        return d

    @classmethod
    def from_json(cls, d: dict) -> "ObsStats":
        keys = tuple((k, int(n)) for k, n in d["keys"]) if "keys" in d else None
        return cls(np.array(d["mean"]), np.array(d["var"]), d["count"], d["epsilon"], d["clip_obs"], keys)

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


def merge_stats(stats: Sequence[VecNormalize | ObsStats]) -> ObsStats:
    """The parents' observation statistics pooled by count (parallel mean/variance combination).

    Accepts ``VecNormalize`` wrappers or ``ObsStats``: what the fused model normalises with.
    """
    stats = [ObsStats.of(s, f"parent {i}") for i, s in enumerate(stats, start=1)]
    if len({s.keys for s in stats}) != 1:
        raise ValueError("the parents' normalisation statistics are for different observation layouts")
    rms = RunningMeanStd(shape=stats[0].mean.shape)
    rms.mean, rms.var, rms.count = stats[0].mean.copy(), stats[0].var.copy(), stats[0].count
    for st in stats[1:]:
        rms.update_from_moments(st.mean, st.var, st.count)
    return ObsStats(rms.mean, rms.var, rms.count, stats[0].epsilon, stats[0].clip_obs, stats[0].keys)
