"""The verdict rule's elementary tests (``renaissance.analysis.stat_tests``) against references computed here:
scipy's own t-test and t-interval, the sign-flip test by enumeration, Holm by hand, the edge cases."""
import itertools

import numpy as np
import pytest
from scipy import stats

from renaissance.analysis import stat_tests as st

RNG = np.random.default_rng(3)
SAMPLES = [RNG.normal(loc, scale, n) for loc, scale, n in ((0.3, 1.0, 5), (-1.0, 2.0, 8), (0.0, 0.5, 16), (2.0, 3.0, 3))]


@pytest.mark.parametrize("d", SAMPLES)
@pytest.mark.parametrize("null", [0.0, 0.25, -1.0])
def test_one_sided_p_is_scipys_t_test_on_each_side(d, null):
    greater, less = st.one_sided_p(d, null)
    assert greater == pytest.approx(stats.ttest_1samp(d, null, alternative="greater").pvalue, rel=1e-12)
    assert less == pytest.approx(stats.ttest_1samp(d, null, alternative="less").pvalue, rel=1e-12)
    assert greater + less == pytest.approx(1.0)


def test_one_sided_p_edge_cases():
    assert st.one_sided_p([1.0]) == (1.0, 1.0) and st.one_sided_p([]) == (1.0, 1.0)
    assert st.one_sided_p([1.0, float("nan"), 2.0]) == (1.0, 1.0)
    assert st.one_sided_p([2.0, 2.0, 2.0]) == (0.0, 1.0)  # all equal, above the null: no t to divide by
    assert st.one_sided_p([-2.0, -2.0]) == (1.0, 0.0)
    assert st.one_sided_p([0.5, 0.5], null=0.5) == (1.0, 1.0)
    assert st.one_sided_p([1, 2, 3]) == st.one_sided_p([1.0, 2.0, 3.0])  # ints are numbers like any other


def _sign_flip_by_enumeration(d):
    d = np.asarray(d, dtype=float)
    means = [np.mean(np.array(signs) * d) for signs in itertools.product([-1, 1], repeat=len(d))]
    observed = d.mean()
    return np.mean([m >= observed - 1e-12 for m in means]), np.mean([m <= observed + 1e-12 for m in means])


@pytest.mark.parametrize("d", [[1.0, 2.0, -0.5, 3.0, 0.7], [0.1, -0.2, 0.3, -0.4, 0.5, -0.6], [1.0, 1.0, 1.0, 1.0, 1.0],
                               [0.0, 0.0, 1.0, -1.0]])
def test_the_sign_flip_p_is_the_share_of_sign_patterns(d):
    assert st.sign_flip_p(d) == pytest.approx(_sign_flip_by_enumeration(d))


def test_the_sign_flip_p_beyond_exact_enumeration_is_sampled_and_close():
    d = np.arange(1.0, 19.0)  # 18 positive values: every flip lowers the mean
    claimed, reverse = st.sign_flip_p(d)
    assert claimed < 1e-4 and reverse == 1.0
    mixed = np.array([1.0, -1.0] * 9) + 0.05 * np.arange(18)
    exact = _sign_flip_by_enumeration(mixed[:16])
    sampled = st.sign_flip_p(mixed[:16]), st.sign_flip_p(mixed)
    assert sampled[0] == pytest.approx(exact)
    assert 0.0 < sampled[1][0] < 1.0 and sampled[1][0] + sampled[1][1] == pytest.approx(1.0, abs=0.02)
    assert st.sign_flip_p(mixed) == st.sign_flip_p(mixed)  # seeded: the same data, the same p
    assert st.sign_flip_p([1.0]) == (1.0, 1.0) and st.sign_flip_p([1.0, float("inf")]) == (1.0, 1.0)


def test_holm_adjusts_by_hand_and_caps_at_one():
    assert st.holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert st.holm([0.5, 0.6]) == pytest.approx([1.0, 1.0])
    assert st.holm([0.02]) == pytest.approx([0.02])
    assert st.holm([0.04, 0.001, 0.02, 0.3]) == pytest.approx([0.08, 0.004, 0.06, 0.3])  # step-down keeps the order
    assert st.holm([1, 0]) == pytest.approx([1.0, 0.0])


def test_holm_levels_stop_at_the_first_failure():
    assert st.holm_levels([0.001, 0.2, 0.3], 0.05) == pytest.approx([0.05 / 3, 0.025, 0.025])
    assert st.holm_levels([0.3, 0.001], 0.1) == pytest.approx([0.1, 0.05])
    assert st.holm_levels([0.5], 0.05) == pytest.approx([0.05])


def test_holm_where_adjusts_only_the_p_values_that_exist():
    assert st.holm_where([None, 0.01, None, 0.02]) == pytest.approx([1.0, 0.02, 1.0, 0.02])
    assert st.holm_where([None]) == pytest.approx([1.0])


@pytest.mark.parametrize("d", SAMPLES)
@pytest.mark.parametrize("confidence", [0.9, 0.95, 0.975])
def test_the_t_interval_is_scipys(d, confidence):
    expected = stats.t.interval(confidence, len(d) - 1, loc=d.mean(), scale=stats.sem(d))
    assert st.t_interval(d, confidence) == pytest.approx(expected, rel=1e-12)
    assert st.t_interval(d) == pytest.approx(stats.t.interval(st.CONFIDENCE, len(d) - 1, loc=d.mean(), scale=stats.sem(d)))


def test_the_t_interval_of_one_value_is_undefined():
    lo, hi = st.t_interval([3.0])
    assert np.isnan(lo) and np.isnan(hi)


def test_bimodal_names_the_groups_and_the_gap():
    text = st.bimodal([0.0, 0.1, 0.2, 10.0, 10.1], digits=1)
    assert text.startswith("bimodal: 3 and 2 seeds split by a gap of 9.8,")
    assert st.bimodal([0.0, 0.1, 10.0, 10.1, 10.2, 10.3]).startswith("bimodal: 2 and 4 seeds split by a gap of 9.90")
    assert st.bimodal([0.0, 1.0, 2.0, 3.0, 4.0]) is None  # evenly spread
    assert st.bimodal([0.0, 10.0, 10.1, 10.2, 10.3]) is None  # one seed is not a group
    assert st.bimodal([0.0, 0.1, 10.0]) is None  # fewer than four values
    assert st.bimodal([0.0, 0.1, 1.0, 1.1]) is not None  # a gap of 0.9 is more than 3 times the groups' range, 0.1
    assert st.bimodal([0.0, 0.25, 1.0, 1.25]) is None  # a gap of 0.75 is exactly 3 times 0.25: not more
    assert st.bimodal([0.0, 0.1, float("nan"), 10.0, 10.1]) is None


def test_holm_levels_fail_a_p_exactly_at_its_level():
    # 0.025 is exactly 0.05 / 2: a p equal to its level does not pass (the test is p < level)
    assert st.holm_levels([0.5, 0.025], 0.05) == pytest.approx([0.025, 0.025])
    assert st.holm_levels([0.02, 0.02], 0.05) == pytest.approx([0.025, 0.05])  # ties: in the order given


def test_bimodal_refuses_non_finite_values_wherever_they_sort():
    assert st.bimodal([0.0, 0.1, 10.0, 10.1, float("nan"), float("nan")]) is None
    assert st.bimodal([float("inf"), 0.0, 0.1, 10.0, 10.1]) is None


def test_holm_caps_adjusted_p_values_above_one():
    assert st.holm([0.6, 0.7]) == pytest.approx([1.0, 1.0])  # 2 x 0.6 = 1.2 is capped


def test_two_values_are_enough_for_an_interval_and_a_sign_flip():
    lo, hi = st.t_interval([1.0, 3.0])
    assert np.isfinite(lo) and np.isfinite(hi) and lo < 2.0 < hi
    assert st.sign_flip_p([1.0, 2.0]) == (0.25, 1.0)  # four patterns; only the observed one is as high


def test_the_sampled_sign_flip_p_is_the_seeded_sampling_itself():
    d = np.array([1.0, -1.0] * 9) + 0.05 * np.arange(18)
    signs = np.random.default_rng(0).choice([-1, 1], size=(200_000, 18))
    means = (signs * d).mean(axis=1)
    tol = 1e-12 * max(1.0, float(np.abs(d).max()))
    assert st.sign_flip_p(d) == (float(np.mean(means >= d.mean() - tol)), float(np.mean(means <= d.mean() + tol)))


def test_bimodal_prints_two_decimals_by_default():
    assert ", split by" not in st.bimodal([0.0, 0.1, 10.0, 10.1, 10.2, 10.3])
    assert "split by a gap of 9.90, so" in st.bimodal([0.0, 0.1, 10.0, 10.1, 10.2, 10.3])
