"""A section's standard tables and figures, for any task: the paper's or one's own.

Each RL notebook shows the same skeleton: run (or read) the sweep, the parents on their own
variants (Table IV), every start on the new domain, the retraining curves, the arms after
retraining (Table V) and the claims. These calls make it for any ``TaskConfig``, with any number
of parents; pass ``paper`` (published "(mean, std)" rows by our job names) to set a paper's
numbers beside ours.

    results = section.train_or_read(config, SCALE)
    section.parents_table(config, results)
    section.plot_curves(config, results)
    section.after_table(config, results)
    section.alignment_table(config, SCALE)   # how far OT moved the parents' neurons

The paper's own protocol beside ours is the paper's wing (``renaissance.paper.published``).
"""
from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import display

from renaissance.analysis import behaviour, summaries
from renaissance.analysis.plots import plot_bands
from renaissance.analysis.plots import show_renders as _show_renders
from renaissance.analysis.report import before_table as _before_table
from renaissance.analysis.report import reward_table
from renaissance.fusion.transport import neurons_moved
from renaissance.rl.episodes import evaluate
from renaissance.rl.protocol import evaluated_on, fused_arm_maps
from renaissance.rl.results import JobResult, Results
from renaissance.rl.taskconfig import FUSED, NAIVE, TaskConfig, arms_of, parents_of
from renaissance.sweeps import cache, jobs, sweep
from renaissance.sweeps.folder import SweepFolder
from renaissance.sweeps.scale import SCALES


def train_or_read(config: TaskConfig, scale: str, train_missing: bool = True, **sweep_options: Any) -> Results:
    """The sweep's finished seeds: trains what is missing first (``sweep.run_sweep``, whose preflight
    checks the config before any folder, pool or training), or with ``train_missing=False`` only
    reads what is on disk; prints how many seeds it has."""
    if scale not in SCALES:
        raise ValueError(f"unknown scale {scale!r}: expected one of {tuple(SCALES)}")
    results = sweep.train_or_read(config, scale, train_missing, **sweep_options)
    if not results:
        raise RuntimeError(f"{config.name} ({scale}): no finished seed to show under "
                           f"{cache.shown_path(jobs.sweep_dir(config, scale))}; "
                           "run with train_missing=True (RENAISSANCE_TRAIN_MISSING=1)")
    trainers = sorted({r.trainer or "sb3" for s in results.values() for r in s.values()})
    print(f"{config.name} ({scale}): {len(results)} of {len(config.seeds)} seeds complete, seeds {list(results)}; "
          f"trainer {trainers}; in {cache.shown_path(jobs.sweep_dir(config, scale))}")
    return results


def _reward_table(results: Results, names: tuple[str, ...], key: str,
                  paper: Mapping[str, tuple[float, float]] | None) -> pd.DataFrame:
    table = reward_table(summaries.eval_table(results, names, key), paper or {},
                         [(n, n if paper and n in paper else "—") for n in names])
    return table  # no paper rows: no paper column (report.reward_table)


def _with_behaviour(table: pd.DataFrame, config: TaskConfig, scale: str | None, names: Sequence[str]) -> pd.DataFrame:
    moves = behaviour.of_jobs(config, scale, names) if scale is not None else None
    if not moves:
        return table
    return table.join(behaviour.columns(moves, behaviour.verb(config))).fillna("—")


def parents_table(config: TaskConfig, results: Results, paper: Mapping[str, tuple[float, float]] | None = None,
                  scale: str | None = None) -> pd.DataFrame:
    """Table IV: each parent on its own variant, "mean ± episode std", the std across seeds, the
    seeds; a "paper" column when ``paper`` gives published "(mean, std)" rows by our job names; with
    ``scale``, what the agents do in those episodes (``behaviour.columns`` of ``behaviour.of_jobs``:
    recorded, or replayed once and cached)."""
    table = _reward_table(results, parents_of(config), "eval_own", paper)
    return _with_behaviour(table, config, scale, parents_of(config))


def before_table(config: TaskConfig, results: Results, digits: int = 1) -> pd.DataFrame:
    """Every arm's start on the new domain, before retraining."""
    return _before_table(summaries.eval_table(results, arms_of(config), "eval_before"), digits)


def after_table(config: TaskConfig, results: Results, paper: Mapping[str, tuple[float, float]] | None = None,
                scale: str | None = None) -> pd.DataFrame:
    """Table V: every arm after retraining on the new domain, as ``parents_table``."""
    table = _reward_table(results, arms_of(config), "eval_after", paper)
    return _with_behaviour(table, config, scale, arms_of(config))


def plot_curves(config: TaskConfig, results: Results, title: str | None = None,
                threshold_label: str = "threshold") -> plt.Figure:
    """The retraining curves: per arm the mean over seeds of the training-episode returns on the
    timestep grid, with a 95 % t band across seeds (``report.plot_bands``), and the task's
    threshold (when it states one) in the legend. Arms beyond the paper's are drawn dashed."""
    grid, curves = summaries.curves_by_arm(results, arms_of(config))
    fig, ax = plt.subplots(figsize=(9, 4.5))
    plot_bands(ax, grid, curves, "mean training-episode reward", "timesteps on the new domain",
               ours=tuple(config.extra_arms), threshold=config.threshold, threshold_label=threshold_label)
    ax.set_title(title or f"{config.name}: retraining on the new domain ({len(results)} seeds)")
    return fig


def _arm_record(result: JobResult) -> dict[str, Any]:
    return {"training": (result.episodes, result.eval_after), "before": float(np.mean(result.eval_before)),
            "after": float(np.mean(result.eval_after))}


def alignment_table(config: TaskConfig, scale: str) -> pd.DataFrame:
    """How far the fused arm's OT alignment moves the neurons, for each seed whose parents are
    finished: per aligned actor layer, how many of parent 1's neurons are matched to a neuron of
    another index in parent k (the hidden layers, and the action layer when ``align_output``).
    "identity" says the alignment moves nothing at any layer: OT fusion then averages the very
    pairs naive averaging does. Once both arms are finished: the fused minus the naive arm's mean
    evaluation return before and after retraining, and "trains as naive averaging", whether their
    training episodes and evaluations after retraining are equal, one by one."""
    rows, run = [], SweepFolder(config, scale)
    for seed in config.seeds:
        if not run.done(seed, parents_of(config)):
            continue
        maps = fused_arm_maps(config, [run.artifact(seed, p) for p in parents_of(config)])
        pair = (FUSED, NAIVE)
        fused, naive = (_arm_record(run.result(seed, a)) for a in pair) if run.done(seed, pair) else ({}, {})
        compared = {"fused - naive, before": fused["before"] - naive["before"],
                    "fused - naive, after": fused["after"] - naive["after"],
                    "trains as naive averaging": fused["training"] == naive["training"]} if fused else {}
        for parent, per_layer in zip(parents_of(config)[1:], maps):
            moved = neurons_moved(per_layer)
            names = [f"hidden {i + 1} (of {t.shape[0]})" for i, t in enumerate(per_layer)]
            if config.align_output:
                names[-1] = f"actions (of {per_layer[-1].shape[0]})"
            rows.append({"seed": seed, "parent": parent, **dict(zip(names, moved)), "identity": not any(moved),
                         **compared})
    table = pd.DataFrame(rows)
    if table.empty:
        return table
    table = table.set_index(["seed", "parent"])
    return table if len(parents_of(config)) > 2 else table.droplevel("parent")


def alignment_summary(configs: Mapping[str, TaskConfig], scale: str) -> pd.DataFrame:
    """``alignment_table`` across sections or protocols, a row each (``configs``: label -> config):
    the neurons moved per layer (mean over seeds), and the seeds where the alignment is the identity."""
    rows = {}
    for label, config in configs.items():
        table = alignment_table(config, scale)
        if table.empty:
            continue
        layers = [c for c in table.columns if c.startswith(("hidden", "actions"))]
        rows[label] = {"seeds": len(table), "neurons moved, mean per layer": " / ".join(
                           f"{table[c].mean():.1f} {c.split(' (')[0]}" for c in layers),
                       "layer widths": " / ".join(c.split("(of ")[1].rstrip(")") for c in layers),
                       "identity at every layer": f"{int(table['identity'].sum())} of {len(table)} seeds"}
    return pd.DataFrame.from_dict(rows, orient="index")


def evaluate_under(config: TaskConfig, scale: str, env_kwargs: Mapping[str, Any],
                   names: Sequence[str] | None = None) -> pd.DataFrame:
    """The finished jobs ``names`` (default: the parents) evaluated again with ``env_kwargs`` set
    over their evaluation env's keywords, on the very episodes the sweep evaluated (a parent on its
    own variant, an arm on the new domain after retraining): per seed and job, the mean return the
    sweep recorded and the mean under ``env_kwargs``. With HalfCheetah's ``{"episode_end":
    "pybulletgym"}``, say, it tells how much of a gap between two sweeps is the evaluation's episode
    end, and how much the trained policies. With ``{}`` it replays the recorded episodes exactly.
    Cached beside each seed's jobs, one file per ``env_kwargs``."""
    names = jobs.job_names(config, parents_of(config) if names is None else names)
    label = ",".join(f"{k}={v}" for k, v in sorted(env_kwargs.items()))
    under = f"under {label}" if label else "replayed"
    run = SweepFolder(config, scale)

    def replay(seed: int, name: str) -> list[float]:
        variant, first, key = evaluated_on(config, seed, name)
        model, stats = run.model(seed, name)
        return evaluate(model, config.env_id, {**variant, **env_kwargs}, len(run.result(seed, name).returns(key)), first, stats)

    rows = []
    filename = f"evaluate_under_{re.sub(r'[^A-Za-z0-9_.=-]+', '_', label) or 'nothing'}.json"
    for seed in config.seeds:
        if not run.done(seed, names):
            continue
        stored = run.derived_per_job(seed, filename, names, lambda n: replay(seed, n))
        for name in names:
            key = evaluated_on(config, seed, name)[2]
            rows.append({"seed": seed, "job": name, "recorded": float(np.mean(run.result(seed, name).returns(key))),
                         under: float(np.mean(stored[name]))})
    return pd.DataFrame(rows).set_index(["seed", "job"]) if rows else pd.DataFrame()


def steps_table(config: TaskConfig, results: Results, threshold: float) -> pd.DataFrame:
    """Per arm and seed, the first grid timestep at which its training curve reaches ``threshold``
    (None: not within the budget)."""
    reach = summaries.threshold_table(results, threshold, arms_of(config))
    return pd.DataFrame(reach, index=[f"seed {s}" for s in results], dtype=object).T


def extremes_table(config: TaskConfig, results: Results) -> pd.DataFrame:
    """Each arm's minimum, maximum and mean evaluation return after retraining, means over seeds."""
    return pd.DataFrame(summaries.episode_extremes(results, arms_of(config), "eval_after")).T.round(1)


def show_renders(config: TaskConfig, scale: str, results: Results, by_gait: bool = False, **options: Any) -> None:
    """The fused agent's representative episodes after retraining (``plots.show_renders``);
    ``by_gait``: one that moves and one that does not, where its episodes do both."""
    moves = behaviour.of_jobs(config, scale, [FUSED]) if by_gait else None
    _show_renders(config, scale, results, moves=moves, verb=behaviour.verb(config), **options)


def show_alignment(configs: Mapping[str, TaskConfig], scale: str) -> None:
    """``alignment_table`` of each config, under its label ({"ours": ..., "as published": ...})."""
    for name, c in configs.items():
        print(name)
        display(alignment_table(c, scale).round(2))


__all__ = ["after_table", "alignment_summary", "alignment_table", "before_table", "evaluate_under", "extremes_table",
           "parents_table", "plot_curves", "show_alignment", "show_renders", "steps_table", "train_or_read"]
