"""The paper's two method figures, drawn from real trained models rather than clip-art.

- ``plot_ot_technique`` (the paper's Fig. 2, "Our approach considers the incoming weight vectors of
  each independently trained policy ..."): two parents' first-layer neurons as points (their
  incoming weight vectors, bias appended, projected to the plane of the two largest principal
  components of both sets), the exact EMD coupling between them as lines, and the fused neurons
  (the average of each coupled pair) where they land.
- ``plot_coupling``: the same layer's ground-cost matrix with the coupling on its diagonal.
- ``plot_concept`` (the paper's Fig. 1, parents trained apart, fused, refined on a new domain):
  one seed's two parents' training curves on their own variants, every arm's starting reward on the
  new domain, and the fused and new agents' retraining curves.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import torch

from .fusion import coupling

FIG1_CAPTION = ("Fig. 1 (paper): two policy networks are trained independently on variants of a task, "
                "fused post-hoc, and the fused (Renaissance) agent is refined on a new domain.")
FIG2_CAPTION = ("Fig. 2 (paper): the incoming weight vectors of each independently trained policy are the "
                "source and target distributions for OT; the result at each layer is the fused layer.")


def neuron_features(layer: tuple[torch.Tensor, torch.Tensor | None]) -> np.ndarray:
    """A layer's neurons as ``(out, in + 1)`` vectors: incoming weights, then the bias (the
    features ``fusion.align_layers`` matches on)."""
    w, b = layer
    w = w.detach().double()
    return (w if b is None else torch.cat([w, b.detach().double()[:, None]], dim=1)).numpy()


def project_2d(*sets: np.ndarray) -> list[np.ndarray]:
    """Each ``(n_i, d)`` set projected on the two leading principal axes of all of them together."""
    stacked = np.concatenate(sets)
    center = stacked.mean(axis=0)
    _, _, vt = np.linalg.svd(stacked - center, full_matrices=False)
    return [(s - center) @ vt[:2].T for s in sets]


def plot_ot_technique(ax: plt.Axes, target: tuple[torch.Tensor, torch.Tensor | None],
                      source: tuple[torch.Tensor, torch.Tensor | None], labels: Sequence[str] = ("parent 1", "parent 2"),
                      title: str = FIG2_CAPTION) -> dict[str, Any]:
    """Draw one layer's OT matching: ``target`` (parent 1, the anchor) and ``source`` (parent 2) as
    ``(W, b)``; returns the coupling ``(n, n)`` and the mean matched and unmatched distances."""
    t, s = neuron_features(target), neuron_features(source)
    plan = coupling(torch.from_numpy(t), torch.from_numpy(s)).numpy()
    match = plan.argmax(axis=1)  # exact EMD with equal widths: a permutation
    fused = (t + s[match]) / 2
    t2, s2, f2 = project_2d(t, s, fused)
    for i, j in enumerate(match):
        ax.plot([t2[i, 0], s2[j, 0]], [t2[i, 1], s2[j, 1]], color="0.7", lw=0.6, zorder=1)
    ax.scatter(t2[:, 0], t2[:, 1], s=22, color="tab:blue", label=f"{labels[0]} (target T)", zorder=2)
    ax.scatter(s2[:, 0], s2[:, 1], s=22, marker="x", color="tab:orange", label=f"{labels[1]} (source S)", zorder=2)
    ax.scatter(f2[:, 0], f2[:, 1], s=30, marker="*", color="tab:green", label="fused: average of each coupled pair",
               zorder=3)
    ax.set_xlabel("principal axis 1 of the incoming weight vectors")
    ax.set_ylabel("principal axis 2")
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title, fontsize=9, wrap=True)
    ax.grid(alpha=0.3)
    matched = np.linalg.norm(t - s[match], axis=1).mean()
    unmatched = np.linalg.norm(t - s, axis=1).mean()  # neuron i against neuron i: naive averaging's pairs
    return {"coupling": plan, "matched distance": float(matched), "index-paired distance": float(unmatched)}


def plot_coupling(ax: plt.Axes, target: tuple[torch.Tensor, torch.Tensor | None],
                  source: tuple[torch.Tensor, torch.Tensor | None], labels: Sequence[str] = ("parent 1", "parent 2")) -> None:
    """The ground cost between every pair of one layer's neurons (squared distance of their
    incoming weight vectors), the source's neurons in the order EMD matches them to the target's,
    so that the coupling (white dots) is the diagonal: each matched pair costs less than most others."""
    t, s = neuron_features(target), neuron_features(source)
    plan = coupling(torch.from_numpy(t), torch.from_numpy(s)).numpy()
    match = plan.argmax(axis=1)
    cost = ((t[:, None, :] - s[None, match, :]) ** 2).sum(-1)
    image = ax.imshow(cost, cmap="viridis")
    ax.scatter(np.arange(len(t)), np.arange(len(t)), s=4, color="white", label="EMD coupling")
    ax.set_xlabel(f"{labels[1]}'s neurons, in the order matched")
    ax.set_ylabel(f"{labels[0]}'s neurons")
    ax.legend(fontsize=8, loc="upper right")
    plt.colorbar(image, ax=ax, fraction=0.046, label="squared distance of incoming weights")


def plot_concept(axes: Sequence[plt.Axes], seed_results: Mapping[str, Mapping[str, Any]],
                 colors: Mapping[str, Any], title: str = FIG1_CAPTION) -> None:
    """Three panels from one seed's results (``{job name: result}``): the parents trained apart,
    every start on the new domain (evaluation before retraining; the parents' on the new domain),
    and the fused agent refined there beside the new agent."""
    first, second, third = axes
    for p in ("parent 1", "parent 2"):
        r = seed_results[p]
        first.plot(r["grid"], r["curve"], color=colors[p], label=f"{p}, on its own variant")
    first.set_title("1. parents trained apart", fontsize=10)
    first.set_xlabel("timesteps")
    first.set_ylabel("mean training-episode reward")
    starts = {"parent 1": np.mean(seed_results["parent 1"]["eval_new"]),
              "parent 2": np.mean(seed_results["parent 2"]["eval_new"]),
              **{a: np.mean(seed_results[a]["eval_before"]) for a in ("fused", "naive averaging", "new")}}
    second.bar(range(len(starts)), list(starts.values()), color=[colors[k] for k in starts])
    second.set_xticks(range(len(starts)), list(starts), rotation=25, fontsize=8)
    second.set_title("2. fused post hoc: every start on the new domain", fontsize=10)
    second.set_ylabel("evaluation reward before retraining")
    for a in ("fused", "new"):
        r = seed_results[a]
        third.plot(r["grid"], r["curve"], color=colors[a], label=f"{a}, on the new domain")
    third.set_title("3. the fused agent refined on the new domain", fontsize=10)
    third.set_xlabel("timesteps")
    for ax in (first, third):
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        ax.xaxis.set_major_formatter(plt.FuncFormatter(lambda v, _: f"{v / 1000:.0f}k"))
    second.grid(alpha=0.3, axis="y")
    first.figure.suptitle(title, fontsize=10)


__all__ = ["FIG1_CAPTION", "FIG2_CAPTION", "neuron_features", "plot_concept", "plot_coupling", "plot_ot_technique",
           "project_2d"]
