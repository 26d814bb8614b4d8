"""A section's standard tables and figures, for any task: the paper's or one's own.

Each RL notebook shows the same skeleton: run (or read) the sweep, the parents on their own
variants (Table IV), every start on the new domain, the retraining curves, the arms after
retraining (Table V) and the claims. These calls make it for any ``TaskConfig``, with any number
of parents; pass ``paper_section`` (a column title of the paper's tables, e.g. ``"Walker2d"``) to
set the paper's numbers beside ours.

    results = section.run(config, SCALE)
    section.parents_table(config, results)
    section.plot_curves(config, results)
    section.after_table(config, results)
"""
from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import pandas as pd

from . import cache, paper, summaries, sweep
from .protocol import TaskConfig, arms_of, parents_of
from .report import before_table as _before_table
from .report import plot_bands, reward_table

#: The paper's Table IV row of each parent, and Table V row of each arm.
PAPER_PARENT_ROWS = {"parent 1": "first", "parent 2": "second"}
PAPER_ARM_ROWS = {"new": "new", "fused": "fused", "original 1": "parent 1", "original 2": "parent 2",
                  "naive averaging": "naive averaging"}


def run(config: TaskConfig, scale: str, train_missing: bool = True, **sweep_options: Any) -> summaries.Results:
    """The sweep's finished seeds: trains what is missing first (``sweep.run_sweep``), or with
    ``train_missing=False`` only reads what is on disk; prints how many seeds it has."""
    results = sweep.run_sweep(config, scale, **sweep_options) if train_missing else sweep.load_results(config, scale)
    if not results:
        raise RuntimeError(f"{config.name} ({scale}): no finished seed to show under "
                           f"{cache.shown_path(sweep.sweep_dir(config, scale))}; "
                           "run with train_missing=True (RENAISSANCE_TRAIN_MISSING=1)")
    trainers = sorted({r.get("trainer", "sb3") for s in results.values() for r in s.values()})
    print(f"{config.name} ({scale}): {len(results)} of {len(config.seeds)} seeds complete, seeds {list(results)}; "
          f"trainer {trainers}; in {cache.shown_path(sweep.sweep_dir(config, scale))}")
    return results


def _reward_table(results: summaries.Results, names: tuple[str, ...], key: str, paper_rows: dict,
                  paper_names: dict[str, str], paper_section: str | None) -> pd.DataFrame:
    table = reward_table(summaries.eval_table(results, names, key), paper_rows.get(paper_section, {}),
                         [(n, paper_names.get(n, "—")) for n in names])
    return table if paper_section else table.drop(columns="paper")


def parents_table(config: TaskConfig, results: summaries.Results, paper_section: str | None = None) -> pd.DataFrame:
    """Table IV: each parent on its own variant, "mean ± episode std", the std across seeds, the
    seeds; the paper's column when ``paper_section`` names one of its tables' columns."""
    return _reward_table(results, parents_of(config), "eval_own", paper.PARENTS, PAPER_PARENT_ROWS, paper_section)


def before_table(config: TaskConfig, results: summaries.Results, digits: int = 1) -> pd.DataFrame:
    """Every arm's start on the new domain, before retraining."""
    return _before_table(summaries.eval_table(results, arms_of(config), "eval_before"), digits)


def after_table(config: TaskConfig, results: summaries.Results, paper_section: str | None = None) -> pd.DataFrame:
    """Table V: every arm after retraining on the new domain, as ``parents_table``."""
    return _reward_table(results, arms_of(config), "eval_after", paper.RETRAINED, PAPER_ARM_ROWS, paper_section)


def plot_curves(config: TaskConfig, results: summaries.Results, title: str | None = None,
                threshold_label: str = "threshold") -> plt.Figure:
    """The retraining curves: per arm the mean over seeds of the training-episode returns on the
    timestep grid, with a 95 % band (± 1.96 standard errors across seeds), and the task's
    threshold (when it states one) in the legend. Arms beyond the paper's are drawn dashed."""
    grid, curves = summaries.curves_by_arm(results, arms_of(config))
    fig, ax = plt.subplots(figsize=(9, 4.5))
    plot_bands(ax, grid, curves, "mean training-episode reward", "timesteps on the new domain",
               ours=tuple(config.extra_arms), threshold=config.threshold, threshold_label=threshold_label)
    ax.set_title(title or f"{config.name}: retraining on the new domain ({len(results)} seeds)")
    return fig


__all__ = ["after_table", "before_table", "parents_table", "plot_curves", "run"]
