"""A claim's label from all of its comparisons (the verdict rule's third version, "Verdicts v3").

The tests are those of ``renaissance.analysis.verdicts`` (the same p-values, intervals, margins and levels);
what changes is how a claim's label follows from them. The registered rule (``verdicts.decide``)
labels a part by the first outcome *any* of its tests shows, so one favourable comparison could
label an "every rival" claim. Here each test first gets its own outcome at the level that decides
it (``Outcome``), and the claim, a conjunction of all its tests (every rival, every part), is:

- *reproduced*: every test holds (intersection-union: each claimed-order p below the claim's level);
- *contradicted*: some test shows the reverse (its reverse p, Holm-adjusted over the claim's tests,
  below the claim's reverse level);
- *refuted*: the claim as stated fails by other evidence, each piece named in the label: arms
  that are identical in every seed ("OT fusion is naive averaging here" for fused against naive
  averaging; any claimed arm is not above itself), a rival tied within the practical margin (TOST,
  Holm over the claim) where the order does not hold, or the paper's own margin ruled out;
- *equivalent*: every comparison lies within the practical margin (no difference that matters
  with any rival);
- *inconclusive*: none of these; the label counts what holds and names what is undecided.

Where every test holds, ties and ruled-out margins are notes of the reproduced label ("by less than
the practical margin"). A claim of several parts is no longer "partly": a part that fails against
some rival fails the claim's conjunction, and its label says which parts hold.

**Intervals at the level that decides** (``Outcome.decision_interval``): its lower end is the
one-sided bound at the claim's claimed-order level, its upper end the one-sided bound at the
test's own Holm level on the reverse side, so "lower end above 0" is exactly "holds" and "upper end
below 0" exactly "reversed". The 90 % interval is printed beside it.

**Checks**: the sign-flip test on both sides (``Outcome.sign_flip_disagrees``), and a robust
sensitivity check (``robust``: the interquartile mean of the differences with a percentile
bootstrap at the same levels, as rliable reports), marked where its decision differs from the
t-test's; bimodal and zero-inflated differences are flagged, since there the t-test's normality
is doubtful.

Length: about 35 of its lines state the labelling rule (Verdicts v3); the label, its decision
intervals and its flags are one computation.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from renaissance.analysis.stat_tests import bimodal, holm, holm_levels, holm_where
from renaissance.analysis.verdicts import Comparison, Decision, Levels, ShareTest, Test
from renaissance.rl.taskconfig import FUSED, NAIVE

REPRODUCED, CONTRADICTED, REFUTED = "reproduced", "contradicted", "refuted"
EQUIVALENT, INCONCLUSIVE = "equivalent", "inconclusive"
LABELS = (REPRODUCED, EQUIVALENT, REFUTED, INCONCLUSIVE, CONTRADICTED)
"""every amended label, in the order tables count them"""
LEGEND = {
    REPRODUCED: "every comparison of the claim (every rival, every part) shows the claimed order, each at its level",
    EQUIVALENT: "every comparison lies within the task's practical margin (TOST): no difference that matters with any rival",
    REFUTED: "the claim as stated fails by evidence other than a reversal, named in the label: identical arms, "
             "a rival tied within the practical margin, or the paper's own margin ruled out",
    INCONCLUSIVE: "these seeds cannot tell; the label counts the comparisons that hold",
    CONTRADICTED: "some comparison shows the reverse of the claimed order (Holm over the claim's comparisons)",
}
"""one line per label, shown above every claims table"""
BOOTSTRAP = 10_000
"""resamples of the robust check (seeded: the same data give the same check)"""
ZERO_INFLATED = 0.25
"""differences are zero-inflated when at least this share of seeds differ by exactly 0"""


def upper_bound(d: Sequence[float], level: float) -> float:
    """One-sided upper ``1 - level`` t-bound of the mean of ``d`` (NaN for fewer than two values)."""
    d = np.asarray(d, dtype=float)
    if len(d) < 2:
        return float("nan")
    return float(d.mean() + stats.t.ppf(1 - level, len(d) - 1) * d.std(ddof=1) / np.sqrt(len(d)))


def lower_bound(d: Sequence[float], level: float) -> float:
    """One-sided lower ``1 - level`` t-bound of the mean of ``d``."""
    d = np.asarray(d, dtype=float)
    if len(d) < 2:
        return float("nan")
    return float(d.mean() - stats.t.ppf(1 - level, len(d) - 1) * d.std(ddof=1) / np.sqrt(len(d)))


def iqm(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """The interquartile mean (25 % trimmed on each side)."""
    return stats.trim_mean(x, 0.25, axis=axis)


def robust(d: Sequence[float], claimed_level: float, reverse_level: float) -> tuple[float, float, float]:
    """``(IQM, lower, upper)``: the differences' interquartile mean and its percentile-bootstrap
    bounds at the same one-sided levels as the t decision (seeded, ``BOOTSTRAP`` resamples)."""
    d = np.asarray(d, dtype=float)
    if len(d) < 2:
        return float(np.mean(d)) if len(d) else float("nan"), float("nan"), float("nan")
    rng = np.random.default_rng(0)
    boot = iqm(d[rng.integers(0, len(d), size=(BOOTSTRAP, len(d)))], axis=1)
    return float(iqm(d)), float(np.quantile(boot, claimed_level)), float(np.quantile(boot, 1 - reverse_level))


@dataclass(frozen=True)
class Outcome:
    """One test of a claim, decided at the levels the claim is decided at."""

    test: Test
    part: str
    """the part's name ("" for a claim of one part)"""
    claimed_level: float
    reverse_level: float
    """the level this test's reverse p meets (Holm's step-down over the claim's tests)"""
    holds: bool
    reversed: bool
    identical: bool
    tied: bool
    """within the practical margin (TOST, Holm over the claim's tests, at the claim's level)"""
    margin_ruled_out: bool | None
    """the paper's margin ruled out (Holm over the claim's margins); None where the paper gives none"""

    @property
    def rival(self) -> str:
        if isinstance(self.test, Comparison):
            return self.test.b
        return self.part or "share"

    @property
    def word(self) -> str:
        """The test's outcome in one word or two."""
        if self.identical:
            return "identical"
        if self.reversed:
            return "reversed"
        if self.holds:
            return "holds"
        if self.tied:
            return "tied"
        mean = self.test.mean if isinstance(self.test, Comparison) else self.test.k / max(1, self.test.n) - 0.5
        return "undecided (above)" if mean > 0 else "undecided (below)" if mean < 0 else "undecided"

    @property
    def decision_interval(self) -> tuple[float, float]:
        """(lower bound at the claimed level, upper bound at this test's reverse level): lower > 0
        exactly when it holds, upper < 0 exactly when it is reversed (comparisons only)."""
        if not isinstance(self.test, Comparison):
            return float("nan"), float("nan")
        return lower_bound(self.test.differences, self.claimed_level), upper_bound(self.test.differences, self.reverse_level)

    @property
    def sign_flip_disagrees(self) -> str | None:
        """Where the exact sign-flip test decides otherwise than the t-test at the same levels, on either side."""
        if not isinstance(self.test, Comparison) or len(self.test.differences) < 2 or self.identical:
            return None
        claimed, reverse = self.test.p_sign_flip
        out = []
        if (claimed < self.claimed_level) != self.holds:
            out.append(f"claimed side: sign-flip p {claimed:.3f} against level {self.claimed_level:.4f}")
        if (reverse < self.reverse_level) != self.reversed:
            out.append(f"reverse side: sign-flip p {reverse:.3f} against level {self.reverse_level:.4f}")
        return "; ".join(out) or None

    @property
    def flags(self) -> list[str]:
        """bimodal or zero-inflated differences: where the t-test's normality is doubtful"""
        if not isinstance(self.test, Comparison) or self.identical:
            return []
        d = np.asarray(self.test.differences)
        out = ["bimodal"] if bimodal(d) else []
        if len(d) and np.mean(d == 0) >= ZERO_INFLATED:
            out.append(f"zero-inflated ({int(np.sum(d == 0))} of {len(d)} seeds 0)")
        return out

    @property
    def robust_check(self) -> str | None:
        """The robust check's IQM and bounds, and whether it decides otherwise than the t-test."""
        if not isinstance(self.test, Comparison) or len(self.test.differences) < 2 or self.identical:
            return None
        centre, lo, hi = robust(self.test.differences, self.claimed_level, self.reverse_level)
        disagrees = (lo > 0) != self.holds or (hi < 0) != self.reversed
        return f"IQM {centre:+.3g} [{lo:+.3g}, {hi:+.3g}]" + (" (disagrees with the t decision)" if disagrees else "")

    @property
    def robust_disagrees(self) -> bool:
        return bool(self.robust_check and self.robust_check.endswith("(disagrees with the t decision)"))


@dataclass(frozen=True)
class Label:
    """A claim's amended label: the outcome word, why (the comparisons it rests on, named), and every test's outcome."""

    outcome: str
    why: str
    outcomes: tuple[Outcome, ...]

    @property
    def text(self) -> str:
        return f"{self.outcome} ({self.why})" if self.why else self.outcome


def _name(o: Outcome) -> str:
    return f"{o.part}: {o.rival}" if o.part and isinstance(o.test, Comparison) else o.rival


def _identical_text(o: Outcome) -> str:
    t = o.test
    if isinstance(t, Comparison) and (t.a, t.b) == (FUSED, NAIVE):
        return "OT fusion is naive averaging here"
    return f"identical to {o.rival}" if isinstance(t, Comparison) else f"{o.rival}: the same agents"


def outcomes(parts: Sequence[Decision], levels: Levels = Levels(), names: Sequence[str] = ()) -> list[Outcome]:
    """Every test of a claim's ``parts`` with its own outcome at ``levels`` (module docstring)."""
    names = tuple(names) or ("",) * len(parts)
    tests = [(name, t) for name, part in zip(names, parts) for t in part.tests]
    ps = [t.p_reverse for _, t in tests]
    reverse = holm(ps) if tests else np.array([])
    reverse_levels = holm_levels(ps, levels.reverse) if tests else np.array([])
    equivalent = holm_where([t.p_equivalent for _, t in tests])
    margin = holm_where([t.p_margin for _, t in tests])
    out = []
    for j, (name, t) in enumerate(tests):
        identical = bool(t.identical)
        out.append(Outcome(t, name, levels.claimed, float(reverse_levels[j]),
                           holds=not identical and t.p_claimed < levels.claimed,
                           reversed=not identical and bool(reverse[j] < levels.reverse),
                           identical=identical,
                           tied=t.p_equivalent is not None and bool(equivalent[j] < levels.equivalent),
                           margin_ruled_out=None if t.p_margin is None else bool(margin[j] < levels.margin)))
    return out


def label(parts: Sequence[Decision], levels: Levels = Levels(), names: Sequence[str] = ()) -> Label:
    """The claim's label from all of its tests (module docstring). Its ``why`` names the tests that
    decide it, then the rest: "holds: ...", "undecided: ... (above/below)" (the side of its mean)."""
    found = outcomes(parts, levels, names)
    if not found:
        return Label(INCONCLUSIVE, "no test", ())
    n = len(found)
    margins = [o for o in found if o.margin_ruled_out is not None]
    ruled = [o for o in margins if o.margin_ruled_out]

    def margin_note() -> str:
        shown = ", ".join(f"{_name(o)} ({o.test.margin:+g})" for o in ruled)
        return f"the paper's margin ruled out over {len(ruled)} of {len(margins)}: {shown}"

    def rest(skip: Sequence[Outcome]) -> list[str]:
        others = [o for o in found if o not in skip]
        holding = [_name(o) for o in others if o.holds]
        undecided = [f"{_name(o)} ({o.word[len('undecided ('):-1]})" if o.word != "undecided" else _name(o)
                     for o in others if o.word.startswith("undecided")]
        return ([f"holds: {', '.join(holding)}"] if holding else []) + ([f"undecided: {', '.join(undecided)}"] if undecided else [])

    reversed_ = [o for o in found if o.reversed]
    if reversed_:
        head = f"reversed: {', '.join(map(_name, reversed_))}" + (f" ({len(reversed_)} of {n})" if n > 1 else "")
        return Label(CONTRADICTED, "; ".join([head, *rest(reversed_)]), tuple(found))
    if all(o.holds for o in found):
        notes = [f"by less than the practical margin: {', '.join(_name(o) for o in found if o.tied)}"] \
            if any(o.tied for o in found) else []
        notes += [margin_note()] if ruled else []
        return Label(REPRODUCED, "; ".join(notes), tuple(found))
    identical = [o for o in found if o.identical]
    if not identical and all(o.tied for o in found):
        return Label(EQUIVALENT, f"every rival within the practical margin ({n} of {n})" if n > 1 else "", tuple(found))
    tied = [o for o in found if o.tied and not o.holds and not o.identical]
    if identical or tied or ruled:
        why = [_identical_text(o) for o in identical]
        why += [f"tied within the practical margin: {', '.join(map(_name, tied))}"] if tied else []
        why += [margin_note()] if ruled else []
        return Label(REFUTED, "; ".join([*why, *rest([*identical, *tied])]), tuple(found))
    holding = sum(o.holds for o in found)
    return Label(INCONCLUSIVE, "; ".join([f"{holding} of {n} hold", *rest([])]), tuple(found))


def table_rows(found: Sequence[Outcome], digits: int = 2) -> list[dict]:
    """Each test's own outcome as a row: the per-rival rows under a claim."""
    rows = []
    for o in found:
        t = o.test
        row = {"part": o.part, "rival": "" if isinstance(t, ShareTest) and o.part else o.rival, "outcome": o.word}
        if isinstance(t, ShareTest):
            row |= {"effect": f"{t.k} of {t.n} seeds", "90 % interval": "", "interval at its level": "",
                    "p (claimed; reverse)": f"{t.p_claimed:.3g}; {t.p_reverse:.3g}",
                    "levels (claimed; reverse)": f"{o.claimed_level:.3g}; {o.reverse_level:.3g}",
                    "practical margin": "", "paper's margin": "", "checks": ""}
        else:
            lo, hi = t.interval
            dlo, dhi = o.decision_interval
            checks = [c for c in (o.sign_flip_disagrees and f"sign-flip disagrees ({o.sign_flip_disagrees})",
                                  o.robust_check, *o.flags) if c]
            row |= {"effect": "0 in every seed" if o.identical else f"{t.mean:+.{digits}f}",
                    "90 % interval": "" if o.identical else f"[{lo:+.{digits}f}, {hi:+.{digits}f}]",
                    "interval at its level": "" if o.identical else f"[{dlo:+.{digits}f}, {dhi:+.{digits}f}]",
                    "p (claimed; reverse)": "" if o.identical else f"{t.p_claimed:.3g}; {t.p_reverse:.3g}",
                    "levels (claimed; reverse)": f"{o.claimed_level:.3g}; {o.reverse_level:.3g}",
                    "practical margin": "" if t.equivalence is None else
                    f"±{t.equivalence:g}: {'tied' if o.tied else 'not shown'} (TOST p {t.p_equivalent:.3g})",
                    "paper's margin": "" if t.margin is None else
                    f"{t.margin:+g}: {'ruled out' if o.margin_ruled_out else 'not ruled out'} (p {t.p_margin:.3g})",
                    "checks": "; ".join(checks)}
        rows.append(row)
    return rows


__all__ = [
    "BOOTSTRAP", "CONTRADICTED", "EQUIVALENT", "INCONCLUSIVE", "LABELS", "LEGEND", "Label", "Outcome", "REFUTED",
    "REPRODUCED", "ZERO_INFLATED", "iqm", "label", "lower_bound", "outcomes", "robust", "table_rows", "upper_bound"
]
