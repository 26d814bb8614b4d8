"""Reacher's own cells (notebook 02): the three domains seen from above, the fused agent's renders
with its targets' distances, and the check of the population trainer against SB3's loop over the
whole section."""
from __future__ import annotations

import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import display
from scipy.stats import mannwhitneyu

from renaissance.analysis import render, summaries
from renaissance.analysis.plots import plot_bands, plot_domains, plot_frames
from renaissance.envs.reacher import reach_radius, target_distances
from renaissance.paper import numbers
from renaissance.paper.configs import ARMS, PARENTS
from renaissance.rl.results import Results
from renaissance.rl.taskconfig import FUSED, TaskConfig, kw
from renaissance.sweeps import sweep
from renaissance.sweeps.folder import SweepFolder


def domains_figure(config: TaskConfig, resets: int = 300, seed: int = 3) -> None:
    """Each domain from above: one reset with its target circled, the targets of ``resets`` resets,
    the arm's reach; then the share of targets beyond it."""
    domains = {"parent 1: quadrant 1": config.parent_kwargs[0], "parent 2: quadrant 2": config.parent_kwargs[1],
               "new domain: quadrants 1 and 2": config.new_kwargs}
    pictures = {t: render.domain_picture(config.env_id, kw(k), resets=resets, seed=seed) for t, k in domains.items()}
    radius = reach_radius()
    outline = render.world_outline(config.env_id, kw(config.new_kwargs), radius)
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    plot_domains(axes, pictures, outline=outline, outline_label=f"the arm's reach ({radius:.2f} m)")
    plt.show()
    beyond = {t: float(np.mean(target_distances(kw(k)["quadrants"], resets, seed=seed) > radius)) for t, k in domains.items()}
    print(f"share of the {resets} targets beyond the arm's reach: " + ", ".join(f"{t} {v:.0%}" for t, v in beyond.items()))


def renders(config: TaskConfig, scale: str, results: Results) -> None:
    """The fused agent's representative episodes: their first 60 steps as frames, the whole as an
    animation, and where the target lies against the arm's reach."""
    radius = reach_radius()
    for pick in render.representative_episodes(results, FUSED):
        model, stats = SweepFolder(config, scale).model(pick.seed, FUSED)
        episode = render.render_episode(model, config.env_id, kw(config.new_kwargs), seed=pick.reset_seed, stats=stats,
                                        every=2, before=pick.before)
        target = target_distances(kw(config.new_kwargs)["quadrants"], 1, seed=pick.reset_seed)[0]
        print(f"{pick.label}: evaluation episode {pick.index}, return {pick.reward:.2f} (replayed here "
              f"{episode.reward:.2f}); its target is {target:.2f} m from the base, "
              f"{'within' if target <= radius else 'beyond'} the arm's reach ({radius:.2f} m)")
        plot_frames(episode.until(60).pick(6), ncols=6)
        plt.show()
        display(render.Animation(episode, fps=15))


def evidence(config: TaskConfig, results: Results, scale: str) -> None:
    """The numbers 02's verdict rests on: the parents beside the paper's, the highest mean and the
    lowest episode std after retraining, the speed claim per seed, every start on the new domain."""
    claim = numbers.SPEED_CLAIMS["Reacher"]
    reach = summaries.threshold_table(results, config.threshold, ARMS)
    own = summaries.eval_table(results, PARENTS, "eval_own")
    before = summaries.eval_table(results, ARMS, "eval_before")
    after = summaries.eval_table(results, ARMS, "eval_after")
    best = max(ARMS, key=lambda a: after[a]["mean"])
    steadiest = min(ARMS, key=lambda a: after[a]["episode_std"])
    fused_by = [s is not None and s <= claim["fused_steps"] for s in reach[FUSED]]
    others_by = {a: sum(s is not None and s <= claim["fused_steps"] for s in reach[a]) for a in ARMS if a != FUSED}
    print(f"Scale: {scale}, {len(results)} seeds.")
    print(f"1. Parents (Table IV): ours {own['parent 1']['mean']:.2f} / {own['parent 2']['mean']:.2f} "
          f"vs the paper's {numbers.PARENTS['Reacher']['first'][0]} / {numbers.PARENTS['Reacher']['second'][0]}.")
    print(f"2. Highest mean reward after retraining (paper: fused): {best} ({after[best]['mean']:.2f}; "
          f"fused {after['fused']['mean']:.2f} ± {after['fused']['seed_std']:.2f} across seeds).")
    print(f"3. Lowest episode std after retraining (paper: fused): {steadiest} ({after[steadiest]['episode_std']:.2f}; "
          f"fused {after['fused']['episode_std']:.2f}).")
    print(f"4. Fused passes {config.threshold} by {claim['fused_steps']:,} steps in {sum(fused_by)}/{len(fused_by)} seeds; "
          f"other arms doing the same (seeds): {others_by}.")
    print(f"5. Before retraining on the new domain: fused {before['fused']['mean']:.2f}, naive averaging "
          f"{before['naive averaging']['mean']:.2f}, originals {before['original 1']['mean']:.2f} / "
          f"{before['original 2']['mean']:.2f}, new {before['new']['mean']:.2f}.")


def trainer_agreement(config: TaskConfig, results: Results, scale: str, train_missing: bool) -> pd.DataFrame:
    """The whole section again with the population trainer (its own cache key), job by job against
    SB3's loop: per evaluation, Welch's test on the per-seed means (no difference detected when it
    does not reject at 5 % over the rows, Bonferroni; the Mann-Whitney p beside it) and Welch's TOST
    within the task's practical margin (equivalence shown). Returns that table; shows the curves of
    both, the steps to the threshold, both counts, the throughput and the core-hours."""
    pop_config = dataclasses.replace(config, trainer="population")
    pop = sweep.train_or_read(pop_config, scale, train_missing)
    rows = [(p, k) for p in PARENTS for k in ("eval_own", "eval_new")] + [(a, k) for a in ARMS for k in ("eval_before", "eval_after")]
    comparison = summaries.compare_runs(results, pop, rows, equivalence=config.equivalence_margin) if pop else {}
    print(f"population trainer: {len(pop)} of {len(config.seeds)} seeds complete")
    display(pd.DataFrame(comparison).T.rename(columns={"mean a": "SB3 loop", "mean b": "population", "std a": "SB3 std",
                                                       "std b": "population std"}).round(3))
    if pop:
        _curves_side_by_side(results, pop)
        reach = {k: pd.DataFrame(summaries.threshold_summary(summaries.threshold_table(r, config.threshold, ARMS))).T
                 for k, r in (("SB3 loop", results), ("population", pop))}
        display(pd.concat(reach, axis=1))
    agree = [k for k, v in comparison.items() if v["agrees"]]
    print(f"Rows with no difference detected (Welch, Bonferroni): {len(agree)} of {len(comparison)}; with one: "
          f"{[k for k, v in comparison.items() if not v['agrees']] or 'none'}.")
    shown = [k for k, v in comparison.items() if v.get("equivalent")]
    print(f"Rows shown equivalent within ±{config.equivalence_margin:g} (TOST at 0.05): {len(shown)} of {len(comparison)}"
          f"{': ' + ', '.join(shown) if shown else ''}.")
    sb3_rate = np.mean([r[n].steps_per_second for r in results.values() for n in PARENTS + ARMS])
    print(f"Throughput during the sweeps (both cores busy): SB3 loop {sb3_rate:.0f} steps/s a job; population "
          + ", ".join(f"K={k}: {v:.0f} agent-steps/s" for k, v in sorted(summaries.population_rates(pop).items())) + ".")
    sb3_hours = sum(r[n].seconds for r in results.values() for n in PARENTS + ARMS) / 3600
    # a population unit's agents share one process and record its seconds: count each unit once
    pop_hours = sum(r[PARENTS[0]].seconds + r[ARMS[0]].seconds for r in pop.values()) / 3600
    print(f"Training time: SB3 loop {sb3_hours:.1f} core-hours, population trainer {pop_hours:.1f} core-hours "
          f"(both without evaluations).")
    # the smallest two-sided Mann-Whitney p for 5 runs against 5: every run of one side above every run of the other
    print(f"Smallest two-sided Mann-Whitney p, 5 against 5: {mannwhitneyu(range(5), range(5, 10)).pvalue:.4f}")
    return pd.DataFrame(comparison).T


def _curves_side_by_side(results: Results, pop: Results) -> None:
    grid, curves = summaries.curves_by_arm(results, ARMS)
    _, pop_curves = summaries.curves_by_arm(pop, ARMS)
    fig, axes = plt.subplots(1, len(ARMS), figsize=(16, 3.2), sharey=True)
    for ax, arm in zip(axes, ARMS):
        plot_bands(ax, grid, {"SB3 loop": curves[arm], "population": pop_curves[arm]}, "", "timesteps")
        ax.set_title(arm)
    axes[0].set_ylabel("mean training-episode reward")
    fig.tight_layout()
    plt.show()


def job_rates(results: Results) -> pd.DataFrame:
    """PPO steps per second of each job as it ran (SB3's loop, both cores busy with the sweep)."""
    rate = {name: np.mean([r[name].steps_per_second for r in results.values()]) for name in PARENTS + ARMS}
    return pd.Series({k: f"{v:.0f}" for k, v in rate.items()}, name="steps/s during the sweep").to_frame()


__all__ = ["domains_figure", "evidence", "job_rates", "renders", "trainer_agreement"]
