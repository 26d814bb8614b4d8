"""The one-shot notebook's (07) tables, from ``oneshot``'s measurements.

Each function is one of 07's cells, so that the notebook holds narrative and calls:

    mnist_results = oneshot_tables.mnist_one_shots(config, SCALE)   # per seed, every variant
    rl_results, rl_bars = oneshot_tables.rl_one_shots(configs, SCALE)
    oneshot_tables.best_variants(mnist_results, rl_bars)            # one printed line per section
    oneshot_tables.sixth_arm(reacher, SCALE, TRAIN_MISSING)          # the best variant, retrained
"""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from renaissance.analysis import summaries, verdicts
from renaissance.analysis.plots import plot_bands
from renaissance.paper import mnist, oneshot
from renaissance.paper.configs import PARENTS
from renaissance.rl.taskconfig import FUSED, NAIVE, TaskConfig
from renaissance.sweeps import jobs, sweep

Bars = dict[str, dict[str, dict[str, float]]]
"""per section title, ``oneshot.bar``'s table: per variant its mean and seed counts"""
SIXTH = "one-shot: naive averaging + correction"
"""the sixth arm: the best one-shot variant as a retraining start"""
SIXTH_THRESHOLD = 15.0
"""Reacher's threshold of the speed comparison"""


def mnist_one_shots(config: mnist.MnistConfig, scale: str, data: dict[str, np.ndarray]) -> dict[int, dict[str, Any]]:
    """Every seed's one-shot measurement (``oneshot.mnist_one_shot``; cached beside the seed)."""
    return {s: oneshot.mnist_one_shot(config, scale, s, data=data) for s in config.seeds}


def mnist_table(results: Mapping[int, Mapping[str, Any]]) -> pd.DataFrame:
    """MNIST's one-shot bar as a table: per variant its test accuracy and the seeds at or above the better parent."""
    table = pd.DataFrame(oneshot.mnist_bar(results)).T.round(2)
    return table.astype({"seeds at or above the better parent": int, "of seeds": int})


def float_path_spreads(config: mnist.MnistConfig, scale: str, variants: Sequence[str],
                       data: dict[str, np.ndarray]) -> pd.DataFrame:
    """How far each variant's accuracy moves under a nudge of the float path, per seed (``oneshot.spread_table``)."""
    return oneshot.spread_table({s: oneshot.float_path_spread(config, scale, s, list(variants), data=data)
                                 for s in config.seeds})


def rl_one_shots(configs: Mapping[str, TaskConfig], scale: str) -> tuple[dict[str, dict[int, Any]], Bars]:
    """Every RL section's one-shot measurement over the seeds whose parents are finished, and its
    bar (``oneshot.bar``) where there is at least one."""
    results, bars = {}, {}
    for title, config in configs.items():
        seeds = jobs.seeds_with_parents(config, scale)
        results[title] = {s: oneshot.rl_one_shot(config, scale, s) for s in seeds}
        if seeds:
            bars[title] = oneshot.bar(results[title], tuple(oneshot.alone(p) for p in PARENTS))
    return results, bars


def rl_table(titles: Sequence[str], bars: Bars) -> pd.DataFrame:
    """Per section and variant: the mean new-domain return [seeds at or above the better parent / seeds]."""
    rows = list(next(iter(bars.values())))
    return pd.DataFrame({title: {r: f"{b[r]['mean']:.2f} [{b[r]['seeds at or above the better parent']}/{b[r]['of seeds']}]"
                                 for r in rows} if (b := bars.get(title)) else {r: "pending" for r in rows}
                         for title in titles})


def rl_spread_table(bars: Bars) -> pd.DataFrame:
    """Per section and variant: the standard deviation of the return across seeds."""
    rows = list(next(iter(bars.values())))
    return pd.DataFrame({title: {r: b[r]["std across seeds"] for r in rows} for title, b in bars.items()}).round(2)


def best_variants(mnist_results: Mapping[int, Mapping[str, Any]], bars: Bars) -> None:
    """Per section, one printed line: the best one-shot variant, the parents, the variants at or
    above the better parent in every seed, and the paper's weights-OT."""
    for title, table, score in (("MNIST", oneshot.mnist_bar(mnist_results), "test accuracy (%)"),
                                *((t, b, "mean") for t, b in bars.items())):
        v = oneshot.best_variant(table, score)
        print(f"{title}: best one-shot variant {v['best']!r} ({v['score']:.2f}); parents "
              f"{ {k: round(x, 2) for k, x in v['parents'].items()} }; at or above the better parent in every "
              f"seed: {v['worth using'] or 'none'}; the paper's weights-OT {v['paper']:.2f}.")


def sixth_arm(reacher: TaskConfig, scale: str, train_missing: bool) -> pd.DataFrame | str:
    """The sixth arm (``SIXTH``) retrained beside the fused agent and naive averaging on Reacher:
    its table (before and after retraining, seeds reaching the threshold, mean curves), the verdict
    rule's comparison with the fused agent (printed), and the curves (plotted); a line while pending."""
    config = dataclasses.replace(reacher, extra_arms=(SIXTH,))
    results = sweep.train_or_read(config, scale, train_missing, progress=False)
    if not results:
        return "pending: run with RENAISSANCE_TRAIN_MISSING=1 (5 seeds x 500k PPO steps at full scale)"
    names = (FUSED, NAIVE, SIXTH)
    after = summaries.eval_table(results, names, "eval_after")
    before = summaries.eval_table(results, names, "eval_before")
    reach = summaries.threshold_summary(summaries.threshold_table(results, SIXTH_THRESHOLD, names))
    table = pd.DataFrame({n: {"before retraining": before[n]["mean"], "after retraining": after[n]["mean"],
                              "std across seeds (after)": after[n]["seed_std"],
                              "seeds reaching 15": reach[n]["seeds reaching"],
                              "median steps to 15": reach[n]["median steps (those reaching)"],
                              "mean curve, first 100k": summaries.curve_mean(results, n, until=100_000).mean(),
                              "mean curve, all 500k": summaries.curve_mean(results, n).mean()}
                          for n in names}).T.round(2)
    # the project's verdict rule: is the sixth arm above the fused agent, paired by seed?
    for what, per_seed in (("after retraining", {n: summaries.seed_means(results, n, "eval_after") for n in names}),
                           ("mean curve, first 100k", {n: summaries.curve_mean(results, n, until=100_000) for n in names})):
        d = verdicts.compare(per_seed, SIXTH, [FUSED])
        print(f"{what}: {d.verdict}; {d.statistic}")
    grid, curves = summaries.curves_by_arm(results, names)
    fig, ax = plt.subplots(figsize=(9, 4))
    plot_bands(ax, grid, curves, "mean training-episode reward", "timesteps on the new domain", ours=(SIXTH,))
    plt.show()
    return table


__all__ = ["Bars", "SIXTH", "SIXTH_THRESHOLD", "best_variants", "float_path_spreads", "mnist_one_shots", "mnist_table",
           "rl_one_shots", "rl_spread_table", "rl_table", "sixth_arm"]
