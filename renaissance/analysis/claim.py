"""A claim and the evidence it rests on: the ``Claim`` row, the kinds of claim any task can be held
to (the fused agent ends highest, OT against naive averaging, the compute claim: ``for_task``),
and a section's primary family (``decide_family``). How claims are shown (tables, legend, counts,
design-stage power, readings) is ``claim_tables``.

``renaissance.paper.claims`` builds the paper's own claims from these;
every claim is scored by the one rule of ``renaissance.analysis.verdicts``.

Length: the claim kinds any task can be held to are short functions over one ``Claim`` type; how
claims are shown is ``claim_tables``.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from renaissance.analysis import labels as amended
from renaissance.analysis import stat_tests, summaries, verdicts
from renaissance.analysis.verdicts import (
    Comparison,
    Decision,
    Levels,
)
from renaissance.rl.results import Results
from renaissance.rl.taskconfig import FUSED, NAIVE, NEW, TaskConfig, arms_of, is_one_shot, original_index

VERDICTS = amended.LABELS
"""the amended labels, in the order tables count them (``renaissance.analysis.labels``)"""
REGISTERED = verdicts.OUTCOMES
"""the registered rule's verdicts (``verdicts.decide``), shown beside the amended labels"""
REFUTED = amended.REFUTED
"""the abstract's "either retraining the parent policies or training a new policy from scratch\""""
STAYS = 0.9
""""consistent": once past the threshold, the curve is at or above it at this share of the later
points (one dip in ten evaluation windows is noise in a training curve, not inconsistency)"""
PRIMARY = {1: "the fused agent ends highest", 2: "OT fusion starts above naive averaging",
           3: "OT fusion ends above naive averaging", 4: "the speed claim", 5: "the behaviour claim"}
"""a section's primary family, by number (the pre-registration's)"""


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and our verdict on it: one ``Decision`` per part of the claim."""

    section: str
    claim: str
    paper: str
    parts: tuple[Decision, ...]
    labels: tuple[str, ...] = ()
    """names of the parts (``min``, ``max`` ...) when there are several"""
    where: str = ""
    """where the paper makes it (a table, a section's text)"""
    primary: int | None = None
    """its number in the section's primary family (``PRIMARY``), or None: exploratory"""
    levels: Levels = Levels()
    """the levels its registered verdict is decided at (``decide_family`` lowers a primary claim's)"""
    amended_parts: tuple[Decision, ...] | None = None
    """its parts as the amended family counts them, one for one with ``parts``: a test that another
    primary claim of the family makes is that claim's alone (``decide_family``); None: ``parts``"""
    amended_levels: Levels | None = None
    """the levels its amended label is decided at (Holm over the family's distinct hypotheses); None: ``levels``"""
    repeats: tuple[str, ...] = ()
    """the tests the amended family counts under another claim, as text ("naive averaging: claim (3)")"""

    @property
    def part_verdicts(self) -> list[str]:
        """each part's registered verdict"""
        return verdicts.decide(self.parts, self.levels)[1]

    @property
    def registered(self) -> str:
        """the verdict by the registered rule (``verdicts.decide``: a part takes the first outcome any test shows)"""
        return verdicts.decide(self.parts, self.levels)[0]

    @property
    def label(self) -> amended.Label:
        """the amended label from all of its comparisons (``renaissance.analysis.labels``)"""
        parts, names = self.parts, self.labels
        if self.amended_parts is not None:  # the parts that kept a test, with their names
            kept = [(p, n) for p, n in zip(self.amended_parts, self.labels or ("",) * len(self.parts)) if p.tests]
            parts, names = tuple(p for p, _ in kept), tuple(n for _, n in kept)
        return amended.label(parts, self.amended_levels or self.levels, names if len(parts) > 1 else ())

    @property
    def verdict(self) -> str:
        """the amended label's outcome (``renaissance.analysis.labels``); ``registered`` keeps the registered rule's"""
        return self.label.outcome

    @property
    def seeds(self) -> int:
        return max(p.seeds for p in self.parts)

    @property
    def status(self) -> str:
        return f"primary ({self.primary})" if self.primary else "exploratory"

    def _joined(self, attr: str) -> str:
        texts = [getattr(p, attr) for p in self.parts]
        if len(texts) == 1:
            return texts[0]
        return " | ".join(f"{label} ({v}): {t}" if attr == "statistic" else f"{label}: {t}"
                          for label, v, t in zip(self.labels, self.part_verdicts, texts))

    @property
    def ours(self) -> str:
        """our statistic and its interval, per part"""
        return self._joined("statistic")

    @property
    def per_seed(self) -> str:
        return self._joined("per_seed")

    @property
    def comparisons(self) -> list[Comparison]:
        return [c for p in self.parts for c in p.comparisons]

    def paper_margins(self) -> list[tuple[Comparison, float, bool]]:
        """Each comparison with a paper's margin: ``(comparison, Holm-adjusted p, ruled out at the claim's level)``."""
        cs = self.comparisons
        adjusted = stat_tests.holm_where([c.p_margin for c in cs])
        return [(c, float(a), bool(a < self.levels.margin)) for c, a in zip(cs, adjusted) if c.margin is not None]

    def margin_text(self, digits: int = 2) -> str:
        """The paper's margins and whether these seeds rule them out ("—" where the paper gives none)."""
        out = [f"{c.b} {c.margin:+.{digits}f}: {'ruled out' if ruled else 'not ruled out'} "
               f"(p = {c.p_margin:.3f}, Holm-adjusted {a:.3f}, level {self.levels.margin:.4f})"
               for c, a, ruled in self.paper_margins()]
        return "; ".join(out) if out else "—"

    def row(self) -> dict[str, Any]:
        return {"section": self.section, "claim": self.claim, "status": self.status, "paper": self.paper,
                "verdict": self.label.text, "registered": self.registered, "ours": self.ours, "per seed": self.per_seed,
                "seeds": self.seeds}


def make(section: str, text: str, paper_says: str, *parts: Decision, labels: Sequence[str] = (), where: str = "",
         primary: int | None = None) -> Claim:
    if len(parts) > 1 and len(labels) != len(parts):
        raise ValueError("a claim of several parts names each part")
    if primary is not None and primary not in PRIMARY:
        raise ValueError(f"primary claims are numbered {sorted(PRIMARY)}, got {primary!r}")
    return Claim(section, text, paper_says, tuple(parts), tuple(labels), where, primary)


def decide_family(claims: Sequence[Claim]) -> list[Claim]:
    """``claims`` with each section's primary claims decided as one family (Holm's step-down over
    them, kind by kind: ``verdicts.family_levels``); exploratory claims keep ``ALPHA``.

    Twice: the registered family (``Claim.levels``: every claim with all its tests, as the plan
    registered it), and the amended one (``Claim.amended_parts``, ``amended_levels``: one hypothesis,
    one test). A comparison that two primary claims make (the same arms, the same per-seed
    differences) belongs to the claim with fewer tests, the one made for it, and leaves the other:
    claim (1)'s comparison with naive averaging is claim (3) itself, so the amended (1) is "above
    every rival but naive averaging" and (3) carries the paper's margin over naive averaging."""
    out = list(claims)
    for section in dict.fromkeys(c.section for c in claims):
        family = [i for i, c in enumerate(claims) if c.section == section and c.primary]
        numbers = [claims[i].primary for i in family]
        if len(set(numbers)) != len(numbers):
            raise ValueError(f"{section}: primary claims {numbers} repeat a number")
        levels = verdicts.family_levels([verdicts.claim_p(claims[i].parts) for i in family])
        parts, repeats = _distinct_hypotheses([claims[i] for i in family])
        amended_levels = verdicts.family_levels([verdicts.claim_p(p) for p in parts])
        for i, lv, p, r, alv in zip(family, levels, parts, repeats, amended_levels):
            out[i] = replace(claims[i], levels=lv, amended_parts=p, repeats=r, amended_levels=alv)
    return out


def _same_test(x: Comparison, y: Comparison, x_measure: str, y_measure: str) -> bool:
    """the same hypothesis: the same arms, the same measure, the same per-seed differences"""
    return bool(x_measure) and (x.a, x.b, x.differences, x_measure) == (y.a, y.b, y.differences, y_measure)


def _distinct_hypotheses(family: Sequence[Claim]) -> tuple[list[tuple[Decision, ...]], list[tuple[str, ...]]]:
    """Each claim's parts with the tests another claim of ``family`` makes for itself removed (and
    that claim's copy given the removed one's paper's margin where it had none), and what was removed, as text."""
    size = [sum(len(p.tests) for p in c.parts) for c in family]
    parts = [[list(p.tests) for p in c.parts] for c in family]
    repeats: list[list[str]] = [[] for _ in family]
    for i, c in enumerate(family):
        for k, part in enumerate(c.parts):
            for t in part.tests:
                if not isinstance(t, Comparison):
                    continue
                homes = [(j, kk, n) for j, d in enumerate(family) if j != i and size[j] < size[i]
                         for kk, p in enumerate(d.parts) for n, u in enumerate(p.tests)
                         if isinstance(u, Comparison) and _same_test(t, u, part.measure, p.measure)]
                if not homes:
                    continue
                j, kk, n = homes[0]
                parts[i][k] = [u for u in parts[i][k] if u is not t]
                home = parts[j][kk][n]
                if home.margin is None and t.margin is not None:
                    parts[j][kk][n] = replace(home, margin=t.margin, p_margin=t.p_margin)
                repeats[i].append(f"{t.b}: claim ({family[j].primary})")
    return ([tuple(replace(p, tests=tuple(ts)) for p, ts in zip(c.parts, ps)) for c, ps in zip(family, parts)],
            [tuple(r) for r in repeats])


def per_arm(results: Results, key: str, stat: Callable[[np.ndarray], float] = np.mean,
            names: Sequence[str] | None = None) -> dict[str, np.ndarray]:
    """Per arm (``names``, default every arm of ``results``), each seed's ``stat`` of its ``key``
    evaluation episodes: ``{arm: (n_seeds,)}``."""
    names = summaries.arms_in(results) if names is None else names
    return {a: np.array([stat(np.asarray(r[a].returns(key), dtype=float)) for r in results.values()]) for a in names}


def with_per_seed(d: Decision, texts: Sequence[str]) -> Decision:
    return replace(d, per_seed=", ".join(texts))


def highest_mean(section: str, results: Results, text: str, paper_says: str, arms: Sequence[str],
                 margins: Mapping[str, float] | None = None, equivalence: float | None = None,
                 where: str = "Table V") -> Claim:
    """Primary claim (1): the fused arm's mean after retraining against every other arm of ``arms``
    but the one-shot ones, paired by seed (``margins[arm]``: the paper's margin over that arm)."""
    rivals = [a for a in arms if a != FUSED and not is_one_shot(a)]
    return make(section, text, paper_says,
                verdicts.compare(per_arm(results, "eval_after", names=arms), FUSED, rivals, margins=margins,
                                 equivalence=equivalence, measure="eval_after"), where=where, primary=1)


def ot_against_naive(section: str, results: Results, paper_says: str = "—",
                     margin: float | None = None, equivalence: float | None = None,
                     where: str = "") -> list[Claim]:
    """Primary claims (2) and (3): OT fusion against naive averaging on the new domain, before and
    after retraining (``margin``: the paper's margin after retraining, where it prints one)."""
    pair = (FUSED, NAIVE)
    return [
        make(section, "OT fusion starts above naive averaging on the new domain (before retraining)", paper_says,
             verdicts.compare(per_arm(results, "eval_before", names=pair), *pair[:1], pair[1:], equivalence=equivalence,
                              measure="eval_before"),
             where=where, primary=2),
        make(section, "the OT-fused agent ends above the naive-averaging agent after retraining", paper_says,
             verdicts.compare(per_arm(results, "eval_after", names=pair), *pair[:1], pair[1:],
                              margins=None if margin is None else {NAIVE: margin}, equivalence=equivalence,
                              measure="eval_after"),
             where=where, primary=3),
    ]


def consistent(section: str, results: Results, threshold: float, paper_says: str = "high consistent performance",
               where: str = "") -> Claim:
    """"high consistent performance": per seed, once the fused curve passes ``threshold`` it stays
    at or above it at ``STAYS`` of the later points (a seed that never passes it: no)."""
    hits, texts = [], []
    for r in results.values():
        curve = np.asarray(r[FUSED].curve, dtype=float)
        above = np.flatnonzero(curve >= threshold)
        if not len(above):
            hits.append(False)
            texts.append("never passes")
            continue
        kept = float(np.mean(curve[above[0]:] >= threshold))
        hits.append(kept >= STAYS)
        texts.append(f"{kept:.0%} of points after passing")
    return make(section, f"the fused agent's performance is consistent: once past {threshold:g}, it stays there "
                f"(at or above it at {STAYS:.0%} of the later points)", paper_says,
                with_per_seed(verdicts.share(hits), texts), where=where)


def less_compute(section: str, results: Results, rivals: Sequence[str], primary: int | None = None,
                 paper_says: str = "—", where: str = "") -> Claim:
    """Less compute than retraining a parent or training anew (the paper's abstract: "requiring less
    time and computational resources than either retraining the parent policies or training a new
    policy from scratch"), against each of ``rivals``. Per seed and rival, the level is the
    rival's final return (its curve's end, ``summaries.curve_end``); the claim holds in a seed when
    the fused curve reaches that level in fewer steps than the rival's own curve first does. The
    per-seed text is the fused arm's steps as a share of the rival's."""
    parts = []
    for rival in rivals:
        level = summaries.curve_end(results, rival)
        hits, texts = [], []
        for r, lv in zip(results.values(), level):
            theirs = summaries.steps_to_threshold(r[rival].grid, r[rival].curve, lv)
            mine = summaries.steps_to_threshold(r[FUSED].grid, r[FUSED].curve, lv)
            hits.append(mine is not None and theirs is not None and mine < theirs)
            texts.append("never" if mine is None else f"{mine / theirs:.0%}" if theirs else "—")
        parts.append(with_per_seed(verdicts.share(hits), texts))
    return make(section, "the fused start reaches each rival's final return in fewer steps than the rival does "
                "(less time and compute than retraining a parent or training anew)",
                paper_says, *parts, labels=tuple(f"vs {a}" for a in rivals), where=where, primary=primary)


def for_task(config: TaskConfig, results: Results) -> list[Claim]:
    """The claims any task can be held to, by the same rule, labelled with the task's name. Primary:
    (1) the fused agent ends highest (against every other arm, an "original k" per parent); (2) and
    (3) OT fusion against naive averaging before and after retraining; (4) the compute claim against
    training anew and each retrained parent. Exploratory, when the task states a ``threshold``: the
    fused curve ends above it, and stays there once past it."""
    name, arms = config.name, arms_of(config)
    originals = [a for a in arms if original_index(a) is not None]
    e = config.equivalence_margin
    out = [highest_mean(name, results, "the fused agent has the highest mean reward after retraining", "—", arms,
                        equivalence=e, where=""),
           *ot_against_naive(name, results, equivalence=e),
           less_compute(name, results, (NEW, *originals), primary=4)]
    if config.threshold is not None:
        end = summaries.curve_end(results, FUSED)
        out.append(make(name, f"the fused agent's training curve ends above {config.threshold:g}", "—",
                        with_per_seed(verdicts.share(end > config.threshold), [f"{e:.4g}" for e in end])))
        out.append(consistent(name, results, config.threshold, "—"))
    return decide_family(out)


__all__ = [
    "Claim", "PRIMARY", "REFUTED", "REGISTERED", "STAYS", "VERDICTS", "consistent", "decide_family",
    "for_task", "highest_mean", "less_compute", "make", "ot_against_naive", "per_arm", "with_per_seed"
]
