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


__all__ = ["MAX_SEEDS", "POWER", "SHARE_ALTERNATIVE", "paired_t_power", "paired_t_seeds", "share_power", "share_seeds"]
