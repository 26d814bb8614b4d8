"""A claim and the evidence it rests on: the ``Claim`` row, the kinds of claim any task can be held
to (OT against naive averaging, consistency, the compute claim: ``for_task``), and their tables.

``renaissance.claims`` builds the paper's own claims from these (and re-exports the tables);
every claim is scored by the one rule of ``renaissance.verdicts``.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from . import summaries, verdicts
from .protocol import ARMS, TaskConfig, arms_of
from .verdicts import CONTRADICTED, INCONCLUSIVE, PARTLY, REPRODUCED, Decision

VERDICTS = (REPRODUCED, PARTLY, INCONCLUSIVE, CONTRADICTED)
RETRAINED_FROM_SCRATCH_OR_PARENTS = ("new", "original 1", "original 2")
"""the abstract's "either retraining the parent policies or training a new policy from scratch\""""
STAYS = 0.9
""""consistent": once past the threshold, the curve is at or above it at this share of the later
points (one dip in ten evaluation windows is noise in a training curve, not inconsistency)"""


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and our verdict on it: one ``Decision`` per part of the claim."""

    section: str
    claim: str
    paper: str
    parts: tuple[Decision, ...]
    labels: tuple[str, ...] = ()
    """names of the parts (``min``, ``max`` ...) when there are several"""

    @property
    def verdict(self) -> str:
        return verdicts.combine(self.parts)

    @property
    def seeds(self) -> int:
        return max(p.seeds for p in self.parts)

    def _joined(self, attr: str) -> str:
        texts = [getattr(p, attr) for p in self.parts]
        if len(texts) == 1:
            return texts[0]
        return " | ".join(f"{label} ({p.verdict}): {t}" if attr == "statistic" else f"{label}: {t}"
                          for label, p, t in zip(self.labels, self.parts, texts))

    @property
    def ours(self) -> str:
        """our statistic and its interval, per part"""
        return self._joined("statistic")

    @property
    def per_seed(self) -> str:
        return self._joined("per_seed")

    def seeds_needed(self) -> int | None:
        """Seeds that would decide each inconclusive part at its observed effect
        (``verdicts.seeds_needed``); None when some part needs more than ``verdicts.MAX_SEEDS``."""
        needs = [verdicts.seeds_needed(p) for p in self.parts if p.verdict == INCONCLUSIVE]
        if not needs:
            return self.seeds
        return None if any(n is None for n in needs) else max(needs)

    def seeds_needed_text(self) -> str:
        """``seeds_needed`` as a table shows it: "—" for a decided claim."""
        if not any(p.verdict == INCONCLUSIVE for p in self.parts):
            return "—"
        n = self.seeds_needed()
        return f"more than {verdicts.MAX_SEEDS}" if n is None else str(n)

    def row(self) -> dict[str, Any]:
        return {"section": self.section, "claim": self.claim, "paper": self.paper, "verdict": self.verdict,
                "ours": self.ours, "per seed": self.per_seed, "seeds": self.seeds,
                "seeds needed": self.seeds_needed_text()}


def make(section: str, text: str, paper_says: str, *parts: Decision, labels: Sequence[str] = ()) -> Claim:
    if len(parts) > 1 and len(labels) != len(parts):
        raise ValueError("a claim of several parts names each part")
    return Claim(section, text, paper_says, tuple(parts), tuple(labels))


def per_arm(results: summaries.Results, key: str, stat: Callable[[np.ndarray], float] = np.mean,
             names: Sequence[str] = ARMS) -> dict[str, np.ndarray]:
    """Per arm, each seed's ``stat`` of its ``key`` evaluation episodes: ``{arm: (n_seeds,)}``."""
    return {a: np.array([stat(np.asarray(r[a][key], dtype=float)) for r in results.values()]) for a in names}


def with_per_seed(d: Decision, texts: Sequence[str]) -> Decision:
    return replace(d, per_seed=", ".join(texts))


def highest_mean(section: str, results: summaries.Results, text: str, paper_says: str,
                 arms: Sequence[str] = ARMS) -> Claim:
    """The fused arm's mean after retraining against every other arm of ``arms`` but the one-shot
    ones, paired by seed."""
    rivals = [a for a in arms if a != "fused" and not a.startswith("one-shot: ")]
    return make(section, text, paper_says, verdicts.compare(per_arm(results, "eval_after", names=arms), "fused", rivals))


def ot_against_naive(section: str, results: summaries.Results) -> list[Claim]:
    return [
        make(section, "OT fusion starts above naive averaging on the new domain (before retraining)",
             "naive averaging is ineffective (Sec. III)",
             verdicts.compare(per_arm(results, "eval_before", names=("fused", "naive averaging")), "fused",
                              ["naive averaging"])),
        make(section, "the OT-fused agent ends above the naive-averaging agent after retraining",
             "naive averaging is ineffective (Sec. III)",
             verdicts.compare(per_arm(results, "eval_after", names=("fused", "naive averaging")), "fused",
                              ["naive averaging"])),
    ]


def consistent(section: str, results: summaries.Results, threshold: float) -> Claim:
    """"high consistent performance": per seed, once the fused curve passes ``threshold`` it stays
    at or above it at ``STAYS`` of the later points (a seed that never passes it: no)."""
    hits, texts = [], []
    for r in results.values():
        curve = np.asarray(r["fused"]["curve"], dtype=float)
        above = np.flatnonzero(curve >= threshold)
        if not len(above):
            hits.append(False)
            texts.append("never passes")
            continue
        kept = float(np.mean(curve[above[0]:] >= threshold))
        hits.append(kept >= STAYS)
        texts.append(f"{kept:.0%} of points after passing")
    return make(section, f"the fused agent's performance is consistent: once past {threshold:g}, it stays there "
                f"(at or above it at {STAYS:.0%} of the later points)",
                "high consistent performance", with_per_seed(verdicts.share(hits), texts))


def less_compute(section: str, results: summaries.Results,
                  rivals: Sequence[str] = RETRAINED_FROM_SCRATCH_OR_PARENTS) -> Claim:
    """The abstract's "requiring less time and computational resources than either retraining the
    parent policies or training a new policy from scratch". Per seed and rival, the level is the
    rival's final return (its curve's end, ``summaries.curve_end``); the claim holds in a seed when
    the fused curve reaches that level in fewer steps than the rival's own curve first does. The
    per-seed text is the fused arm's steps as a share of the rival's."""
    parts = []
    for rival in rivals:
        level = summaries.curve_end(results, rival)
        hits, texts = [], []
        for r, lv in zip(results.values(), level):
            grid = r[rival]["grid"]
            theirs = summaries.steps_to_threshold(grid, r[rival]["curve"], lv)
            mine = summaries.steps_to_threshold(r["fused"]["grid"], r["fused"]["curve"], lv)
            hits.append(mine is not None and theirs is not None and mine < theirs)
            texts.append("never" if mine is None else f"{mine / theirs:.0%}" if theirs else "—")
        parts.append(with_per_seed(verdicts.share(hits), texts))
    return make(section, "the fused start reaches each rival's final return in fewer steps than the rival does "
                "(less time and compute than retraining a parent or training anew)",
                "less time and computational resources (abstract)", *parts,
                labels=tuple(f"vs {a}" for a in rivals))


def for_task(config: TaskConfig, results: summaries.Results) -> list[Claim]:
    """The claims any task can be held to, by the same rule, labelled with the task's name: the
    fused agent ends highest (against every other arm, an "original k" per parent), OT fusion
    against naive averaging before and after retraining, the compute claim against training anew
    and each retrained parent, and, when the task states a ``threshold``, that the fused agent's
    curve ends above it and stays there once past it."""
    name, arms = config.name, arms_of(config)
    originals = [a for a in arms if a.startswith("original ")]
    out = [highest_mean(name, results, "the fused agent has the highest mean reward after retraining", "—", arms),
           *(replace(c, section=name, paper="—") for c in ot_against_naive(name, results))]
    out.append(replace(less_compute(name, results, ("new", *originals)), section=name, paper="—"))
    if config.threshold is not None:
        end = summaries.curve_end(results, "fused")
        out.append(make(name, f"the fused agent's training curve ends above {config.threshold:g}", "—",
                        with_per_seed(verdicts.share(end > config.threshold), [f"{e:.4g}" for e in end])))
        out.append(replace(consistent(name, results, config.threshold), paper="—"))
    return out


def rows(claims: Sequence[Claim]) -> list[dict[str, Any]]:
    return [c.row() for c in claims]


def table(claims: Sequence[Claim], section: bool = False) -> "report.FullTable":
    """The claims as a table whose text is never cut (HTML and plain text alike)."""
    from .report import FullTable

    import pandas as pd

    frame = pd.DataFrame(rows(claims))
    if frame.empty:
        return FullTable(frame)
    return FullTable(frame if section else frame.drop(columns="section"))


def counts(claims: Sequence[Claim]) -> "pd.DataFrame":
    """Per section (and, for several, all sections), how many claims have each verdict."""
    import pandas as pd

    frame = pd.DataFrame([{"section": c.section, "verdict": c.verdict} for c in claims])
    out = frame.groupby(["section", "verdict"], sort=False).size().unstack(fill_value=0)
    out = out.reindex(columns=[v for v in VERDICTS if v in out.columns])
    if len(out) > 1:
        out.loc["all sections"] = out.sum()
    return out


def seeds_needed_table(claims: Sequence[Claim]) -> "pd.DataFrame":
    """Every claim not decided at its seeds (inconclusive, or partly with an inconclusive part):
    how many seeds would decide it at the observed effect (``verdicts.seeds_needed``)."""
    import pandas as pd

    out = []
    for c in claims:
        if any(p.verdict == INCONCLUSIVE for p in c.parts):
            out.append({"section": c.section, "claim": c.claim, "verdict": c.verdict, "seeds": c.seeds,
                        "seeds needed": c.seeds_needed_text()})
    return pd.DataFrame(out, columns=["section", "claim", "verdict", "seeds", "seeds needed"])


def side_by_side(ours: Sequence[Claim], published: Sequence[Claim]) -> list[dict[str, Any]]:
    """The same claims scored on two sweeps (our protocol, the paper's own: ``tasks.as_published``):
    per claim, both statistics and verdicts, and whether the verdict changes."""
    by_claim = {c.claim: c for c in published}
    out = []
    for c in ours:
        p = by_claim.get(c.claim)
        out.append({"claim": c.claim, "paper": c.paper, "ours: verdict": c.verdict, "ours": c.ours,
                    "as published: verdict": "—" if p is None else p.verdict, "as published": "—" if p is None else p.ours,
                    "verdict changes": p is not None and p.verdict != c.verdict})
    return out


def summary(claims: Sequence[Claim]) -> str:
    """One Markdown sentence counting the verdicts of ``claims`` and the seeds they rest on."""
    if not claims:
        return "No claims scored yet (no finished seeds)."
    seeds = sorted({c.seeds for c in claims})
    n = {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
    counted = ", ".join(f"{k} {v}" for v, k in n.items() if k)
    return (f"**{len(claims)} claims** scored at {' or '.join(map(str, seeds))} seeds: {counted}. "
            f"Each verdict is the rule of `renaissance.verdicts` (paired one-sided t-tests over seeds with "
            f"Holm's correction at a one-sided level of {verdicts.ALPHA}, or an exact binomial test on the "
            f"share of seeds); *inconclusive* means these seeds cannot tell, not that the claim fails.")


__all__ = ["CONTRADICTED", "Claim", "INCONCLUSIVE", "PARTLY", "REPRODUCED", "RETRAINED_FROM_SCRATCH_OR_PARENTS", "STAYS", "VERDICTS", "consistent", "counts", "for_task", "highest_mean", "less_compute", "make", "ot_against_naive", "per_arm", "rows", "seeds_needed_table", "side_by_side", "summary", "table", "with_per_seed"]
