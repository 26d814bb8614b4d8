"""The notebooks' figures for any task: each arm's colour, learning-curve bands, frames, domains
and renders. The paper's own figures (MNIST, joint motion, reach, goal regions) are
``renaissance.paper.plots``."""
from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
import seaborn as sns
from IPython.display import display
from scipy import stats

from renaissance.analysis import render
from renaissance.analysis.stat_tests import bimodal
from renaissance.rl.taskconfig import FUSED, NAIVE, NEW, kw, parent_index
from renaissance.sweeps.folder import SweepFolder

ARM_COLORS = dict(zip((NEW, FUSED, "original 1", "original 2", NAIVE),
                      sns.color_palette("colorblind", 5)))
"""each arm's colour in every notebook; MNIST's retrained parents take their RL counterparts'"""
ARM_COLORS |= {"original 0s": ARM_COLORS["original 1"], "original 1s": ARM_COLORS["original 2"]}


def arm_colors(arms: Sequence[str]) -> dict[str, tuple]:
    """``ARM_COLORS`` for the arms it names; any other name (a user's arm, "SB3 loop") takes the
    palette's next colours, in order, so two figures with the same names agree."""
    spare = iter(sns.color_palette("colorblind", 10)[5:] + sns.color_palette("dark", 10))
    return {a: ARM_COLORS[a] if a in ARM_COLORS else next(spare) for a in arms}


def plot_bands(ax: plt.Axes, x: np.ndarray, runs: Mapping[str, np.ndarray], ylabel: str,
               xlabel: str, ours: Sequence[str] = (), threshold: float | None = None,
               threshold_label: str = "the paper's threshold") -> None:
    """One line per arm: mean over seeds with a 95 % t band (mean ± t(0.975, n - 1) s.e., n the seeds
    with an episode ending in the window: at 5 seeds the quantile is 2.78, not 1.96), clipped to the
    seeds' own range; where the seeds' final values split in two (``verdicts.bimodal``), each seed's
    curve is drawn faint behind the mean, which is then no run's.

    ``runs[arm]`` has shape ``(n_seeds, len(x))``; arms named in ``ours`` (not in the paper)
    are drawn dashed and labelled "(ours)". ``threshold``: a dotted line, named in the legend.
    Lines added to ``ax`` after this call reach the legend with ``ax.legend()``.
    """
    colors = arm_colors(list(runs))
    for arm, y in runs.items():
        y = np.asarray(y, dtype=float)
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # windows where no episode ended: NaN, not drawn
            m = np.nanmean(y, axis=0)
            n = np.sum(np.isfinite(y), axis=0)
            se = np.nanstd(y, axis=0, ddof=1) / np.sqrt(n) if len(y) > 1 else None
            half = None if se is None else stats.t.ppf(0.975, np.maximum(n - 1, 1)) * np.where(n > 1, se, np.nan)
        label = f"{arm} (ours)" if arm in ours else arm
        ax.plot(x, m, color=colors[arm], ls="--" if arm in ours else "-", label=label)
        if half is not None:
            # clipped to the seeds' own range: a band for the mean beyond every run (above a reward's
            # maximum, say, where seeds split into two modes) says nothing about them
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                lo, hi = np.nanmin(y, axis=0), np.nanmax(y, axis=0)
            ax.fill_between(x, np.maximum(m - half, lo), np.minimum(m + half, hi), color=colors[arm], alpha=0.2, lw=0)
            ends = [row[np.isfinite(row)][-1] for row in y if np.isfinite(row).any()]
            if bimodal(ends) is not None:  # seeds split in two: the mean line is no run's, so draw each, faint
                for run in y:
                    ax.plot(x, run, color=colors[arm], lw=0.6, alpha=0.35)
    if threshold is not None:
        ax.axhline(threshold, color="grey", lw=0.8, ls=":", label=f"{threshold_label} ({threshold:g})")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if np.nanmax(np.abs(x)) >= 10_000:  # timesteps: 100k, not 100000
        ax.xaxis.set_major_formatter(plt.FuncFormatter(lambda v, _: f"{v / 1000:.0f}k"))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def plot_frames(frames: render.Frames, ncols: int = 4, crop: tuple[int, int] = (8, 8)) -> plt.Figure:
    """Grid of an episode's frames (``render.Frames``), each cropped by 1/``crop`` (rows, cols) per side;
    the env's marks (the Reacher target) circled in white."""
    images = frames.images
    nrows = int(np.ceil(len(images) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(2.8 * ncols, 2.3 * nrows), squeeze=False)  # a notebook stays under 1 MB
    for ax in axes.ravel():
        ax.axis("off")
    for ax, image, step, marks in zip(axes.ravel(), images, frames.steps, frames.marks):
        h, w = image.shape[:2]
        top, left = h // crop[0], w // crop[1]
        ax.imshow(image[top: h - top, left: w - left])
        if len(marks):
            ax.scatter(marks[:, 0] - left, marks[:, 1] - top, s=160, facecolors="none", edgecolors="white", lw=1.5)
        ax.set_title(f"step {step}", fontsize=9)
    fig.tight_layout()
    return fig


def plot_domains(ax_row: Sequence[plt.Axes], pictures: Mapping[str, render.Frames], crop: tuple[int, int] = (8, 8),
                 outline: np.ndarray | None = None, outline_label: str = "") -> None:
    """One panel per domain (``render.domain_picture``): a render, every sampled target as a dot,
    the rendered reset's target circled, and ``outline`` (pixel points ``(n, 2)`` of a closed curve,
    such as the arm's reach: ``render.world_outline``) dashed."""
    for ax, (title, pic) in zip(ax_row, pictures.items()):
        image, marks = pic.images[0], pic.marks[0]
        h, w = image.shape[:2]
        top, left = h // crop[0], w // crop[1]
        ax.imshow(image[top: h - top, left: w - left])
        ax.scatter(marks[1:, 0] - left, marks[1:, 1] - top, s=5, color="gold", label=f"{len(marks)} sampled targets")
        ax.scatter(marks[:1, 0] - left, marks[:1, 1] - top, s=160, facecolors="none", edgecolors="white", lw=1.5,
                   label="this reset's target")
        if outline is not None:
            ax.plot(outline[:, 0] - left, outline[:, 1] - top, ls="--", color="white", lw=1.2, label=outline_label)
        ax.set_xlim(0, w - 2 * left)
        ax.set_ylim(h - 2 * top, 0)
        ax.set_title(title)
        ax.axis("off")
    ax_row[0].legend(loc="lower left", fontsize=7, framealpha=0.8)


def job_colors(jobs: Sequence[str]) -> dict[str, object]:
    """Colours of ``jobs`` (a task's parents and arms): the parents in greys, the arms as in the
    retraining curves."""
    parents = [j for j in jobs if parent_index(j) is not None]
    greys = {p: f"{0.25 + 0.35 * k / max(1, len(parents) - 1):.2f}" for k, p in enumerate(parents)}
    return {**greys, **arm_colors([j for j in jobs if j not in greys])}


def show_renders(config, scale: str, results, arm: str = FUSED, every: int = 3, clip: int | None = 300,
                 strip: int = 8, ncols: int = 4, moves=None, verb: str = "walk", **animation) -> None:
    """Render ``arm``'s representative evaluation episodes, each replayed as the evaluation played
    it: a line with the recorded and replayed returns, a filmstrip of ``strip`` frames spread over
    the whole episode, and an animation of its first ``clip`` steps (all of it for None). With
    ``moves`` (``behaviour.of_jobs``), an arm whose episodes both walk and stand shows one of each
    (``render.episodes_by_gait``); otherwise the median episode, or one per return mode
    (``render.representative_episodes``)."""
    picks = render.episodes_by_gait(results, moves, arm, verb=verb) if moves else None
    for pick in picks or render.representative_episodes(results, arm):
        model, stats = SweepFolder(config, scale).model(pick.seed, arm)
        episode = render.render_episode(model, config.env_id, kw(config.new_kwargs), seed=pick.reset_seed,
                                        stats=stats, every=every, before=pick.before)
        print(f"{pick.label}: evaluation episode {pick.index}, return {pick.reward:.2f}; replayed here "
              f"{episode.reward:.2f} ({episode.reward / pick.reward - 1:+.1%}), {episode.steps[-1]} steps")
        plot_frames(episode.pick(strip), ncols=ncols)
        plt.suptitle(f"{arm} after retraining, {pick.label}: return {pick.reward:.2f}", y=1.02)
        plt.show()
        display(render.Animation(episode if clip is None else episode.until(clip), **animation))


__all__ = ["ARM_COLORS", "arm_colors", "job_colors", "plot_bands", "plot_domains", "plot_frames", "show_renders"]
