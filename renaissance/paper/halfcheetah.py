"""HalfCheetah's own cells (notebook 04): the joint-motion profiles behind the paper's kinematics
claims, and how far the as-published protocol's episode end explains its parents."""
from __future__ import annotations

from collections.abc import Mapping

import matplotlib.pyplot as plt
import pandas as pd
from IPython.display import display

from renaissance.analysis import section, summaries
from renaissance.paper import kinematics, numbers, published
from renaissance.paper.configs import PARENTS
from renaissance.paper.plots import plot_joint_motion
from renaissance.rl.results import Results
from renaissance.rl.taskconfig import TaskConfig


def motion(config: TaskConfig, scale: str, results: Results) -> dict[int, dict[str, dict[str, float]]]:
    """``{seed: {job: {joint: std}}}``: every finished seed's joint-motion profiles (cached)."""
    return {s: kinematics.seed_motion(config, scale, s) for s in results}


def motion_figure(profiles: Mapping[int, Mapping[str, Mapping[str, float]]]) -> None:
    fig, ax = plt.subplots(figsize=(10, 4))
    plot_joint_motion(ax, profiles)
    ax.set_title("Joint motion: parents on their own variant, arms on the new domain after retraining")
    plt.show()


def profile_distances(profiles: Mapping[int, Mapping[str, Mapping[str, float]]]) -> pd.DataFrame:
    """Per pair of jobs, the distance between their profiles: mean over seeds and std across them."""
    distances = pd.DataFrame({s: summaries.profile_distances(m) for s, m in profiles.items()})
    return pd.DataFrame({"mean over seeds": distances.mean(axis=1), "std across seeds": distances.std(axis=1)}).round(3)


def parent_ratio(results: Results, published_parents: Results) -> None:
    """Parent 2's mean over parent 1's on their own variants: the paper's, ours, as published."""
    paper_ratio = numbers.PARENTS["HalfCheetah"]["second"][0] / numbers.PARENTS["HalfCheetah"]["first"][0]
    own = {k: summaries.eval_table(r, PARENTS, "eval_own") for k, r in (("ours", results), ("as published", published_parents)) if r}
    print("parent 2 / parent 1, means on their own variants: " + ", ".join(
        [f"the paper {paper_ratio:.0%}"] + [f"{k} {t['parent 2']['mean'] / t['parent 1']['mean']:.0%}" for k, t in own.items()]))


def episode_end(config: TaskConfig, published_config: TaskConfig, scale: str, published_parents: Results) -> None:
    """Every finished parent evaluated again with the other protocol's episode end, on its own episodes."""
    if not published_parents:
        return
    table = pd.concat({
        "ours": section.evaluate_under(config, scale, {"episode_end": "pybulletgym"}).set_axis(["never", "pybulletgym"], axis=1),
        "as published": section.evaluate_under(published_config, scale, {"episode_end": "never"})
        .set_axis(["pybulletgym", "never"], axis=1)[["never", "pybulletgym"]],
    }, names=["trained under"])
    display(table.groupby(["trained under", "job"]).mean().round(2).rename(columns=lambda c: f"evaluated with episode end {c}"))


def episode_end_alone(results: Results, published_parents: Results, scale: str) -> None:
    """Table IV with the paper's episode end alone (``--only episode_end``) between ours and the
    as-published parents, and how far of the way it moves parent 2."""
    _, _, alone = published.train_or_read("halfcheetah", scale, train_missing=False, only=["episode_end"])
    display(published.parents_by_run("HalfCheetah", {"ours": results, "pybulletgym's episode end alone": alone,
                                                     "as published": published_parents}))
    if not (alone and published_parents):
        print("the episode-end-alone parents are not finished yet")
        return
    second = {k: summaries.eval_table(r, PARENTS, "eval_own")["parent 2"]["mean"]
              for k, r in (("ours", results), ("alone", alone), ("published", published_parents))}
    print(f"parent 2: the episode end alone moves it from {second['ours']:.2f} to {second['alone']:.2f}, "
          f"{(second['alone'] - second['ours']) / (second['published'] - second['ours']):.0%} of the way "
          f"to the as-published {second['published']:.2f}")


__all__ = ["episode_end", "episode_end_alone", "motion", "motion_figure", "parent_ratio", "profile_distances"]
