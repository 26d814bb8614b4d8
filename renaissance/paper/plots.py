"""The paper's own figures: MNIST's confusion matrices and predictions, HalfCheetah's joint motion,
FetchReach's reach profile and goal regions."""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns
from matplotlib.patches import Rectangle

from renaissance.analysis.plots import job_colors
from renaissance.rl.episodes import make_env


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


def plot_joint_motion(ax: plt.Axes, motion: Mapping[int, Mapping[str, Mapping[str, float]]],
                      jobs: Sequence[str] = ("parent 1", "parent 2", "new", "fused", "original 1", "original 2")) -> None:
    """Grouped bars: per joint, each job's joint-motion std (``kinematics.seed_motion``), mean over
    seeds with each seed's value as a dot. Parents are on their own variant, arms on the new domain."""
    rows = [{"joint": joint, "job": job, "std": v, "seed": s}
            for s, m in motion.items() for job in jobs for joint, v in m[job].items()]
    df = pd.DataFrame(rows)
    palette = job_colors(list(jobs))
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
    jobs = list(next(iter(reach.values())))
    palette = job_colors(jobs)
    rng = np.random.default_rng(0)  # horizontal jitter only, so dots of equal value do not hide each other
    for i, job in enumerate(jobs):
        d = np.array([r[job]["final distance"] for r in reach.values()])
        ax.scatter(i + rng.uniform(-0.12, 0.12, len(d)), d, color=palette.get(job, "k"), s=25, edgecolor="k", lw=0.4)
    ax.axhline(threshold, color="grey", lw=0.8, ls=":")
    ax.set_yscale("log")
    ax.set_xticks(range(len(jobs)), jobs, rotation=20)
    ax.set_ylabel("final gripper-goal distance (m)")
    ax.grid(alpha=0.3, axis="y")


def plot_goal_regions(ax_row: Sequence[plt.Axes], config, resets: int = 300) -> None:
    """FetchReach: per domain, the goals of ``resets`` resets in the camera's view coordinates
    (h to the right, v up; ``renaissance.envs.fetch``), with the domain's region drawn."""
    from renaissance.envs.fetch import view_coordinates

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


__all__ = ["plot_confusion", "plot_goal_regions", "plot_joint_motion", "plot_predictions", "plot_reach"]
