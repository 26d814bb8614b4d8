"""The notebooks' tables: mean +- spread, a claims table that prints whole, rewards beside the paper's,
architecture, coefficients, configs and throughput. The figures live in ``plots``."""
from __future__ import annotations

import dataclasses
import html
import json
import re
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from renaissance.fusion.policies import actor_layers, critic_layers
from renaissance.rl.episodes import make_env
from renaissance.rl.taskconfig import arms_of, kw, parents_of
from renaissance.rl.training import new_ppo
from renaissance.sweeps.cache import results_dir


def mean_std(values: Sequence[float], scale: float = 1.0, digits: int = 2) -> str:
    """``"m ± s"`` over seeds (sample std, ddof=1; just ``m`` for one value)."""
    v = np.asarray(values, dtype=float) * scale
    if len(v) == 1:
        return f"{v[0]:.{digits}f}"
    return f"{v.mean():.{digits}f} ± {v.std(ddof=1):.{digits}f}"


def _cell_text(v) -> str:
    if v is None or (isinstance(v, float) and v != v):
        return "—"
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v).replace("\n", " ")


class FullTable:
    """A ``pandas.DataFrame`` shown whole: no cell cut at pandas' 50 characters, in HTML (JupyterLab,
    nbconvert) and in plain text (a terminal, a text output) alike. ``.frame`` is the frame."""

    def __init__(self, frame: pd.DataFrame, caption: str = ""):
        self.frame = frame
        self.caption = caption
        """Markdown shown above the table (a claims table's legend)"""

    def _repr_html_(self) -> str:
        head = ""
        if self.caption:

            items = "".join(f"<li>{html.escape(line.lstrip('- ')).replace('**', '')}</li>"
                            for line in self.caption.splitlines() if line.strip())
            head = f"<ul>{items}</ul>"
        return head + self.frame.to_html(index=False, na_rep="—")

    def __repr__(self) -> str:
        """A compact pipe table, every cell whole (never cut), the caption above it: the header once,
        then a line per row, so that long cells read whole without a padded grid."""
        if not len(self.frame):
            return "(no rows)"
        blocks = [self.caption.replace("**", "")] if self.caption else []
        cells = lambda values: "| " + " | ".join(_cell_text(v) for v in values) + " |"  # noqa: E731
        lines = [cells(self.frame.columns), "| " + " | ".join("---" for _ in self.frame.columns) + " |"]
        lines += [cells(row) for row in self.frame.itertuples(index=False)]
        blocks.append("\n".join(lines))
        return "\n\n".join(blocks)

    def __len__(self) -> int:
        return len(self.frame)


def reward_table(table: Mapping[str, Mapping[str, float]], paper_rows: Mapping[str, tuple[float, float]],
                 names: Sequence[tuple[str, str]],
                 published: Mapping[str, Mapping[str, float]] | None = None) -> pd.DataFrame:
    """Paper's "mean ± std" beside ours, for rows ``names`` = (our job name, paper's row name); a task
    with no paper (empty ``paper_rows``) has no paper column.

    ``table`` is ``summaries.eval_table``'s output (mean, episode_std, seed_std, n_seeds);
    ``published``, the same for the paper's own protocol (``renaissance.paper.configs.as_published``), adds its columns.
    """
    def cells(t: Mapping[str, float] | None, label: str) -> dict[str, object]:
        if t is None:
            return {f"{label} (mean ± episode std)": "—", f"{label}: std across seeds": "—", f"{label}: seeds": 0}
        spread = "— (one seed)" if t["n_seeds"] < 2 else f"{t['seed_std']:.2f}"
        return {f"{label} (mean ± episode std)": f"{t['mean']:.2f} ± {t['episode_std']:.2f}",
                f"{label}: std across seeds": spread, f"{label}: seeds": t["n_seeds"]}

    rows = {}
    for name, paper_name in names:
        p = paper_rows.get(paper_name)
        paper = {"paper": "—" if p is None else f"{p[0]:.2f} ± {p[1]:.2f}"} if paper_rows else {}  # no paper: no column
        rows[name] = {**paper, **cells(table[name], "ours")}
        if published is not None:
            rows[name] |= cells(published.get(name), "as published")
    return pd.DataFrame(rows).T


def architecture_table(config, paper_widths: Sequence[int] | None = None) -> pd.DataFrame:
    """Our actor's and critic's widths (input, hidden..., output), beside a paper's (``paper_widths``,
    e.g. Table I's column: ``renaissance.paper.numbers.ARCHITECTURE``) when it has as many layers."""

    model = new_ppo(config.ppo, make_env(config.env_id, kw(config.new_kwargs)), seed=0)
    widths = lambda layers: [layers[0][0].shape[1]] + [w.shape[0] for w, _ in layers]  # noqa: E731
    actor, critic = widths(actor_layers(model)), widths(critic_layers(model))
    index = ["input", *(f"hidden {k}" for k in range(1, len(actor) - 1)), "output"]
    table = {"ours, actor": actor}
    if paper_widths is not None and len(paper_widths) == len(actor):
        table = {"paper (Table I)": list(paper_widths), **table}
    critic = critic + [None] * (len(actor) - len(critic))  # the critic's output is one value
    return pd.DataFrame({**table, "ours, critic": critic[:len(actor)]}, index=index)


def coefficients_table(config) -> pd.DataFrame:
    """The power coefficient in force on each joint of each domain, read from the simulator after a
    reset (the locomotion envs of ``renaissance.envs``); for an env without power coefficients,
    each domain's keyword arguments as they reach the env."""

    table = {}
    for title, kwargs in config.domains().items():
        env = make_env(config.env_id, kwargs)
        env.reset(seed=0)
        if not hasattr(env.unwrapped, "power_coefficients"):
            env.close()
            return pd.DataFrame({t: {k: repr(v) for k, v in kw.items()} for t, kw in config.domains().items()})
        table[title] = env.unwrapped.power_coefficients()
        env.close()
    return pd.DataFrame(table).round(2)  # 140 x 4/3 = 186.67


def before_table(before: Mapping[str, Mapping[str, float]], digits: int = 1) -> pd.DataFrame:
    """``summaries.eval_table`` of the arms' starts as "mean ± episode std" and the std across seeds."""
    return pd.DataFrame({arm: {"new-domain reward before retraining": f"{v['mean']:.{digits}f} ± {v['episode_std']:.{digits}f}",
                               "std across seeds": f"{v['seed_std']:.{digits}f}"} for arm, v in before.items()}).T


def throughput_tables(results, config) -> tuple[pd.DataFrame, pd.DataFrame | None]:
    """Steps/s of each job as it ran (and of its population), and the committed ``bench.json`` of
    the task against the simulator (None when there is none)."""


    jobs = pd.DataFrame({name: {"steps/s of this job": np.mean([r[name].steps_per_second for r in results.values()]),
                                "agent-steps/s of its population": np.mean(
                                    [np.nan if r[name].population_steps_per_second is None else r[name].population_steps_per_second
                                     for r in results.values()])}
                         for name in parents_of(config) + arms_of(config)}).T.round(0)
    path = results_dir() / config.name / "bench.json"
    if not path.exists():
        return jobs, None
    b = json.loads(path.read_text())
    def order(k: str) -> tuple:
        m = re.match(r"population_k(\d+)(_stock_env)?$", k)
        return (k != "sb3_defaults", k != "project", bool(m and m.group(2)), int(m.group(1)) if m else 0)

    rows = {**({"physics alone": b["physics_steps_per_second"]} if "physics_steps_per_second" in b else {}),
            "simulator, random actions": b["simulator_steps_per_second"],
            **({"simulator, stock calls": b["simulator_stock_steps_per_second"]}
               if "simulator_stock_steps_per_second" in b else {}),
            "simulator + a policy forward per step": b["simulator_in_loop_steps_per_second"],
            **{f"PPO: {k}": b["ppo_steps_per_second"][k] for k in sorted(b["ppo_steps_per_second"], key=order)}}
    sim, sb3 = b["simulator_steps_per_second"], b["ppo_steps_per_second"]["sb3_defaults"]
    bench = pd.DataFrame({"steps/s": rows, "x SB3 defaults": {k: v / sb3 for k, v in rows.items()},
                          "x simulator": {k: v / sim for k, v in rows.items()}}).round(2)
    return jobs, bench


def config_table(config) -> pd.DataFrame:
    """A task config as a short table (one row per field; the variants' keyword arguments as
    ``name=value`` lists, floats to 4 significant digits, PPO's fields flattened), for a notebook's
    opening instead of the dataclass's one-line repr."""

    def is_pairs(value) -> bool:
        return isinstance(value, tuple) and bool(value) and all(
            isinstance(p, tuple) and len(p) == 2 and isinstance(p[0], str) for p in value)

    def text(value, top: bool = False) -> str:
        if isinstance(value, float):
            return f"{value:.4g}"
        if is_pairs(value):
            inner = ", ".join(f"{k}={text(v)}" for k, v in value)
            return inner if top else "{" + inner + "}"
        if isinstance(value, tuple):
            return "(" + ", ".join(text(v) for v in value) + ")"
        return str(value)

    rows = {}
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        if dataclasses.is_dataclass(value):
            rows |= {f"{f.name}.{g.name}": text(getattr(value, g.name)) for g in dataclasses.fields(value)}
        elif f.name == "parent_kwargs":
            rows |= {f"parent {i + 1}": text(p, top=True) for i, p in enumerate(value)}
        else:
            rows[f.name] = text(value, top=True)
    return pd.DataFrame({"value": rows})


def show_throughput(results, config) -> None:
    """``throughput_tables``, shown: each job's steps/s, then the task's bench beside it where committed."""
    from IPython.display import display

    job_rates, bench = throughput_tables(results, config)
    display(job_rates)
    if bench is not None:
        display(bench)
