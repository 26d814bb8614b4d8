"""The statistical tests the verdict rule is made of (``renaissance.analysis.verdicts``), on per-seed data:
one-sided paired t-tests against a null, the exact sign-flip test, Holm's step-down (p-values and
levels), t-intervals, and the check for a bimodal sample. Pure numpy and scipy."""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy import stats

ALPHA = 0.05
"""one-sided level of every test (Holm lowers it on union sides and across a family)"""
CONFIDENCE = 1 - 2 * ALPHA
"""level of the reported two-sided intervals: each end a one-sided 1 - ALPHA bound"""
SIGN_FLIP_EXACT = 16
"""up to this many seeds the sign-flip p enumerates every sign pattern; beyond, 200,000 draws"""
SPLIT = 3.0
"""``bimodal``: a gap this many times the larger group's range splits the values in two"""


def one_sided_p(d: np.ndarray, null: float = 0.0) -> tuple[float, float]:
    """One-sided one-sample t-test p-values of ``d`` against ``null``: (mean > null, mean < null).

    Fewer than two finite values decide nothing (1, 1). Values that are all equal decide by
    their side of ``null`` alone (a t statistic would divide by zero)."""
    d = np.asarray(d, dtype=float)
    if len(d) < 2 or not np.isfinite(d).all():
        return 1.0, 1.0
    if np.ptp(d) == 0:
        return (0.0, 1.0) if d[0] > null else (1.0, 0.0) if d[0] < null else (1.0, 1.0)
    greater = float(stats.ttest_1samp(d, null, alternative="greater").pvalue)
    less = float(stats.ttest_1samp(d, null, alternative="less").pvalue)
    return greater, less


def sign_flip_p(d: np.ndarray) -> tuple[float, float]:
    """Exact paired sign-flip (randomisation) test of ``d``: (mean > 0, mean < 0). Under the null
    that the arms are exchangeable within a seed, every sign pattern is equally likely; p is the
    share of patterns whose mean is at least (at most) the observed one. At 5 seeds its smallest
    value is 1/32."""
    d = np.asarray(d, dtype=float)
    n = len(d)
    if n < 2 or not np.isfinite(d).all():
        return 1.0, 1.0
    if n <= SIGN_FLIP_EXACT:
        signs = ((np.arange(2 ** n)[:, None] >> np.arange(n)) & 1) * 2 - 1
    else:
        signs = np.random.default_rng(0).choice([-1, 1], size=(200_000, n))
    means = (signs * d).mean(axis=1)
    observed, tol = d.mean(), 1e-12 * max(1.0, float(np.abs(d).max()))
    return float(np.mean(means >= observed - tol)), float(np.mean(means <= observed + tol))


def holm(p: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjusted p-values (each compared with the level as it is)."""
    p = np.asarray(p, dtype=float)
    order = np.argsort(p, kind="stable")
    m = len(p)
    adjusted = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, (m - rank) * p[i])
        adjusted[i] = min(1.0, running)
    return adjusted


def holm_levels(p: Sequence[float], alpha: float = ALPHA) -> np.ndarray:
    """The level Holm's step-down compares each p-value with: ``alpha / (m - rank)`` up to the
    first p that fails; from there on, that failing level, which none of the rest can pass."""
    p = np.asarray(p, dtype=float)
    m = len(p)
    levels = np.empty(m)
    order = np.argsort(p, kind="stable")
    stopped = None
    for rank, i in enumerate(order):
        level = alpha / (m - rank)
        if stopped is None and not p[i] < level:
            stopped = level
        levels[i] = level if stopped is None else stopped
    return levels


def t_interval(d: np.ndarray, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Two-sided t-interval of the mean of ``d`` (NaN for fewer than two values)."""
    d = np.asarray(d, dtype=float)
    if len(d) < 2:
        return float("nan"), float("nan")
    half = stats.t.ppf((1 + confidence) / 2, len(d) - 1) * d.std(ddof=1) / np.sqrt(len(d))
    return float(d.mean() - half), float(d.mean() + half)


def bimodal(x: Sequence[float], digits: int = 2) -> str | None:
    """Do the values split into two groups of two or more, by a gap ``SPLIT`` times the larger
    group's range? The text says how, else None."""
    x = np.sort(np.asarray(x, dtype=float))
    if len(x) < 4 or not np.isfinite(x).all():
        return None
    gaps = np.diff(x)
    i = int(np.argmax(gaps))
    low, high = x[:i + 1], x[i + 1:]
    if min(len(low), len(high)) < 2 or gaps[i] <= SPLIT * max(np.ptp(low), np.ptp(high)):
        return None
    return (f"bimodal: {len(low)} and {len(high)} seeds split by a gap of {gaps[i]:.{digits}f}, "
            f"so the mean is of a mixture and the t-test's normality is doubtful (the sign-flip p is the check)")


def holm_where(p: Sequence[float | None]) -> np.ndarray:
    """Holm over the p-values that exist; 1 where there is none."""
    out = np.ones(len(p))
    where = [i for i, x in enumerate(p) if x is not None]
    if where:
        out[where] = holm([p[i] for i in where])
    return out


__all__ = ["ALPHA", "CONFIDENCE", "SIGN_FLIP_EXACT", "SPLIT", "bimodal", "holm", "holm_levels", "holm_where", "one_sided_p",
           "sign_flip_p", "t_interval"]
