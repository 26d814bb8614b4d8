"""What notebooks 02-05 print about their section beyond the generic tables: the numbers the
verdicts rest on (``evidence``) and where each start stands (``starts_reading``).

The notebooks call the same public functions as the template (00): ``section.*`` for the tables
and curves, ``Section.score`` and ``claim.*`` for the claims, ``published.*`` for the paper's own
protocol. These two are the section-specific sentences they share.
"""
from __future__ import annotations

from renaissance.analysis import summaries
from renaissance.paper import sections
from renaissance.rl.results import Results
from renaissance.rl.taskconfig import TaskConfig, arms_of, parents_of


def evidence(record: sections.Section, config: TaskConfig, results: Results, scale: str, digits: int = 0) -> str:
    """The numbers the verdicts rest on: scale, seeds, trainer, the parents beside the paper's,
    every arm's start on the new domain."""
    own = summaries.eval_table(results, parents_of(config), "eval_own")
    before = summaries.eval_table(results, arms_of(config), "eval_before")
    trainers = sorted({r.trainer or "sb3" for s in results.values() for r in s.values()})
    paper = record.paper_parents
    return (f"Scale: {scale}, {len(results)} seeds, trainer {trainers}.\n"
            f"Parents (Table IV): ours " + " / ".join(f"{own[p]['mean']:.{digits}f}" for p in own)
            + " vs the paper's " + " / ".join(f"{paper[p][0]}" for p in own if p in paper)
            + "; before retraining: " + ", ".join(f"{a} {v['mean']:.{digits}f}" for a, v in before.items()) + ".")


def starts_reading(record: sections.Section, config: TaskConfig, results: Results, digits: int = 0) -> str:
    """The parents beside the paper's, and where each start stands on the new domain (Markdown, computed)."""
    own = summaries.eval_table(results, parents_of(config), "eval_own")
    new = summaries.eval_table(results, parents_of(config), "eval_new")
    before = summaries.eval_table(results, arms_of(config), "eval_before")
    paper, f = record.paper_parents, lambda x: f"{x:.{digits}f}"  # noqa: E731
    return (f"- *Parents (Table IV)*: ours {' and '.join(f(own[p]['mean']) for p in own)} against the paper's "
            f"{' and '.join(str(paper[p][0]) for p in own if p in paper)}, with the {config.trainer} trainer and "
            f"SB3's default PPO.\n"
            f"- *Before retraining*: the OT-fused start scores {f(before['fused']['mean'])} on average on the new domain, "
            f"naive averaging {f(before['naive averaging']['mean'])} and a fresh network {f(before['new']['mean'])}; the "
            f"parents' own starts there are {' and '.join(f(new[p]['mean']) for p in new)}. Whether a better start made "
            "a better end is claims (2) and (3) above.")


__all__ = ["evidence", "starts_reading"]
