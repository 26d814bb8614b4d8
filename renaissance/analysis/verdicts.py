"""One verdict rule for every claim of the paper, decided from per-seed data: the tests, and the
labelling the 2026-12-18 plan registered (``decide``). The amended labelling (Verdicts v3: a
claim's label from all of its comparisons) is ``renaissance.analysis.labels``, over these same tests; the
registered labels are kept, and shown beside the amended ones.

A claim has one or more *parts* (a ``Decision`` each); a part rests on one or more elementary
*tests*: a ``Comparison`` of two arms paired by seed, or a ``ShareTest`` of the seeds where a
statement holds. Every test is one-sided at the level ``ALPHA``.

**Comparisons** (``compare``: arm ``a`` claimed above each rival ``b``). The per-seed differences
``d = a - b`` (``b - a`` for a claim about the smaller value) are tested by one-sided paired
t-tests. The t-test decides; the exact paired sign-flip test's p is reported beside it as the
distribution-free check (``sign_flip_p``), and the row says where the two disagree. Why the t-test:
at 5 seeds the sign-flip p moves in steps of 1/32, so after Holm's correction over four rivals it
cannot reach 0.05 on a union side at all; the t-test is the test whose power the pre-registration
computes. Its normality is doubtful where the differences split into two groups: ``bimodal`` flags
them, and the row says that the mean is of a mixture.

**Outcomes of a part**, in this order:

- *reproduced*: every test of the part shows the claimed order at its level. An "every rival" claim
  is an intersection-union test (Berger 1982): it holds when each comparison holds at ``ALPHA``,
  with no correction.
- *contradicted*: some test shows the reverse order. "Some rival is above" is a union: the reverse
  p-values of all the claim's tests are Holm-corrected together.
- *not testable*: some comparison is of arms that are identical in every seed (d = 0 of a continuous
  outcome, such as a return; for a discrete one, such as a share of episodes, only where the caller
  says the arms are the same agents, since two different agents can share a count).
- *equivalent*: some comparison lies within the task's declared practical margin ``e`` (TOST:
  both one-sided tests of ``|d| >= e`` reject; Holm over the claim's comparisons), so the claimed
  order does not hold by any margin that matters.
- *paper's margin ruled out*: the paper reports a margin ``m > 0`` of the claimed arm over a rival
  and a one-sided test rejects ``d >= m`` (Holm over the claim's margins).
- *inconclusive*: none of these; these seeds cannot tell.

**A claim of parts** (``combine``) is contradicted when any part is contradicted, reproduced when
every part is, *partly* when some parts are reproduced and none contradicted, and otherwise takes
the first of not testable, equivalent, paper's margin ruled out that a part has.

**Shares** (``share``): the seeds where a statement holds, an exact one-sided binomial test against
one half each way, and the one-sided Clopper-Pearson bounds that agree with those tests.

**Intervals** are paired t-intervals at ``CONFIDENCE = 1 - 2 ALPHA``: each end is a one-sided
``1 - ALPHA`` bound, so the lower end is above 0 exactly when the claimed-order test rejects at
``ALPHA``, the interval lies inside ``(-e, e)`` exactly when TOST declares equivalence, and its
upper end is below ``m`` exactly when the margin test rejects. Where Holm lowers a level, the
decision is stricter than the interval.

**A family** (``family_levels``): a section's primary claims are one family. Per kind of decision
(reproduced, contradicted, equivalent, margin ruled out), each claim contributes one p-value
(``Claim``-level: the largest claimed-order p of its tests, the smallest Holm-adjusted p of the
others), and Holm's step-down over the claims sets the level each claim is decided at, so the
family-wise error of each kind is at most ``ALPHA``.

Length: about 60 of its lines are this statement of the rule; the rule's tests and labels are kept
beside the text that states them (the tests themselves are ``stat_tests``).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from renaissance.analysis.stat_tests import (
    ALPHA,
    bimodal,
    holm,
    holm_levels,
    holm_where,
    one_sided_p,
    sign_flip_p,
    t_interval,
)

REPRODUCED, CONTRADICTED, INCONCLUSIVE, PARTLY = "reproduced", "contradicted", "inconclusive", "partly"
EQUIVALENT, MARGIN_RULED_OUT, NOT_TESTABLE = "equivalent", "paper's margin ruled out", "not testable"
OUTCOMES = (REPRODUCED, PARTLY, EQUIVALENT, MARGIN_RULED_OUT, INCONCLUSIVE, NOT_TESTABLE, CONTRADICTED)
"""every verdict, in the order tables count them"""
LEGEND = {
    REPRODUCED: "every comparison of the claim shows the claimed order (one-sided, each at its level)",
    PARTLY: "some parts of the claim are reproduced, none is contradicted, the rest undecided",
    EQUIVALENT: "a comparison lies within the task's declared practical margin (TOST): no difference that matters",
    MARGIN_RULED_OUT: "the data reject the paper's own margin of the fused agent over a rival (d >= m)",
    INCONCLUSIVE: "these seeds cannot tell; not a failure of the paper",
    NOT_TESTABLE: "the compared arms are identical in every seed, so no number of seeds can order them",
    CONTRADICTED: "some comparison shows the reverse of the claimed order (Holm over the claim's comparisons)",
}
"""one line per outcome, shown above every claims table"""
KINDS = ("claimed", "reverse", "equivalent", "margin")
"""the kinds of decision a test feeds, each with its own level"""


@dataclass(frozen=True)
class Comparison:
    """One paired comparison: ``a`` claimed above ``b``. Every p-value is unadjusted."""

    a: str
    b: str
    differences: tuple[float, ...]
    """per seed, ``a - b`` (or ``b - a`` for a claim about the smaller value)"""
    p_claimed: float
    """one-sided paired t-test of the claimed order"""
    p_reverse: float
    """one-sided paired t-test of the reverse order"""
    p_sign_flip: tuple[float, float]
    """the exact sign-flip test's (claimed, reverse) p"""
    interval: tuple[float, float]
    """paired t-interval at ``CONFIDENCE``"""
    margin: float | None = None
    """the paper's margin of ``a`` over ``b`` (its Table V), where it applies and is positive"""
    p_margin: float | None = None
    """one-sided test of ``d >= margin`` (small: the paper's margin is ruled out)"""
    equivalence: float | None = None
    """the task's declared practical margin ``e``"""
    p_equivalent: float | None = None
    """TOST of ``|d| >= e`` (small: equivalent within ``e``)"""
    same_agents: bool | None = None
    """whether the two arms are the same agents in every seed; None: read from ``d = 0`` in every seed,
    which is right for a continuous outcome and wrong for a discrete one (two agents can both walk in
    none of their episodes)"""

    @property
    def mean(self) -> float:
        return float(np.mean(self.differences))

    @property
    def zero(self) -> bool:
        """``d = 0`` in every seed"""
        return len(self.differences) > 0 and all(x == 0 for x in self.differences)

    @property
    def identical(self) -> bool:
        """the arms are identical in every seed"""
        return self.zero if self.same_agents is None else self.same_agents

    def text(self, digits: int = 2) -> str:
        lo, hi = self.interval
        if len(self.differences) < 2:
            return f"{self.a} - {self.b}: {self.mean:+.{digits}f} (one seed: no interval, no test)"
        out = (f"{self.a} - {self.b}: {self.mean:+.{digits}f} [{lo:+.{digits}f}, {hi:+.{digits}f}], "
               f"t p = {self.p_claimed:.3f} (reverse {self.p_reverse:.3f}), sign-flip p = {self.p_sign_flip[0]:.3f}")
        if self.identical:
            return f"{self.a} - {self.b}: 0 in every seed (identical arms)"
        if self.zero:
            return f"{self.a} - {self.b}: 0 in every seed (different agents, the same value: no test can order them here)"
        if self.margin is not None:
            out += f"; paper's margin {self.margin:+.{digits}f}: p = {self.p_margin:.3f}"
        if self.equivalence is not None:
            out += f"; within ±{self.equivalence:.{digits}g}: p = {self.p_equivalent:.3f}"
        if (flag := bimodal(self.differences, digits)) is not None:
            out += f" ({flag})"
        if (self.p_claimed < ALPHA) != (self.p_sign_flip[0] < ALPHA):
            out += f" (the t-test and the sign-flip test disagree at {ALPHA:g})"
        return out


@dataclass(frozen=True)
class ShareTest:
    """The seeds where a statement holds: ``k`` of ``n``, exact one-sided binomial tests against one half."""

    k: int
    n: int
    p_claimed: float
    """P(X >= k) at one half: it holds in most seeds"""
    p_reverse: float
    """P(X <= k) at one half: it holds in few"""
    identical: bool = False
    p_margin: float | None = None
    p_equivalent: float | None = None

    @property
    def bounds(self) -> tuple[float, float]:
        """one-sided Clopper-Pearson bounds at 1 - ALPHA: (lower, upper)"""
        k, n = self.k, self.n
        lower = 0.0 if k == 0 else float(stats.beta.ppf(ALPHA, k, n - k + 1))
        upper = 1.0 if k == n else float(stats.beta.ppf(1 - ALPHA, k + 1, n - k))
        return lower, upper

    def text(self) -> str:
        if self.n == 0:
            return "no seed tells them apart (the same outcome in every seed)"
        lo, hi = self.bounds
        return (f"{self.k} of {self.n} seeds ({self.k / self.n:.0%}; one-sided {1 - ALPHA:.0%} bounds: at least "
                f"{lo:.0%}, at most {hi:.0%}); p = {self.p_claimed:.3f} for most seeds, {self.p_reverse:.3f} for few")


Test = Comparison | ShareTest


@dataclass(frozen=True)
class Levels:
    """The level each kind of decision is taken at: ``ALPHA`` alone, lower inside a family."""

    claimed: float = ALPHA
    reverse: float = ALPHA
    equivalent: float = ALPHA
    margin: float = ALPHA


@dataclass(frozen=True)
class Decision:
    """One part of a claim: its tests, the seeds, and their text."""

    tests: tuple[Test, ...]
    seeds: int
    per_seed: str = ""
    """the per-seed values, as short text"""
    digits: int = 2
    larger: bool = True
    """False: a claim about the smaller value (differences are rival - claimed)"""
    measure: str = ""
    """what its comparisons compare ("eval_after", "eval_before" ...): two claims' comparisons are the
    same test only when they compare the same measure (``claim.decide_family``)"""

    @property
    def comparisons(self) -> tuple[Comparison, ...]:
        return tuple(t for t in self.tests if isinstance(t, Comparison))

    @property
    def share(self) -> tuple[int, int] | None:
        """threshold claims: (seeds where it holds, seeds)"""
        shares = [t for t in self.tests if isinstance(t, ShareTest)]
        return (shares[0].k, shares[0].n) if shares else None

    @property
    def statistic(self) -> str:
        """the part's statistic and interval, as short text"""
        texts = [t.text(self.digits) if isinstance(t, Comparison) else t.text() for t in self.tests]
        return "; ".join(texts) + ("" if self.larger else " (smaller is better: differences are rival - claimed)")

    @property
    def verdict(self) -> str:
        """the part's outcome taken alone, at ``ALPHA``"""
        return decide([self])[1][0]


def decide(parts: Sequence[Decision], levels: Levels = Levels()) -> tuple[str, list[str]]:
    """The rule (module docstring) on a claim's parts: (the claim's verdict, each part's)."""
    tests = [(i, t) for i, part in enumerate(parts) for t in part.tests]
    reverse = holm([t.p_reverse for _, t in tests])
    equivalent = holm_where([t.p_equivalent for _, t in tests])
    margin = holm_where([t.p_margin for _, t in tests])
    out = []
    for i, part in enumerate(parts):
        mine = [j for j, (k, _) in enumerate(tests) if k == i]
        if part.tests and all(t.p_claimed < levels.claimed for t in part.tests):
            out.append(REPRODUCED)
        elif any(reverse[j] < levels.reverse for j in mine):
            out.append(CONTRADICTED)
        elif any(tests[j][1].identical for j in mine):
            out.append(NOT_TESTABLE)
        elif any(equivalent[j] < levels.equivalent for j in mine):
            out.append(EQUIVALENT)
        elif any(margin[j] < levels.margin for j in mine):
            out.append(MARGIN_RULED_OUT)
        else:
            out.append(INCONCLUSIVE)
    return combine(out), out


def claim_p(parts: Sequence[Decision]) -> dict[str, float]:
    """One p-value per kind of decision for a whole claim, as a family's Holm takes them: the
    largest claimed-order p of its tests (intersection-union), the smallest within-claim Holm-adjusted
    p of the others (union); 1 where a kind has no test."""
    tests = [t for part in parts for t in part.tests]
    if not tests:
        return dict.fromkeys(KINDS, 1.0)
    return {"claimed": max(t.p_claimed for t in tests), "reverse": float(holm([t.p_reverse for t in tests]).min()),
            "equivalent": float(np.min(holm_where([t.p_equivalent for t in tests]))),
            "margin": float(np.min(holm_where([t.p_margin for t in tests])))}


def family_levels(ps: Sequence[Mapping[str, float]], alpha: float = ALPHA) -> list[Levels]:
    """Holm's step-down over a family of claims, kind by kind: the ``Levels`` each claim is decided at.
    ``ps``: each claim's ``claim_p``."""
    if not ps:
        return []
    by_kind = {kind: holm_levels([p[kind] for p in ps], alpha) for kind in KINDS}
    return [Levels(**{kind: float(by_kind[kind][i]) for kind in KINDS}) for i in range(len(ps))]


def compare(values: Mapping[str, Sequence[float]], claimed: str, rivals: Sequence[str], larger: bool = True,
            digits: int = 2, margins: Mapping[str, float] | None = None, equivalence: float | None = None,
            same_agents: Mapping[str, bool] | None = None, measure: str = "") -> Decision:
    """Is arm ``claimed`` above every arm of ``rivals`` (below, with ``larger=False``)? ``measure``:
    what ``values`` are (``Decision.measure``).

    ``values[arm]``: one value per seed, the same seeds in the same order for every arm (paired).
    ``margins[rival]``: the paper's margin of ``claimed`` over that rival, in the claimed direction
    (tested only where positive). ``equivalence``: the task's practical margin (> 0) for TOST.
    ``same_agents[rival]``: whether ``claimed`` and that rival are the same agents in every seed, for
    a discrete outcome (``Comparison.same_agents``); left out, ``d = 0`` in every seed says so.
    """
    if not rivals:
        raise ValueError("compare needs at least one rival")
    if equivalence is not None and not equivalence > 0:
        raise ValueError(f"an equivalence margin must be positive, got {equivalence!r}")
    a = np.asarray(values[claimed], dtype=float)
    for r in rivals:
        if len(values[r]) != len(a):
            raise ValueError(f"{r!r} has {len(values[r])} seeds, {claimed!r} has {len(a)}: values must be paired")
    tests = []
    for r in rivals:
        d = (a - np.asarray(values[r], dtype=float)) * (1 if larger else -1)
        p_claimed, p_reverse = one_sided_p(d)
        m = (margins or {}).get(r)
        m = float(m) if m is not None and m > 0 else None
        tost = None
        if equivalence is not None:
            tost = max(one_sided_p(d, -equivalence)[0], one_sided_p(d, equivalence)[1])
        tests.append(Comparison(claimed, r, tuple(map(float, d)), p_claimed, p_reverse, sign_flip_p(d), t_interval(d),
                                m, None if m is None else one_sided_p(d, m)[1], equivalence, tost,
                                None if same_agents is None else bool(same_agents[r])))
    per_seed = "; ".join(f"{arm}: " + ", ".join(f"{v:.{digits}f}" for v in values[arm]) for arm in (claimed, *rivals))
    return Decision(tuple(tests), len(a), per_seed, digits, larger, measure)


def share(hits: Sequence[bool]) -> Decision:
    """Does a statement hold in most seeds? ``hits``: per seed, whether it held there."""
    hits = [bool(h) for h in hits]
    k, n = sum(hits), len(hits)
    if n == 0:
        return Decision((), 0)
    above = float(stats.binomtest(k, n, 0.5, alternative="greater").pvalue)
    below = float(stats.binomtest(k, n, 0.5, alternative="less").pvalue)
    return Decision((ShareTest(k, n, above, below),), n, ", ".join("yes" if h else "no" for h in hits))


def paired_failures(fails: Sequence[bool], rival_fails: Sequence[bool], claimed: str = "claimed",
                    rival: str = "rival") -> Decision:
    """Does the claimed arm fail in fewer seeds than the rival? An exact McNemar test, paired by seed:
    among the seeds where exactly one of the two fails, the share where it is the rival, against one
    half (``ShareTest`` over the discordant seeds). For outcomes that split into failure and success,
    decided apart from the performance given success."""
    fails, rival_fails = [bool(x) for x in fails], [bool(x) for x in rival_fails]
    if len(fails) != len(rival_fails):
        raise ValueError(f"{rival!r} has {len(rival_fails)} seeds, {claimed!r} has {len(fails)}: values must be paired")
    better = sum(r and not f for f, r in zip(fails, rival_fails))
    worse = sum(f and not r for f, r in zip(fails, rival_fails))
    d = better + worse
    if d == 0:
        test = ShareTest(0, 0, 1.0, 1.0)
    else:
        test = ShareTest(better, d, float(stats.binomtest(better, d, 0.5, alternative="greater").pvalue),
                         float(stats.binomtest(better, d, 0.5, alternative="less").pvalue))
    per_seed = (f"{claimed} fails in {sum(fails)} of {len(fails)} seeds, {rival} in {sum(rival_fails)}; "
                f"of the {d} seeds where one fails, it is {rival} in {better}")
    return Decision((test,), len(fails), per_seed)


def combine(verdicts: Sequence[str]) -> str:
    """A claim's verdict from its parts' (module docstring)."""
    v = list(verdicts)
    if not v:
        return INCONCLUSIVE
    if CONTRADICTED in v:
        return CONTRADICTED
    if all(x == REPRODUCED for x in v):
        return REPRODUCED
    if REPRODUCED in v or PARTLY in v:
        return PARTLY
    for outcome in (NOT_TESTABLE, EQUIVALENT, MARGIN_RULED_OUT):
        if outcome in v:
            return outcome
    return INCONCLUSIVE


__all__ = [
    "CONTRADICTED", "Comparison", "Decision", "EQUIVALENT", "INCONCLUSIVE", "KINDS", "LEGEND", "Levels",
    "MARGIN_RULED_OUT", "NOT_TESTABLE", "OUTCOMES", "PARTLY", "REPRODUCED", "ShareTest", "claim_p", "combine",
    "compare", "decide", "family_levels", "paired_failures", "share"
]
