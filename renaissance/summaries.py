"""Summaries over seeds of a sweep's results: evaluation tables, learning curves, speed claims.

``results`` is ``sweep.load_results``'s ``{seed: {job name: result}}``.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from .protocol import ARMS

Results = dict[int, dict[str, dict[str, Any]]]


def eval_table(results: Results, names: tuple[str, ...], key: str) -> dict[str, dict[str, float]]:
    """Per job name: mean and spread of the ``key`` evaluation returns over seeds.

    ``mean``: mean over seeds of each seed's 10-episode mean; ``seed_std``: std (ddof=1)
    of those means across seeds; ``episode_std``: mean over seeds of the within-seed
    10-episode std (the paper's "±" is this, for its single seed).
    """
    out = {}
    for name in names:
        per_seed = [np.asarray(r[name][key], dtype=float) for r in results.values()]
        means = np.array([e.mean() for e in per_seed])
        out[name] = {
            "mean": float(means.mean()),
            "seed_std": float(means.std(ddof=1)) if len(means) > 1 else float("nan"),
            "episode_std": float(np.mean([e.std() for e in per_seed])),
            "n_seeds": len(means),
        }
    return out


def curves_by_arm(results: Results, names: tuple[str, ...] = ARMS) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The timestep grid and ``{name: (n_seeds, len(grid))}`` training-episode return curves."""
    first = next(iter(results.values()))
    grid = np.array(first[names[0]]["grid"])
    return grid, {n: np.array([r[n]["curve"] for r in results.values()], dtype=float) for n in names}


def steps_to_threshold(grid: list[int], curve: list[float], threshold: float) -> int | None:
    """First grid timestep whose curve value is >= ``threshold`` (None: never)."""
    for g, v in zip(grid, curve):
        if np.isfinite(v) and v >= threshold:
            return g
    return None


def threshold_table(results: Results, threshold: float) -> dict[str, list[int | None]]:
    """Per arm, per seed: first grid timestep at which the training curve reaches ``threshold``."""
    return {arm: [steps_to_threshold(r[arm]["grid"], r[arm]["curve"], threshold) for r in results.values()]
            for arm in ARMS}


__all__ = ["curves_by_arm", "eval_table", "steps_to_threshold", "threshold_table"]
