"""Design-stage power (``renaissance.analysis.power``) against references computed here: the noncentral t by
Monte Carlo, the binomial by enumeration, the chi-square bound by its definition, and the edge cases."""
import numpy as np
import pytest
from scipy import stats

from renaissance.analysis import power


def test_paired_t_power_matches_a_simulation_of_the_test():
    rng = np.random.default_rng(0)
    n, sd, effect, alpha = 8, 2.0, 1.5, 0.0125
    d = rng.normal(effect, sd, size=(40_000, n))
    t = d.mean(axis=1) / (d.std(axis=1, ddof=1) / np.sqrt(n))
    simulated = np.mean(t > stats.t.ppf(1 - alpha, n - 1))
    assert power.paired_t_power(n, sd, effect, alpha) == pytest.approx(simulated, abs=0.01)


def test_paired_t_power_edge_cases():
    assert power.paired_t_power(1, 1.0, 1.0, 0.05) == 0.0  # one seed decides nothing
    assert power.paired_t_power(5, 0.0, 1.0, 0.05) == 1.0  # no spread: any positive effect is seen
    assert power.paired_t_power(5, 0.0, 0.0, 0.05) == 0.0
    assert power.paired_t_power(5, 1.0, 0.0, 0.05) == pytest.approx(0.05)  # no effect: the level itself
    assert power.paired_t_power(10, 1.0, 1.0, 0.05) > power.paired_t_power(5, 1.0, 1.0, 0.05)


def test_paired_t_seeds_is_the_first_count_that_reaches_the_power():
    sd, effect, alpha = 2.0, 2.0, 0.0125
    n = power.paired_t_seeds(sd, effect, alpha)
    assert power.paired_t_power(n, sd, effect, alpha) >= power.POWER > power.paired_t_power(n - 1, sd, effect, alpha)
    assert power.paired_t_seeds(sd, effect, alpha, power=0.5) < n
    assert power.paired_t_seeds(30.0, 1.0, alpha) is None  # beyond the cap
    assert power.paired_t_seeds(30.0, 1.0, alpha, max_seeds=10_000) > power.MAX_SEEDS
    assert power.paired_t_seeds(sd, 0.0, alpha) is None and power.paired_t_seeds(sd, -1.0, alpha) is None
    assert power.paired_t_seeds(float("nan"), 1.0, alpha) is None
    assert power.paired_t_seeds(0.0, 1.0, alpha) == 2  # the fewest seeds a t-test takes


def _share_power_by_hand(n, share, alpha):
    out = 0.0
    for k in range(n + 1):
        p_at_half = sum(stats.binom.pmf(j, n, 0.5) for j in range(k, n + 1))  # P(X >= k) at one half
        if p_at_half < alpha:
            out += stats.binom.pmf(k, n, share)
    return out


@pytest.mark.parametrize("n, share, alpha", [(5, 0.9, 0.05), (16, 0.9, 0.0125), (10, 0.7, 0.025), (1, 0.9, 0.05)])
def test_share_power_is_the_binomial_by_enumeration(n, share, alpha):
    assert power.share_power(n, share, alpha) == pytest.approx(_share_power_by_hand(n, share, alpha), abs=1e-12)


def test_share_seeds_is_the_first_count_that_reaches_the_power():
    n = power.share_seeds(0.9, 0.0125)
    assert power.share_power(n, 0.9, 0.0125) >= power.POWER > max(power.share_power(k, 0.9, 0.0125) for k in range(1, n))
    assert power.share_seeds(0.55, 0.0125) is None  # beyond the cap
    assert power.share_seeds(0.9, 0.0125, power=0.5) <= n


def test_the_sd_bound_is_the_chi_square_quantile_and_errs_high():
    sd, n = 2.0, 5
    bound = power.sd_upper(sd, n, 0.8)
    assert bound == pytest.approx(sd * np.sqrt((n - 1) / stats.chi2.ppf(0.2, n - 1)))
    assert bound > sd and power.sd_upper(sd, n, 0.95) > bound and power.sd_upper(sd, 50, 0.8) < bound
    rng = np.random.default_rng(1)  # in 80 % of 5-seed samples the true SD (1) is below the bound
    covered = np.mean([power.sd_upper(rng.normal(0, 1, 5).std(ddof=1), 5) >= 1.0 for _ in range(20_000)])
    assert covered == pytest.approx(0.8, abs=0.01)
    with pytest.raises(ValueError, match="two values or more"):
        power.sd_upper(1.0, 1)
    with pytest.raises(ValueError, match="confidence must lie in"):
        power.sd_upper(1.0, 5, 1.0)


def test_a_five_seed_sd_is_below_half_the_true_one_with_probability_0_09():
    assert power.sd_below_share(5, 0.5) == pytest.approx(0.0902, abs=1e-4)
    rng = np.random.default_rng(2)
    simulated = np.mean(rng.normal(0, 1, (50_000, 5)).std(axis=1, ddof=1) < 0.5)
    assert power.sd_below_share(5, 0.5) == pytest.approx(simulated, abs=0.005)


def test_the_seed_searches_start_where_a_test_can_run_and_stop_at_the_cap():
    alpha = 0.0125
    assert power.paired_t_seeds(1.0, 1.0, alpha, power=0.0) == 2  # the first count a t-test takes, not 0
    assert power.paired_t_seeds(1.0, -1.0, alpha, power=0.0) is None  # no positive effect: no count
    assert power.paired_t_seeds(1.0, 0.0, alpha, power=0.01) is None  # an effect of 0 is not one
    assert power.paired_t_seeds(0.0, 1.0, alpha, power=1.0) == 2  # power 1 reached exactly
    need = power.paired_t_seeds(2.0, 1.0, alpha, max_seeds=1000)
    assert power.paired_t_seeds(2.0, 1.0, alpha, max_seeds=need) == need
    assert power.paired_t_seeds(2.0, 1.0, alpha, max_seeds=need - 1) is None
    assert power.share_seeds(0.9, 0.05, power=0.0) == 1
    assert power.share_seeds(0.9, 0.6) == 1  # one seed: P(X >= 1) = 0.5 < 0.6 rejects, power 0.9
    assert power.share_seeds(1.0, 0.05, power=1.0) == 5  # 1/32 < 0.05: the first count that can reject
    need = power.share_seeds(0.9, 0.0125, max_seeds=1000)
    assert power.share_seeds(0.9, 0.0125, max_seeds=need) == need
    assert power.share_seeds(0.9, 0.0125, max_seeds=need - 1) is None
    assert power.share_power(1, 0.9, 0.5) == 0.0  # P(X >= 1) = 0.5 is not below 0.5
    assert power.sd_upper(1.0, 2) > 1.0  # two values are enough
    with pytest.raises(ValueError, match="confidence must lie in"):
        power.sd_upper(1.0, 5, 0.0)
