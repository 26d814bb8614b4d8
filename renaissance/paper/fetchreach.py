"""FetchReach's own cells (notebook 05): the goal regions, where the gripper goes, the curves split
by whether the parents learned, the renders per group, and the behaviour claims."""
from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
from IPython.display import Markdown, display

from renaissance.analysis import claim_tables, render, section, summaries
from renaissance.analysis.plots import plot_bands, plot_frames
from renaissance.paper import claims, kinematics
from renaissance.paper.configs import ARMS
from renaissance.paper.plots import plot_goal_regions, plot_reach
from renaissance.rl.episodes import make_env
from renaissance.rl.results import Results
from renaissance.rl.taskconfig import FUSED, TaskConfig, arms_of, kw
from renaissance.sweeps.folder import SweepFolder

PAPER_STEPS = 25_000
"""the paper's step of the speed claim, marked on the curves"""


def domains_figure(config: TaskConfig) -> None:
    """The three domains' goals in the camera's view, and the default camera's view itself."""
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.8))
    plot_goal_regions(axes[:3], config)
    env = make_env(config.env_id, kw(config.new_kwargs), render_mode="rgb_array")
    env.reset(seed=0)
    axes[3].imshow(env.render())
    axes[3].set_title("the default camera's view")
    axes[3].axis("off")
    env.close()
    plt.show()


def reach(config: TaskConfig, scale: str, results: Results) -> dict[int, dict[str, dict[str, float]]]:
    """``{seed: {job: reach profile}}`` of every finished seed (cached)."""
    return {s: kinematics.seed_reach(config, scale, s) for s in results}


def _mark_paper_steps(ax: plt.Axes) -> None:
    ax.axvline(PAPER_STEPS, color="grey", lw=0.8, ls="--", label="the paper's 25k steps")
    ax.legend(fontsize=8)


def split_curves(config: TaskConfig, groups: dict[str, Results]) -> None:
    """The retraining curves of each group of seeds (``summaries.by_parents_reaching``), side by side."""
    fig, axes = plt.subplots(1, len(groups), figsize=(8 * len(groups), 4.2), sharey=True, squeeze=False)
    for ax, (label, g) in zip(axes[0], groups.items()):
        plot_bands(ax, *summaries.curves_by_arm(g, arms_of(config)), "mean training-episode reward", "timesteps on the new domain",
                   threshold=config.threshold)
        _mark_paper_steps(ax)
        ax.set_title(f"{label}: seeds {list(g)}")
    plt.show()


def pooled_curves(config: TaskConfig, results: Results) -> None:
    fig = section.plot_curves(config, results, threshold_label="the paper's threshold")
    _mark_paper_steps(fig.axes[0])
    fig.axes[0].set_title(f"FetchReach, retraining on the new domain, every seed pooled ({len(results)} seeds)")
    plt.show()


def reach_tables(profiles: dict[int, dict[str, dict[str, float]]]) -> None:
    """The reach profiles over seeds, and each seed's final distance as a dot."""
    display(pd.DataFrame(summaries.reach_summary(profiles)).T.round(3).astype({"seeds reaching": int, "seeds": int}))
    fig, ax = plt.subplots(figsize=(9, 3.8))
    plot_reach(ax, profiles)
    ax.set_title("final gripper-goal distance, one dot per seed; dotted: the env's 5 cm success distance")
    plt.show()


def means_by_group(groups: dict[str, Results]) -> pd.DataFrame:
    return pd.DataFrame({f"{label} (seeds {list(g)})": {a: v["mean"] for a, v in summaries.eval_table(g, ARMS, "eval_after").items()}
                         for label, g in groups.items()}).round(2)


def renders(config: TaskConfig, scale: str, groups: dict[str, Results]) -> None:
    """The fused agent's representative episodes in each group; the first group's animated."""
    for k, (label, g) in enumerate(groups.items()):
        for pick in render.representative_episodes(g, FUSED):
            model, stats = SweepFolder(config, scale).model(pick.seed, FUSED)
            episode = render.render_episode(model, config.env_id, kw(config.new_kwargs), seed=pick.reset_seed,
                                            stats=stats, every=3, before=pick.before)
            print(f"{label}, {pick.label}: evaluation episode {pick.index}, return {pick.reward:.2f} "
                  f"(replayed here {episode.reward:.2f})")
            plot_frames(episode.pick(6), ncols=6)
            plt.suptitle(f"fused agent after retraining ({label}): return {pick.reward:.2f}", y=1.02)
            plt.show()
            if k == 0:
                display(render.Animation(episode, shrink=3, fps=10))


def claims_where_parents_reach(config: TaskConfig, groups: dict[str, Results]) -> Markdown:
    """The section's claims on the seeds where both parents reach (none with fewer than two)."""
    reaching = groups.get("both parents reach", {})
    scored = claims.fetchreach(reaching, config) if len(reaching) > 1 else []
    display(claim_tables.table(scored))
    return Markdown(claim_tables.summary(scored))


def what_the_agents_do(configs: dict[str, TaskConfig], scale: str) -> None:
    """Per config (``answer.behaviour_configs``: the pilot's seeds under each protocol, then a
    protocol's confirmatory seeds once all are finished): which jobs reach their goals in which
    seeds, from the success the sweep recorded (``summaries.reaching_table``), then the behaviour
    claims (``claims.fetchreach_behaviour``, exploratory)."""
    for label, config in configs.items():
        results = SweepFolder(config, scale).results()
        print(label)
        if not results:
            print("no finished seed")
            continue
        display(pd.DataFrame(summaries.reaching_table(results)).T.round({"success": 2}))
        moves = claims.fetchreach_behaviour(results)
        display(claim_tables.table(moves))
        display(Markdown(claim_tables.reading(moves)))


__all__ = ["PAPER_STEPS", "what_the_agents_do", "claims_where_parents_reach", "domains_figure", "means_by_group",
           "pooled_curves", "reach", "reach_tables", "renders", "split_curves"]
