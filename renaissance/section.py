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
    section.alignment_table(config, SCALE)   # how far OT moved the parents' neurons

and, for the paper's sections, its own protocol beside ours (``run_published``,
``protocol_tables``, ``protocol_reading``).
"""
from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from .scale import SCALES
from . import behaviour, cache, paper, summaries, sweep, tasks
from .fusion import neurons_moved
from .episodes import evaluate
from .protocol import ARMS, PARENTS, TaskConfig, arms_of, evaluated_on, fused_arm_maps, parents_of
from .report import before_table as _before_table
from .plots import plot_bands
from .report import reward_table

#: The paper's Table IV row of each parent, and Table V row of each arm.
PAPER_PARENT_ROWS = {"parent 1": "first", "parent 2": "second"}
PAPER_ARM_ROWS = {"new": "new", "fused": "fused", "original 1": "parent 1", "original 2": "parent 2",
                  "naive averaging": "naive averaging"}


def run(config: TaskConfig, scale: str, train_missing: bool = True, **sweep_options: Any) -> summaries.Results:
    """The sweep's finished seeds: trains what is missing first (``sweep.run_sweep``), or with
    ``train_missing=False`` only reads what is on disk; prints how many seeds it has."""
    sweep.check_before_compute(config, scale, SCALES)  # before any folder, pool or training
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


def _with_behaviour(table: pd.DataFrame, config: TaskConfig, scale: str | None, names: Sequence[str]) -> pd.DataFrame:
    moves = behaviour.of_jobs(config, scale, names) if scale is not None else None
    if not moves:
        return table
    return table.join(behaviour.columns(moves, behaviour.VERBS.get(config.name, "walk"))).fillna("—")


def parents_table(config: TaskConfig, results: summaries.Results, paper_section: str | None = None,
                  scale: str | None = None) -> pd.DataFrame:
    """Table IV: each parent on its own variant, "mean ± episode std", the std across seeds, the
    seeds; the paper's column when ``paper_section`` names one of its tables' columns; with
    ``scale``, what the agents do in those episodes (``behaviour.columns`` of ``behaviour.of_jobs``:
    recorded, or replayed once and cached)."""
    table = _reward_table(results, parents_of(config), "eval_own", paper.PARENTS, PAPER_PARENT_ROWS, paper_section)
    return _with_behaviour(table, config, scale, parents_of(config))


def before_table(config: TaskConfig, results: summaries.Results, digits: int = 1) -> pd.DataFrame:
    """Every arm's start on the new domain, before retraining."""
    return _before_table(summaries.eval_table(results, arms_of(config), "eval_before"), digits)


def after_table(config: TaskConfig, results: summaries.Results, paper_section: str | None = None,
                scale: str | None = None) -> pd.DataFrame:
    """Table V: every arm after retraining on the new domain, as ``parents_table``."""
    table = _reward_table(results, arms_of(config), "eval_after", paper.RETRAINED, PAPER_ARM_ROWS, paper_section)
    return _with_behaviour(table, config, scale, arms_of(config))


def plot_curves(config: TaskConfig, results: summaries.Results, title: str | None = None,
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


def _arm_record(job: sweep.Job) -> dict[str, Any]:
    result = cache.read_json(job.dir / "result.json")
    return {"training": (result["episodes"], result["eval_after"]), "before": float(np.mean(result["eval_before"])),
            "after": float(np.mean(result["eval_after"]))}


def alignment_table(config: TaskConfig, scale: str) -> pd.DataFrame:
    """How far the fused arm's OT alignment moves the neurons, for each seed whose parents are
    finished: per aligned actor layer, how many of parent 1's neurons are matched to a neuron of
    another index in parent k (the hidden layers, and the action layer when ``align_output``).
    "identity" says the alignment moves nothing at any layer: OT fusion then averages the very
    pairs naive averaging does. Once both arms are finished: the fused minus the naive arm's mean
    evaluation return before and after retraining, and "trains as naive averaging", whether their
    training episodes and evaluations after retraining are equal, one by one."""
    rows = []
    for seed in config.seeds:
        parents = [sweep.Job(config, scale, seed, p) for p in parents_of(config)]
        if not all(j.done for j in parents):
            continue
        maps = fused_arm_maps(config, [sweep.read_artifact(j) for j in parents])
        arms = [sweep.Job(config, scale, seed, a) for a in ("fused", "naive averaging")]
        fused, naive = (_arm_record(j) for j in arms) if all(j.done for j in arms) else ({}, {})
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
    names = sweep.job_names(config, parents_of(config) if names is None else names)
    label = ",".join(f"{k}={v}" for k, v in sorted(env_kwargs.items()))
    under = f"under {label}" if label else "replayed"
    rows = []
    for seed in config.seeds:
        jobs = [sweep.Job(config, scale, seed, n) for n in names]
        if not all(j.done for j in jobs):
            continue
        path = jobs[0].dir.parent / f"evaluate_under_{re.sub(r'[^A-Za-z0-9_.=-]+', '_', label) or 'nothing'}.json"
        stored = cache.read_json(path) if path.exists() else {}
        for job in jobs:
            recorded = cache.read_json(job.dir / "result.json")
            variant, first, key = evaluated_on(config, seed, job.name)
            if job.name not in stored:
                model, stats = sweep.load_job_model(config, scale, seed, job.name)
                stored[job.name] = evaluate(model, config.env_id, {**variant, **env_kwargs}, len(recorded[key]), first,
                                            stats)
                cache.atomic_write_json(path, stored)
            rows.append({"seed": seed, "job": job.name, "recorded": float(np.mean(recorded[key])),
                         under: float(np.mean(stored[job.name]))})
    return pd.DataFrame(rows).set_index(["seed", "job"]) if rows else pd.DataFrame()


def run_published(name: str, scale: str, train_missing: bool = True, only: Sequence[str] | None = None
                  ) -> tuple[TaskConfig, summaries.Results, summaries.Results]:
    """The paper's own protocol for section ``name`` (``tasks.task_config(name, scale,
    protocol="published", only=only)``; ``only`` takes just those of the paper's differences):
    its config, its finished seeds (trained first when ``train_missing``), and the seeds whose
    parents are finished, so that Table IV fills in before the arms do. Prints how many of each."""
    config = tasks.task_config(name, scale, protocol="published", only=only)
    results = sweep.run_sweep(config, scale) if train_missing else sweep.load_results(config, scale)
    parents = sweep.load_results(config, scale, parents_of(config))
    label = "as published" + (f" ({', '.join(only)} alone)" if only else "")
    print(f"{label}: {len(results)} of {len(config.seeds)} seeds complete; "
          f"parents finished in {len(parents)} of {len(config.seeds)}")
    return config, results, parents


def parents_by_run(section: str | None, runs: Mapping[str, summaries.Results]) -> pd.DataFrame:
    """Table IV for several sweeps of one task, one column per run (``{label: results}``, e.g. ours,
    one difference alone, as published): each parent's "mean ± episode std (seeds)" on its own
    variant, "—" for a run with no finished parents; the paper's column first when ``section``
    names one of its tables' columns (e.g. "HalfCheetah")."""
    rows = {}
    for job, paper_row in PAPER_PARENT_ROWS.items():
        p = paper.PARENTS.get(section, {}).get(paper_row)
        rows[job] = {"paper": "—" if p is None else f"{p[0]:.2f} ± {p[1]:.2f}"} if section else {}
        for label, results in runs.items():
            t = summaries.eval_table(results, (job,), "eval_own")[job] if results else None
            rows[job][label] = "—" if t is None else f"{t['mean']:.2f} ± {t['episode_std']:.2f} ({t['n_seeds']})"
    return pd.DataFrame(rows).T


def protocol_tables(section: str, ours: summaries.Results, published: summaries.Results,
                    published_parents: summaries.Results | None = None) -> dict[str, pd.DataFrame]:
    """Tables IV and V of RL section ``section`` (the paper's title, e.g. "Walker2d") as paper | ours |
    as published: ``ours`` and ``published`` are the two sweeps' results (``published`` may be
    empty: its columns then say so). ``published_parents`` (``run_published``'s third result)
    fills Table IV before the arms finish; by default Table IV has ``published``'s seeds."""
    def table(results, jobs, key):
        return summaries.eval_table(results, jobs, key) if results else {}

    parents = published if published_parents is None else published_parents
    return {
        "Table IV (parents, own variant)": reward_table(
            table(ours, PARENTS, "eval_own"), paper.PARENTS[section], list(PAPER_PARENT_ROWS.items()),
            published=table(parents, PARENTS, "eval_own")),
        "Table V (after retraining)": reward_table(
            table(ours, ARMS, "eval_after"), paper.RETRAINED[section], list(PAPER_ARM_ROWS.items()),
            published=table(published, ARMS, "eval_after")),
    }


def protocol_reading(section: str, ours: summaries.Results, published: summaries.Results,
                     published_parents: summaries.Results | None = None, digits: int = 2) -> str:
    """A reading of the two protocols' Tables IV and V, every number computed here (Markdown):
    the parents under both, each arm's mean after retraining under both, which arm ends highest
    under each. Arguments as ``protocol_tables``; with no finished seed, the parents alone."""
    f = lambda x: f"{x:.{digits}f}"  # noqa: E731
    parents = published if published_parents is None else published_parents
    pending = "The as-published sweep has no finished seed yet."
    if not parents:
        return pending
    own = {k: summaries.eval_table(r, PARENTS, "eval_own") for k, r in (("ours", ours), ("published", parents))}
    table_iv = (f"- *Table IV*: the parents score {f(own['published']['parent 1']['mean'])} and "
                f"{f(own['published']['parent 2']['mean'])} under the paper's protocol ({len(parents)} seeds), against "
                f"{f(own['ours']['parent 1']['mean'])} and {f(own['ours']['parent 2']['mean'])} under ours (the paper: "
                f"{f(paper.PARENTS[section]['first'][0])} and {f(paper.PARENTS[section]['second'][0])}).")
    if not published:
        return f"{pending} Its parents are finished:\n\n{table_iv}"
    after = {k: summaries.eval_table(r, ARMS, "eval_after") for k, r in (("ours", ours), ("published", published))}
    best = {k: max(ARMS, key=lambda a: t[a]["mean"]) for k, t in after.items()}
    paper_fused = paper.RETRAINED[section]["fused"][0]
    return "\n".join([
        f"- *Seeds*: ours {len(ours)}, as published {len(published)}.",
        table_iv,
        "- *Table V*, as published against ours: " + "; ".join(
            f"{a} {f(after['published'][a]['mean'])} ({f(after['ours'][a]['mean'])})" for a in ARMS) + ".",
        f"- The highest mean over seeds is **{best['published']}**'s under the paper's protocol and "
        f"**{best['ours']}**'s under ours (a description: whether an arm is decidedly ahead is the claims table's "
        f"verdict); the paper's highest is the fused agent ({f(paper_fused)}), which here ends at "
        f"{f(after['published']['fused']['mean'])} and {f(after['ours']['fused']['mean'])}.",
    ])


__all__ = ["after_table", "alignment_summary", "alignment_table", "before_table", "parents_table", "plot_curves",
           "evaluate_under", "protocol_reading", "protocol_tables", "run", "run_published"]
