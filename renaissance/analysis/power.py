"""Design-stage power: how many seeds a test needs to detect a stated effect.

The effect is never the one observed: it is a margin fixed in advance (the paper's own margin of
the fused agent over a rival, or the task's declared practical margin), and the spread is the
between-seed standard deviation of the paired differences, the one thing a pilot is good for.
For a share, the alternative is a declared share (``SHARE_ALTERNATIVE``).

``paired_t_power`` is exact (the noncentral t); ``share_power`` is exact (the binomial).
"""
from __future__ import annotations

import numpy as np
from scipy import stats

POWER = 0.8
"""the power a design aims for"""
MAX_SEEDS = 20
"""a design looks no further (the pre-registration's cap)"""
SHARE_ALTERNATIVE = 0.9
"""a statement that "holds" in a design holds in this share of seeds (one failure in ten)"""
SD_CONFIDENCE = 0.8
"""a design plans from the one-sided upper bound of the pilot's SD at this confidence (``sd_upper``)"""
EXPLORATORY_BELOW = 0.5
"""a test whose planned power is below this is declared exploratory before any data, not primary"""


def sd_upper(sd: float, n: int, confidence: float = SD_CONFIDENCE) -> float:
    """The one-sided upper ``confidence`` bound of a standard deviation estimated as ``sd`` from ``n``
    values (chi-square with ``n - 1`` degrees of freedom): ``sd * sqrt((n - 1) / chi2.ppf(1 - confidence, n - 1))``.

    Why: a 5-value SD falls below half the true SD with probability 0.09 (``sd_below_share``), and a
    plan that takes it at its word is underpowered by as much; planning from this bound, the true SD
    exceeds the planned one with probability ``1 - confidence`` only."""
    if n < 2:
        raise ValueError(f"an SD's bound needs two values or more, got {n}")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence!r}")
    return float(sd * np.sqrt((n - 1) / stats.chi2.ppf(1 - confidence, n - 1)))


def sd_below_share(n: int, fraction: float) -> float:
    """The probability that an SD estimated from ``n`` normal values is below ``fraction`` of the true SD."""
    return float(stats.chi2.cdf((n - 1) * fraction ** 2, n - 1))


def paired_t_power(n: int, sd: float, effect: float, alpha: float) -> float:
    """Power of the one-sided paired t-test at level ``alpha`` with ``n`` seeds to detect a mean
    difference ``effect`` (> 0) when the differences have standard deviation ``sd``."""
    if n < 2:
        return 0.0
    if sd <= 0:
        return 1.0 if effect > 0 else 0.0
    df = n - 1
    critical = stats.t.ppf(1 - alpha, df)
    return float(stats.nct.sf(critical, df, effect * np.sqrt(n) / sd))


def paired_t_seeds(sd: float, effect: float, alpha: float, power: float = POWER,
                   max_seeds: int = MAX_SEEDS) -> int | None:
    """The fewest seeds (two or more) at which ``paired_t_power`` reaches ``power``; None beyond ``max_seeds``."""
    if not effect > 0 or not np.isfinite(sd):
        return None
    for n in range(2, max_seeds + 1):
        if paired_t_power(n, sd, effect, alpha) >= power:
            return n
    return None


def share_power(n: int, share: float, alpha: float) -> float:
    """Power of the exact one-sided binomial test against one half (level ``alpha``) with ``n``
    seeds when the statement holds with probability ``share``."""
    k = np.arange(n + 1)
    rejects = stats.binom.sf(k - 1, n, 0.5) < alpha  # P(X >= k) at one half
    return float(stats.binom.pmf(k, n, share)[rejects].sum())


def share_seeds(share: float, alpha: float, power: float = POWER, max_seeds: int = MAX_SEEDS) -> int | None:
    """The fewest seeds at which ``share_power`` reaches ``power``; None beyond ``max_seeds``."""
    for n in range(1, max_seeds + 1):
        if share_power(n, share, alpha) >= power:
            return n
    return None


__all__ = ["EXPLORATORY_BELOW", "MAX_SEEDS", "POWER", "SD_CONFIDENCE", "SHARE_ALTERNATIVE", "sd_below_share", "sd_upper", "paired_t_power", "paired_t_seeds", "share_power", "share_seeds"]
