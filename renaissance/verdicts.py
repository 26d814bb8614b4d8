"""One verdict rule for every claim of the paper, decided from per-seed data.

Each claim is *reproduced*, *contradicted* or *inconclusive*, and *partly* where a claim has
parts whose verdicts split. The rule, for a one-sided level ``ALPHA``:

- **Comparative claims** ("the fused agent ends above B", "... ends highest"): the per-seed
  values of the two arms, paired by seed (the arms of a seed share parents and evaluation
  episodes), are compared by a one-sided paired t-test on the differences ``d = a - b``, in the
  claimed direction and in the other, each at level ``ALPHA`` after Holm's correction over the
  comparisons the claim makes (the fused arm against each of four rivals: four). Reproduced when
  every comparison shows the claimed order; contradicted when any shows the reverse; inconclusive
  otherwise. A claim about the smallest value (a lowest std) compares ``b - a``.
- **Threshold claims** ("the fused agent passes 15 by 200k steps"): the share of seeds where it
  holds, with its Clopper-Pearson interval; an exact one-sided binomial test against one half
  says whether it holds in most seeds (reproduced), in few (contradicted), or cannot tell.

Every comparison carries its statistic (the mean paired difference), a bootstrap percentile
interval over seeds (paired resampling) and the seeds it rests on. ``seeds_needed`` estimates,
by resampling the observed per-seed values, how many seeds would decide an inconclusive verdict
at the observed effect.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy import stats

REPRODUCED, CONTRADICTED, INCONCLUSIVE, PARTLY = "reproduced", "contradicted", "inconclusive", "partly"
ALPHA = 0.05
"""one-sided level of every test, after Holm's correction within a claim"""
CONFIDENCE = 0.95
"""level of the reported intervals"""
BOOTSTRAP = 10_000
"""bootstrap resamples of the seeds for an interval"""
MAX_SEEDS = 50
"""``seeds_needed`` looks no further"""


def one_sided_p(d: np.ndarray) -> tuple[float, float]:
    """One-sided paired t-test p-values of ``d`` (per-seed differences): (mean > 0, mean < 0).

    Fewer than two seeds decide nothing (1, 1). Differences that are all equal decide by their
    sign alone (a t statistic would divide by zero)."""
    d = np.asarray(d, dtype=float)
    if len(d) < 2 or not np.isfinite(d).all():
        return 1.0, 1.0
    if np.ptp(d) == 0:
        return (0.0, 1.0) if d[0] > 0 else (1.0, 0.0) if d[0] < 0 else (1.0, 1.0)
    greater = float(stats.ttest_1samp(d, 0.0, alternative="greater").pvalue)
    less = float(stats.ttest_1samp(d, 0.0, alternative="less").pvalue)
    return greater, less


def holm(p: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjusted p-values (each compared with the level as it is)."""
    p = np.asarray(p, dtype=float)
    order = np.argsort(p)
    m = len(p)
    adjusted = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, (m - rank) * p[i])
        adjusted[i] = min(1.0, running)
    return adjusted


def bootstrap_interval(d: np.ndarray, confidence: float = CONFIDENCE, resamples: int = BOOTSTRAP,
                       seed: int = 0) -> tuple[float, float]:
    """Percentile interval of the mean of ``d`` over resampled seeds (NaN for fewer than two)."""
    d = np.asarray(d, dtype=float)
    if len(d) < 2:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    means = d[rng.integers(0, len(d), size=(resamples, len(d)))].mean(axis=1)
    lo, hi = np.quantile(means, [(1 - confidence) / 2, (1 + confidence) / 2])
    return float(lo), float(hi)


@dataclass(frozen=True)
class Comparison:
    """One paired comparison of a claim: ``a`` claimed above ``b``."""

    a: str
    b: str
    differences: tuple[float, ...]
    """per seed, ``a - b`` (or ``b - a`` for a claim about the smaller value)"""
    p_claimed: float
    """Holm-adjusted one-sided p-value of the claimed order"""
    p_reverse: float
    """Holm-adjusted one-sided p-value of the reverse order"""
    interval: tuple[float, float]

    @property
    def mean(self) -> float:
        return float(np.mean(self.differences))

    @property
    def outcome(self) -> str:
        if self.p_claimed < ALPHA:
            return REPRODUCED
        if self.p_reverse < ALPHA:
            return CONTRADICTED
        return INCONCLUSIVE

    def text(self, digits: int = 2) -> str:
        lo, hi = self.interval
        return (f"{self.a} - {self.b}: {self.mean:+.{digits}f} [{lo:+.{digits}f}, {hi:+.{digits}f}], "
                f"p = {self.p_claimed:.3f} (reverse {self.p_reverse:.3f})")


@dataclass(frozen=True)
class Decision:
    """A verdict with what it rests on: the statistic, its interval, the seeds."""

    verdict: str
    statistic: str
    """the claim's statistic and interval, as short text"""
    seeds: int
    comparisons: tuple[Comparison, ...] = ()
    share: tuple[int, int] | None = None
    """threshold claims: (seeds where it holds, seeds)"""
    per_seed: str = ""
    """the per-seed values, as short text"""
    tests: int = field(default=1)
    """how many tests the claim makes (the Holm family)"""


def compare(values: Mapping[str, Sequence[float]], claimed: str, rivals: Sequence[str],
            larger: bool = True, digits: int = 2) -> Decision:
    """Is arm ``claimed`` above every arm of ``rivals`` (below, with ``larger=False``)?

    ``values[arm]``: one value per seed, the same seeds in the same order for every arm (paired).
    Reproduced when every comparison shows the claimed order after Holm's correction,
    contradicted when any shows the reverse, else inconclusive.
    """
    a = np.asarray(values[claimed], dtype=float)
    if not rivals:
        raise ValueError("compare needs at least one rival")
    for r in rivals:
        if len(values[r]) != len(a):
            raise ValueError(f"{r!r} has {len(values[r])} seeds, {claimed!r} has {len(a)}: values must be paired")
    diffs = [(a - np.asarray(values[r], dtype=float)) * (1 if larger else -1) for r in rivals]
    ps = [one_sided_p(d) for d in diffs]
    p_claimed, p_reverse = holm([p[0] for p in ps]), holm([p[1] for p in ps])
    comparisons = tuple(Comparison(claimed, r, tuple(map(float, d)), float(pc), float(pr), bootstrap_interval(d))
                        for r, d, pc, pr in zip(rivals, diffs, p_claimed, p_reverse))
    outcomes = [c.outcome for c in comparisons]
    verdict = (REPRODUCED if all(o == REPRODUCED for o in outcomes) else
               CONTRADICTED if any(o == CONTRADICTED for o in outcomes) else INCONCLUSIVE)
    sign = "" if larger else " (smaller is better: differences are rival - claimed)"
    per_seed = "; ".join(f"{arm}: " + ", ".join(f"{v:.{digits}f}" for v in values[arm]) for arm in (claimed, *rivals))
    return Decision(verdict, "; ".join(c.text(digits) for c in comparisons) + sign, len(a), comparisons,
                    per_seed=per_seed, tests=len(rivals))


def share(hits: Sequence[bool], confidence: float = CONFIDENCE) -> Decision:
    """Does a claim hold in most seeds? ``hits``: per seed, whether it held there."""
    hits = [bool(h) for h in hits]
    k, n = sum(hits), len(hits)
    if n == 0:
        return Decision(INCONCLUSIVE, "no seeds", 0, share=(0, 0))
    above = float(stats.binomtest(k, n, 0.5, alternative="greater").pvalue)
    below = float(stats.binomtest(k, n, 0.5, alternative="less").pvalue)
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=confidence, method="exact")
    verdict = REPRODUCED if above < ALPHA else CONTRADICTED if below < ALPHA else INCONCLUSIVE
    text = (f"{k} of {n} seeds ({k / n:.0%}, {confidence:.0%} interval {ci.low:.0%}-{ci.high:.0%}); "
            f"p = {above:.3f} for most seeds, {below:.3f} for few")
    return Decision(verdict, text, n, share=(k, n), per_seed=", ".join("yes" if h else "no" for h in hits))


def combine(parts: Sequence[Decision]) -> str:
    """A claim of several parts: all reproduced -> reproduced; all contradicted -> contradicted;
    all inconclusive -> inconclusive; a split -> partly."""
    verdicts = {p.verdict for p in parts}
    return verdicts.pop() if len(verdicts) == 1 else PARTLY


def seeds_needed(decision: Decision, max_seeds: int = MAX_SEEDS, power: float = 0.8, trials: int = 400,
                 seed: int = 0) -> int | None:
    """For an inconclusive decision: the fewest seeds at which resampling the observed per-seed
    values (the effect as observed) decides it, one way or the other, in ``power`` of the trials
    (for a share, exactly: binomial at the observed share); None when even ``max_seeds`` would not
    (or there is no effect to detect). A decided verdict: its own seeds."""
    if decision.verdict != INCONCLUSIVE:
        return decision.seeds
    rng = np.random.default_rng(seed)
    if decision.share is not None:
        k, n = decision.share
        if n == 0 or 2 * k == n:
            return None
        for m in range(n + 1, max_seeds + 1):
            x = np.arange(m + 1)
            # the counts the exact one-sided tests decide: P(X >= x) or P(X <= x) below ALPHA at one half
            decides = (stats.binom.sf(x - 1, m, 0.5) < ALPHA) | (stats.binom.cdf(x, m, 0.5) < ALPHA)
            if stats.binom.pmf(x, m, k / n)[decides].sum() >= power:  # exact, no resampling needed
                return m
        return None
    diffs = np.array([c.differences for c in decision.comparisons], dtype=float)  # (comparisons, seeds)
    if diffs.size == 0 or not np.any(diffs.mean(axis=1)):
        return None
    for m in range(decision.seeds + 1, max_seeds + 1):
        picks = rng.integers(0, diffs.shape[1], size=(trials, m))  # the same seeds for every comparison: paired
        sample = diffs[:, picks]  # (comparisons, trials, m)
        claimed, reverse = _holm_rows(_t_p(sample, greater=True)), _holm_rows(_t_p(sample, greater=False))
        decided = (claimed < ALPHA).all(axis=0) | (reverse < ALPHA).any(axis=0)
        if decided.mean() >= power:
            return m
    return None


def _t_p(sample: np.ndarray, greater: bool) -> np.ndarray:
    """``one_sided_p`` over the last axis of ``sample``, vectorised (constant rows decided by sign)."""
    n = sample.shape[-1]
    mean, sd = sample.mean(axis=-1), sample.std(axis=-1, ddof=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(sd > 0, mean / (sd / np.sqrt(n)), np.sign(mean) * np.inf)
    p = stats.t.sf(t if greater else -t, df=n - 1)
    return np.where(np.isnan(t), 1.0, p)


def _holm_rows(p: np.ndarray) -> np.ndarray:
    """``holm`` along axis 0 (comparisons) for every column (trial) at once."""
    m = p.shape[0]
    order = np.argsort(p, axis=0)
    ranked = np.take_along_axis(p, order, axis=0) * (m - np.arange(m))[:, None]
    ranked = np.minimum(1.0, np.maximum.accumulate(ranked, axis=0))
    out = np.empty_like(p)
    np.put_along_axis(out, order, ranked, axis=0)
    return out


__all__ = ["ALPHA", "CONFIDENCE", "CONTRADICTED", "Comparison", "Decision", "INCONCLUSIVE", "PARTLY", "REPRODUCED",
           "bootstrap_interval", "combine", "compare", "holm", "one_sided_p", "seeds_needed", "share"]
