"""The paper's two method figures, drawn from real trained models rather than clip-art.

- ``plot_ot_technique`` (the paper's Fig. 2, "Our approach considers the incoming weight vectors of
  each independently trained policy ..."): two parents' first-layer neurons as points (their
  incoming weight vectors, bias appended, projected to the plane of the two largest principal
  components of both sets), the exact EMD coupling between them as lines, and the fused neurons
  (the average of each coupled pair) where they land.
- ``plot_coupling``: the same layer's ground-cost matrix, both networks in their own neuron order,
  with the coupling marked where it falls; ``plot_matching_distances``: histograms of how far
  matched, index-paired and third-network-matched neurons lie apart (why matching matters).
- ``plot_concept`` (the paper's Fig. 1, parents trained apart, fused, refined on a new domain):
  the median seed's parents' training curves on their own variants, every start on the new
  domain, and every arm's retraining curve, on one y-scale.
"""
from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import torch

from renaissance.fusion.transport import coupling
from renaissance.rl.results import JobResult, Results
from renaissance.rl.taskconfig import FUSED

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


def matching_distances(target: tuple[torch.Tensor, torch.Tensor | None], source: tuple[torch.Tensor, torch.Tensor | None],
                       third: tuple[torch.Tensor, torch.Tensor | None]) -> dict[str, np.ndarray]:
    """Per neuron of ``target``'s layer ``(n,)``, the distance of its incoming weight vector (bias
    appended) to: its EMD match in ``source`` ("matched"); ``source``'s neuron of the same index,
    what naive averaging pairs ("index-paired"); its EMD match in ``third``, a network trained
    independently of both ("matched, third network"), the distance matching reaches between
    networks that share nothing but the task's inputs."""
    t, s, o = neuron_features(target), neuron_features(source), neuron_features(third)
    out = {}
    for name, other in (("matched", s), ("matched, third network", o)):
        match = coupling(torch.from_numpy(t), torch.from_numpy(other)).numpy().argmax(axis=1)
        out[name] = np.linalg.norm(t - other[match], axis=1)
    out["index-paired"] = np.linalg.norm(t - s, axis=1)
    return {k: out[k] for k in ("matched", "index-paired", "matched, third network")}


def plot_matching_distances(ax: plt.Axes, distances: Mapping[str, np.ndarray], labels: Sequence[str] = ("parent 1", "parent 2"),
                            third: str = "a third network") -> None:
    """Histograms of ``matching_distances``: why matching matters (matched pairs sit closer than
    index-paired ones) and how much (against the matches with ``third``)."""
    names = {"matched": f"{labels[0]} to {labels[1]}, EMD-matched",
             "index-paired": f"{labels[0]} to {labels[1]}, same index (naive averaging)",
             "matched, third network": f"{labels[0]} to {third}, EMD-matched"}
    bins = np.histogram_bin_edges(np.concatenate(list(distances.values())), bins=24)
    for (key, d), color in zip(distances.items(), ("tab:green", "tab:red", "0.5")):
        ax.hist(d, bins=bins, histtype="step", lw=1.8, color=color, label=f"{names[key]}: mean {d.mean():.2f}")
    ax.set_xlabel("distance between paired neurons' incoming weight vectors (bias appended)")
    ax.set_ylabel("neurons")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)


def plot_coupling(ax: plt.Axes, target: tuple[torch.Tensor, torch.Tensor | None],
                  source: tuple[torch.Tensor, torch.Tensor | None], labels: Sequence[str] = ("parent 1", "parent 2")) -> None:
    """The ground cost between every pair of one layer's neurons (squared distance of their
    incoming weight vectors), both networks' neurons in their own order, with the EMD coupling
    marked where it falls: nothing moves it onto the diagonal, so a reader sees the permutation
    and how cheap each chosen pair is against its row."""
    t, s = neuron_features(target), neuron_features(source)
    plan = coupling(torch.from_numpy(t), torch.from_numpy(s)).numpy()
    match = plan.argmax(axis=1)
    cost = ((t[:, None, :] - s[None, :, :]) ** 2).sum(-1)
    image = ax.imshow(cost, cmap="viridis")
    ax.scatter(match, np.arange(len(t)), s=6, color="white", label="EMD coupling")
    ax.set_xlabel(f"{labels[1]}'s neurons (own order)")
    ax.set_ylabel(f"{labels[0]}'s neurons (own order)")
    ax.legend(fontsize=8, loc="upper right")
    plt.colorbar(image, ax=ax, fraction=0.046, label="squared distance of incoming weights")


def median_seed(results: Results, arm: str = FUSED) -> int:
    """The seed whose ``arm`` ends at the median of the seeds' mean evaluation returns after
    retraining (the lower middle one for an even count): a typical seed, not the first."""
    finals = sorted((float(np.mean(jobs[arm].eval_after)), seed) for seed, jobs in results.items() if arm in jobs)
    if not finals:
        raise ValueError(f"no seed has a finished {arm!r} arm")
    return finals[(len(finals) - 1) // 2][1]


def plot_concept(axes: Sequence[plt.Axes], seed_results: Mapping[str, JobResult],
                 colors: Mapping[str, Any], parents: Sequence[str], arms: Sequence[str], seed: int | None = None,
                 title: str = FIG1_CAPTION) -> None:
    """Three panels from one seed's results (``{job name: result}``), on one y-scale (episode
    return): the parents trained apart, every start on the new domain (the parents' evaluation
    there and each arm's before retraining), and every arm refined there."""
    first, second, third = axes
    for p in parents:
        r = seed_results[p]
        first.plot(r.grid, r.curve, color=colors[p], label=f"{p}, on its own variant")
    first.set_title("1. parents trained apart", fontsize=10)
    starts = {**{p: np.mean(seed_results[p].eval_new) for p in parents},
              **{a: np.mean(seed_results[a].eval_before) for a in arms}}
    second.bar(range(len(starts)), list(starts.values()), color=[colors[k] for k in starts])
    second.set_xticks(range(len(starts)), list(starts), rotation=25, fontsize=8)
    second.set_title("2. fused post hoc: every start on the new domain", fontsize=10)
    second.set_xlabel("evaluated before any retraining")
    for a in arms:
        r = seed_results[a]
        third.plot(r.grid, r.curve, color=colors[a], label=a)
    third.set_title("3. every arm refined on the new domain", fontsize=10)
    first.set_ylabel("episode return\n(panels 1, 3: training episodes; 2: evaluation)")
    for ax in (first, third):
        ax.set_xlabel("PPO timesteps")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        ax.xaxis.set_major_formatter(plt.FuncFormatter(lambda v, _: f"{v / 1000:.0f}k"))
    second.grid(alpha=0.3, axis="y")
    low = min(ax.get_ylim()[0] for ax in axes)
    high = max(ax.get_ylim()[1] for ax in axes)
    for ax in axes:
        ax.set_ylim(low, high)
    text = title + ("" if seed is None else f" Drawn from seed {seed}, the median seed by the fused agent's final "
                                          "evaluation return.")
    first.figure.suptitle(textwrap.fill(text, 160), fontsize=10)


__all__ = ["FIG1_CAPTION", "FIG2_CAPTION", "matching_distances", "median_seed", "neuron_features", "plot_concept",
           "plot_coupling", "plot_matching_distances", "plot_ot_technique", "project_2d"]
