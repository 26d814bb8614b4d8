"""The notebooks' figures: each arm's colour, learning-curve bands, confusion matrices, frames and
renders, joint motion and reach profiles, FetchReach's goal regions."""
from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
import seaborn as sns
from scipy import stats

from .verdicts import bimodal


ARM_COLORS = dict(zip(("new", "fused", "original 1", "original 2", "naive averaging"),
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


def plot_confusion(ax: plt.Axes, matrix: np.ndarray, labels: Sequence[str] = ("yes", "no"),
                   title: str = "") -> None:
    """Heatmap of a normalised confusion matrix (rows: true label, columns: predicted)."""
    sns.heatmap(np.asarray(matrix), annot=True, fmt=".3f", cmap="Blues", vmin=0, vmax=1, cbar=False,
                xticklabels=labels, yticklabels=labels, ax=ax)
    ax.set_xlabel("predicted label")
    ax.set_ylabel("true label")
    ax.set_title(title)


def plot_predictions(images: np.ndarray, y_true: np.ndarray, y_pred: np.ndarray, yes: int = 1,
                     ncols: int = 10) -> plt.Figure:
    """Grid of images titled with the prediction; false negatives (true yes, predicted no) in red."""
    n = len(images)
    nrows = int(np.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(1.1 * ncols, 1.3 * nrows))
    for ax in np.ravel(axes):
        ax.axis("off")
    for ax, img, t, p in zip(np.ravel(axes), images, y_true, y_pred):
        fn = t == yes and p != yes
        ax.imshow(img, cmap="gray_r")
        ax.set_title("yes" if p == yes else "no", color="red" if fn else "black", fontsize=9,
                     fontweight="bold" if fn else "normal")
    fig.tight_layout()
    return fig


def plot_frames(frames: "Frames", ncols: int = 4, crop: tuple[int, int] = (8, 8)) -> plt.Figure:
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


def plot_domains(ax_row: Sequence[plt.Axes], pictures: Mapping[str, "Frames"], crop: tuple[int, int] = (8, 8),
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


def job_colors() -> dict[str, object]:
    """Colours of every job: the parents in greys, the arms as in the retraining curves."""
    from .protocol import ARMS

    return {"parent 1": "0.25", "parent 2": "0.6", **arm_colors(ARMS)}


def plot_joint_motion(ax: plt.Axes, motion: Mapping[int, Mapping[str, Mapping[str, float]]],
                      jobs: Sequence[str] = ("parent 1", "parent 2", "new", "fused", "original 1", "original 2")) -> None:
    """Grouped bars: per joint, each job's joint-motion std (``kinematics.seed_motion``), mean over
    seeds with each seed's value as a dot. Parents are on their own variant, arms on the new domain."""
    import pandas as pd

    rows = [{"joint": joint, "job": job, "std": v, "seed": s}
            for s, m in motion.items() for job in jobs for joint, v in m[job].items()]
    df = pd.DataFrame(rows)
    palette = {j: job_colors()[j] for j in jobs}
    sns.barplot(df, x="joint", y="std", hue="job", hue_order=list(jobs), palette=palette, errorbar=None, ax=ax, alpha=0.8)
    sns.stripplot(df, x="joint", y="std", hue="job", hue_order=list(jobs), palette=palette, dodge=True, size=3,
                  color="k", legend=False, ax=ax, edgecolor="k", linewidth=0.5)
    ax.set_ylabel("std of scaled joint position")
    ax.set_xlabel("")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8, ncols=len(jobs) // 2)


def plot_reach(ax: plt.Axes, reach: Mapping[int, Mapping[str, Mapping[str, float]]], threshold: float = 0.05) -> None:
    """FetchReach: per job, the gripper's mean final distance to the goal in each seed
    (``kinematics.seed_reach``; a dot per seed, log scale), against the env's success distance."""
    jobs, palette = list(next(iter(reach.values()))), job_colors()
    rng = np.random.default_rng(0)  # horizontal jitter only, so dots of equal value do not hide each other
    for i, job in enumerate(jobs):
        d = np.array([r[job]["final distance"] for r in reach.values()])
        ax.scatter(i + rng.uniform(-0.12, 0.12, len(d)), d, color=palette.get(job, "k"), s=25, edgecolor="k", lw=0.4)
    ax.axhline(threshold, color="grey", lw=0.8, ls=":")
    ax.set_yscale("log")
    ax.set_xticks(range(len(jobs)), jobs, rotation=20)
    ax.set_ylabel("final gripper-goal distance (m)")
    ax.grid(alpha=0.3, axis="y")


# ---------------------------------------------------------------------------
# Section notebooks: the tables every RL section shows
# ---------------------------------------------------------------------------

def plot_goal_regions(ax_row: Sequence[plt.Axes], config, resets: int = 300) -> None:
    """FetchReach: per domain, the goals of ``resets`` resets in the camera's view coordinates
    (h to the right, v up; ``renaissance.envs.fetch``), with the domain's region drawn."""
    from matplotlib.patches import Rectangle

    from .envs.fetch import view_coordinates
    from .episodes import make_env

    for ax, (title, kwargs) in zip(ax_row, config.domains().items()):
        env = make_env(config.env_id, kwargs)
        goals = []
        for s in range(resets):
            obs, _ = env.reset(seed=s)
            goals.append(obs["desired_goal"] - env.unwrapped.initial_gripper_xpos)
        u = env.unwrapped
        hv = view_coordinates(np.array(goals))
        for (h0, h1), (v0, v1) in u.include:
            ax.add_patch(Rectangle((h0, v0), h1 - h0, v1 - v0, color="tab:green", alpha=0.15, lw=0))
        for (h0, h1), (v0, v1) in u.exclude:
            ax.add_patch(Rectangle((h0, v0), h1 - h0, v1 - v0, color="tab:red", alpha=0.15, lw=0))
        ax.scatter(hv[:, 0], hv[:, 1], s=5, color="black")
        ax.set_xlim(-1, 1)
        ax.set_ylim(-1, 1)
        ax.set_aspect("equal")
        ax.set_title(title)
        ax.set_xlabel("h: left to right in the camera's view")
        env.close()
    ax_row[0].set_ylabel("v: bottom to top (z)")


def show_renders(config, scale: str, results, arm: str = "fused", every: int = 3, clip: int | None = 300,
                 strip: int = 8, ncols: int = 4, moves=None, verb: str = "walk", **animation) -> None:
    """Render ``arm``'s representative evaluation episodes, each replayed as the evaluation played
    it: a line with the recorded and replayed returns, a filmstrip of ``strip`` frames spread over
    the whole episode, and an animation of its first ``clip`` steps (all of it for None). With
    ``moves`` (``behaviour.of_jobs``), an arm whose episodes both walk and stand shows one of each
    (``render.episodes_by_gait``); otherwise the median episode, or one per return mode
    (``render.representative_episodes``)."""
    from IPython.display import display

    from . import render, sweep
    from .protocol import kw

    picks = render.episodes_by_gait(results, moves, arm, verb=verb) if moves else None
    for pick in picks or render.representative_episodes(results, arm):
        model, stats = sweep.load_job_model(config, scale, pick.seed, arm)
        episode = render.render_episode(model, config.env_id, kw(config.new_kwargs), seed=pick.reset_seed,
                                        stats=stats, every=every, before=pick.before)
        print(f"{pick.label}: evaluation episode {pick.index}, return {pick.reward:.2f}; replayed here "
              f"{episode.reward:.2f} ({episode.reward / pick.reward - 1:+.1%}), {episode.steps[-1]} steps")
        plot_frames(episode.pick(strip), ncols=ncols)
        plt.suptitle(f"{arm} after retraining, {pick.label}: return {pick.reward:.2f}", y=1.02)
        plt.show()
        display(render.Animation(episode if clip is None else episode.until(clip), **animation))


__all__ = ["ARM_COLORS", "arm_colors", "job_colors", "plot_bands", "plot_confusion", "plot_domains", "plot_frames",
           "plot_goal_regions", "plot_joint_motion", "plot_predictions", "plot_reach", "show_renders"]
