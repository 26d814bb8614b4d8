"""The paper's own protocol beside ours, for its four RL sections: the as-published sweep, Tables IV
and V as paper | ours | as published, and a reading of the two (every number computed here).

The paper's rows are keyed by our job names here (``parents_rows``, ``arms_rows``), so the generic
tables (``renaissance.analysis.section``) take them as they are."""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import pandas as pd
from IPython.display import display

from renaissance.analysis import summaries
from renaissance.analysis.report import reward_table
from renaissance.paper import configs, numbers
from renaissance.paper.configs import ARMS, PARENTS
from renaissance.rl.results import Results
from renaissance.rl.taskconfig import FUSED, TaskConfig, parents_of
from renaissance.sweeps import jobs, sweep


def parents_rows(title: str) -> dict[str, tuple[float, float]]:
    """Table IV's "(mean, std)" of section ``title`` (e.g. "Walker2d") by our parents' job names."""
    return {job: numbers.PARENTS[title][row] for job, row in numbers.PARENT_ROWS.items()}


def arms_rows(title: str) -> dict[str, tuple[float, float]]:
    """Table V's "(mean, std)" of section ``title`` by our arms' job names."""
    return {job: numbers.RETRAINED[title][row] for job, row in numbers.ARM_ROWS.items()}


def train_or_read(name: str, scale: str, train_missing: bool = True, only: Sequence[str] | None = None
                  ) -> tuple[TaskConfig, Results, Results]:
    """The paper's own protocol for section ``name`` (``configs.section_config(name, scale,
    protocol="published", only=only)``; ``only`` takes just those of the paper's differences):
    its config, its finished seeds (trained first when ``train_missing``), and the seeds whose
    parents are finished, so that Table IV fills in before the arms do. Prints how many of each."""
    config = configs.section_config(name, scale, protocol="published", only=only)
    results = sweep.train_or_read(config, scale, train_missing)
    parents = jobs.load_results(config, scale, parents_of(config))
    label = "as published" + (f" ({', '.join(only)} alone)" if only else "")
    print(f"{label}: {len(results)} of {len(config.seeds)} seeds complete; "
          f"parents finished in {len(parents)} of {len(config.seeds)}")
    return config, results, parents


def show_tables(title: str, ours: Results, published: Results, parents: Results) -> None:
    """``protocol_tables``, each under its caption: Tables IV and V as paper | ours | as published."""
    for caption, table in protocol_tables(title, ours, published, parents).items():
        print(caption)
        display(table)


def parents_by_run(section: str | None, runs: Mapping[str, Results]) -> pd.DataFrame:
    """Table IV for several sweeps of one task, one column per run (``{label: results}``, e.g. ours,
    one difference alone, as published): each parent's "mean ± episode std (seeds)" on its own
    variant, "—" for a run with no finished parents; the paper's column first when ``section``
    names one of its tables' columns (e.g. "HalfCheetah")."""
    rows = {}
    for job, paper_row in numbers.PARENT_ROWS.items():
        p = numbers.PARENTS.get(section, {}).get(paper_row)
        rows[job] = {"paper": "—" if p is None else f"{p[0]:.2f} ± {p[1]:.2f}"} if section else {}
        for label, results in runs.items():
            t = summaries.eval_table(results, (job,), "eval_own")[job] if results else None
            rows[job][label] = "—" if t is None else f"{t['mean']:.2f} ± {t['episode_std']:.2f} ({t['n_seeds']})"
    return pd.DataFrame(rows).T


def protocol_tables(section: str, ours: Results, published: Results,
                    published_parents: Results | None = None) -> dict[str, pd.DataFrame]:
    """Tables IV and V of RL section ``section`` (the paper's title, e.g. "Walker2d") as paper | ours |
    as published: ``ours`` and ``published`` are the two sweeps' results (``published`` may be
    empty: its columns then say so). ``published_parents`` (``train_or_read``'s third result)
    fills Table IV before the arms finish; by default Table IV has ``published``'s seeds."""
    def table(results, jobs, key):
        return summaries.eval_table(results, jobs, key) if results else {}

    parents = published if published_parents is None else published_parents
    return {
        "Table IV (parents, own variant)": reward_table(
            table(ours, PARENTS, "eval_own"), numbers.PARENTS[section], list(numbers.PARENT_ROWS.items()),
            published=table(parents, PARENTS, "eval_own")),
        "Table V (after retraining)": reward_table(
            table(ours, ARMS, "eval_after"), numbers.RETRAINED[section], list(numbers.ARM_ROWS.items()),
            published=table(published, ARMS, "eval_after")),
    }


def protocol_reading(section: str, ours: Results, published: Results,
                     published_parents: Results | None = None, digits: int = 2) -> str:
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
                f"{f(numbers.PARENTS[section]['first'][0])} and {f(numbers.PARENTS[section]['second'][0])}).")
    if not published:
        return f"{pending} Its parents are finished:\n\n{table_iv}"
    after = {k: summaries.eval_table(r, ARMS, "eval_after") for k, r in (("ours", ours), ("published", published))}
    best = {k: max(ARMS, key=lambda a: t[a]["mean"]) for k, t in after.items()}
    paper_fused = numbers.RETRAINED[section][FUSED][0]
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


__all__ = ["arms_rows", "parents_by_run", "parents_rows", "protocol_reading",
           "protocol_tables", "show_tables", "train_or_read"]
