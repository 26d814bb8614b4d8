"""The verdict rule: every outcome is reachable on synthetic per-seed data, and each test is the stated one."""
import numpy as np
import pytest
from scipy import stats

from renaissance.analysis import power, stat_tests
from renaissance.analysis import verdicts as v

AHEAD = {"fused": [10.0, 11.0, 12.0, 10.5, 11.5], "new": [1.0, 2.0, 1.5, 0.5, 1.2], "naive": [3.0, 2.0, 4.0, 3.5, 2.5]}


def test_every_outcome_of_a_comparative_claim_is_reachable():
    assert v.compare(AHEAD, "fused", ["new", "naive"]).verdict == v.REPRODUCED
    behind = {**AHEAD, "naive": [20.0, 21.0, 22.0, 20.5, 21.5]}
    assert v.compare(behind, "fused", ["new", "naive"]).verdict == v.CONTRADICTED
    tied = {"fused": [1.0, 2.0, 3.0, 4.0, 5.0], "new": [2.0, 1.0, 4.0, 3.0, 5.5]}
    assert v.compare(tied, "fused", ["new"]).verdict == v.INCONCLUSIVE
    # a claim about the smallest value: lower is the claimed order
    assert v.compare(AHEAD, "new", ["fused", "naive"], larger=False).verdict == v.REPRODUCED


def test_comparisons_are_paired_by_seed():
    # seeds differ wildly, but in every seed fused is a little above new: paired, that is decisive
    base = np.array([1.0, 100.0, 1000.0, 10.0, 5000.0])
    values = {"fused": base + 1.0 + np.array([0.0, 0.1, 0.2, 0.05, 0.15]), "new": base}
    d = v.compare(values, "fused", ["new"])
    assert d.verdict == v.REPRODUCED and d.seeds == 5
    assert "fused - new: +1.10" in d.statistic and "fused: " in d.per_seed


def test_every_rival_is_intersection_union_where_holm_would_not_reproduce():
    # four rivals, each at one-sided p of about 0.02: each holds at 0.05, so all four hold (Berger
    # 1982), though Holm over four would ask 0.0125 of the smallest
    d = np.array([1.0, 2.2, -0.4, 1.6, 0.2]) * 0.75 + 0.3
    p = stat_tests.one_sided_p(d)[0]
    assert p < stat_tests.ALPHA < 4 * p and not (stat_tests.holm([p] * 4) < stat_tests.ALPHA).any()
    values = {"fused": list(d), **{f"r{i}": [0.0] * 5 for i in range(4)}}
    assert v.compare(values, "fused", ["r0", "r1", "r2", "r3"]).verdict == v.REPRODUCED


def test_the_reverse_side_is_a_union_and_holm_corrected():
    # one rival above the fused arm at p ~ 0.02: alone, contradicted; among four, not at Holm's 0.0125
    d = -(np.array([1.0, 2.2, -0.4, 1.6, 0.2]) * 0.75 + 0.3)
    one = {"fused": list(d), "r0": [0.0] * 5}
    assert v.compare(one, "fused", ["r0"]).verdict == v.CONTRADICTED
    four = {**one, **{f"r{i}": [-5.0, -6.0, -5.5, -5.2, -5.8] for i in range(1, 4)}}
    assert v.compare(four, "fused", ["r0", "r1", "r2", "r3"]).verdict == v.INCONCLUSIVE
    assert np.allclose(stat_tests.holm([0.01, 0.04, 0.03]), [0.03, 0.06, 0.06])


def test_identical_arms_are_not_testable():
    same = {"fused": [1.0, 2.0, 3.0, 4.0, 5.0], "naive": [1.0, 2.0, 3.0, 4.0, 5.0]}
    d = v.compare(same, "fused", ["naive"], equivalence=0.5)
    assert d.verdict == v.NOT_TESTABLE and "identical arms" in d.statistic
    # one identical rival among others: the claim can never be reproduced
    assert v.compare({**same, "new": [0.0] * 5}, "fused", ["new", "naive"]).verdict == v.NOT_TESTABLE


def test_a_count_equal_in_every_seed_is_not_identical_arms_when_the_caller_says_they_differ():
    # two different agents that both walk in none of their episodes: d = 0 in every seed, but more
    # seeds could order them, so the claim is undecided, not "not testable"
    never = {"fused": [0.0] * 5, "new": [0.0] * 5, "original": [0.0, 0.0, 1.0, 0.0, 0.0]}
    d = v.compare(never, "fused", ["new", "original"], same_agents={"new": False, "original": False})
    assert d.verdict == v.INCONCLUSIVE and "identical" not in d.statistic and "different agents" in d.statistic
    assert v.compare(never, "fused", ["new"], same_agents={"new": True}).verdict == v.NOT_TESTABLE
    assert v.compare(never, "fused", ["new"]).verdict == v.NOT_TESTABLE  # left out: d = 0 says so


def test_tost_within_the_practical_margin_is_equivalent():
    close = {"fused": [5.0, 6.0, 7.0, 8.0, 9.0], "naive": [5.1, 5.9, 7.05, 7.9, 9.1]}
    assert v.compare(close, "fused", ["naive"], equivalence=0.5).verdict == v.EQUIVALENT
    assert v.compare(close, "fused", ["naive"]).verdict == v.INCONCLUSIVE  # no margin declared: no test
    lo, hi = stat_tests.t_interval(np.subtract(close["fused"], close["naive"]))
    assert -0.5 < lo < hi < 0.5  # the 90 % interval inside the margin is TOST at 0.05
    wide = {"fused": [5.0, 6.0, 7.0, 8.0, 9.0], "naive": [3.0, 8.0, 6.0, 10.0, 8.0]}
    assert v.compare(wide, "fused", ["naive"], equivalence=0.5).verdict == v.INCONCLUSIVE
    with pytest.raises(ValueError, match="must be positive"):
        v.compare(close, "fused", ["naive"], equivalence=0.0)


def test_the_papers_margin_is_ruled_out_when_the_data_reject_it():
    # the fused arm is a little ahead, undecidedly, but nowhere near the paper's 500
    values = {"fused": [900.0, 720.0, 1010.0, 850.0, 640.0], "new": [880.0, 760.0, 950.0, 900.0, 610.0]}
    d = v.compare(values, "fused", ["new"], margins={"new": 500.0})
    assert d.verdict == v.MARGIN_RULED_OUT and "paper's margin +500.00: p = 0.000" in d.statistic
    assert v.compare(values, "fused", ["new"], margins={"new": 10.0}).verdict == v.INCONCLUSIVE
    # a margin the paper does not claim (zero or negative) is not tested
    assert v.compare(values, "fused", ["new"], margins={"new": -10.0}).tests[0].p_margin is None


def test_a_conjunctive_claim_with_a_contradicted_part_is_contradicted():
    yes, no, unsure = v.share([True] * 10), v.share([False] * 10), v.share([True, False] * 2)
    assert v.decide([yes, yes])[0] == v.REPRODUCED
    assert v.decide([no, no])[0] == v.CONTRADICTED
    assert v.decide([unsure])[0] == v.INCONCLUSIVE
    assert v.decide([yes, unsure])[0] == v.PARTLY
    # {reproduced, contradicted} and {inconclusive, contradicted, contradicted} are contradicted, not "partly"
    assert v.combine([v.REPRODUCED, v.CONTRADICTED]) == v.CONTRADICTED
    assert v.combine([v.INCONCLUSIVE, v.CONTRADICTED, v.CONTRADICTED]) == v.CONTRADICTED
    assert v.combine([v.INCONCLUSIVE, v.EQUIVALENT]) == v.EQUIVALENT


def test_a_family_lowers_the_levels_by_holms_step_down():
    assert np.allclose(stat_tests.holm_levels([0.01, 0.04, 0.03]), [0.05 / 3, 0.05 / 2, 0.05 / 2])  # stops at 0.03 >= 0.025
    assert np.allclose(stat_tests.holm_levels([0.001, 0.02, 0.03]), [0.05 / 3, 0.05 / 2, 0.05])
    strong = v.compare(AHEAD, "fused", ["new"])
    faint = v.compare({"fused": list(np.array([1.0, 2.2, -0.4, 1.6, 0.2]) * 0.75 + 0.15), "new": [0.0] * 5}, "fused",
                      ["new"])
    assert faint.verdict == v.REPRODUCED  # p ~ 0.037 alone
    # a family of three: the strong claim passes Holm's first step, the two faint ones fail its second
    levels = v.family_levels([v.claim_p([strong]), v.claim_p([faint]), v.claim_p([faint])])
    assert v.decide([strong], levels[0])[0] == v.REPRODUCED
    assert levels[1].claimed == levels[2].claimed == pytest.approx(0.05 / 2)
    assert v.decide([faint], levels[1])[0] == v.INCONCLUSIVE


def test_the_sign_flip_p_is_exact():
    assert stat_tests.sign_flip_p([1.0, 2.0, 3.0, 4.0, 5.0]) == (1 / 32, 1.0)
    assert stat_tests.sign_flip_p([1.0, 2.0, 3.0, 4.0, -0.5])[0] == pytest.approx(2 / 32)  # flipping the 0.5 alone ties it
    d = v.compare(AHEAD, "fused", ["new"])
    assert d.tests[0].p_sign_flip[0] == pytest.approx(1 / 32) and "sign-flip p = 0.031" in d.statistic


def test_intervals_agree_with_the_one_sided_tests():
    rng = np.random.default_rng(1)
    for _ in range(200):
        d = rng.normal(0.5, 1.0, size=5)
        lo, hi = stat_tests.t_interval(d)
        greater, less = stat_tests.one_sided_p(d)
        assert (lo > 0) == (greater < stat_tests.ALPHA) and (hi < 0) == (less < stat_tests.ALPHA)
    assert stat_tests.CONFIDENCE == pytest.approx(0.90)


def test_share_bounds_agree_with_the_binomial_tests():
    for n in (5, 12, 20):
        for k in range(n + 1):
            t = v.share([True] * k + [False] * (n - k)).tests[0]
            lower, upper = t.bounds
            assert (lower > 0.5) == (t.p_claimed < stat_tests.ALPHA) and (upper < 0.5) == (t.p_reverse < stat_tests.ALPHA)
    assert "5 of 5 seeds (100%; one-sided 95% bounds: at least 55%" in v.share([True] * 5).statistic
    assert v.share([True] * 4 + [False]).verdict == v.INCONCLUSIVE  # p = 6/32


def test_bimodal_differences_are_flagged():
    fetch = [-48.5, -46.6, 0.2, 0.1, 0.1]
    assert "2 and 3 seeds" in stat_tests.bimodal(fetch) and "mixture" in stat_tests.bimodal(fetch)
    assert stat_tests.bimodal([1.0, 2.0, 3.0, 4.0, 5.0]) is None and stat_tests.bimodal([0.0] * 5) is None
    d = v.compare({"fused": fetch, "new": [0.0] * 5}, "fused", ["new"])
    assert "bimodal" in d.statistic


def test_design_power_is_the_noncentral_t_and_grows_with_the_effect():
    # sd 1, effect 1, one-sided 0.05: 80 % power needs 8 seeds (normal approximation: 6.2)
    assert power.paired_t_seeds(1.0, 1.0, 0.05) == 8
    assert power.paired_t_power(8, 1.0, 1.0, 0.05) >= 0.8 > power.paired_t_power(7, 1.0, 1.0, 0.05)
    assert power.paired_t_seeds(1.0, 0.7, 0.05) > 8 and power.paired_t_seeds(1.0, 0.1, 0.05) is None  # beyond 20
    # simulated power agrees with the formula
    rng = np.random.default_rng(0)
    d = rng.normal(1.0, 1.0, size=(20_000, 8))
    t = d.mean(axis=1) / (d.std(axis=1, ddof=1) / np.sqrt(8))
    assert np.mean(t > stats.t.ppf(0.95, 7)) == pytest.approx(power.paired_t_power(8, 1.0, 1.0, 0.05), abs=0.01)
    # 5 of 5 seeds is the only count that decides at 5: power 0.9^5 = 0.59; 7 of 8 decides, at 0.81
    assert power.share_power(5, 0.9, 0.05) == pytest.approx(0.9 ** 5) and power.share_seeds(0.9, 0.05) == 8
    assert power.share_seeds(0.9, 0.0125) > 5


def test_unpaired_values_are_refused():
    with pytest.raises(ValueError, match="must be paired"):
        v.compare({"a": [1.0, 2.0], "b": [1.0]}, "a", ["b"])
    with pytest.raises(ValueError, match="at least one rival"):
        v.compare({"a": [1.0, 2.0]}, "a", [])


def test_one_seed_prints_no_interval_and_decides_nothing():
    d = v.compare({"fused": [3.0], "new": [1.0]}, "fused", ["new"])
    assert d.verdict == v.INCONCLUSIVE and "one seed: no interval, no test" in d.statistic and "nan" not in d.statistic


def test_failures_are_decided_apart_by_an_exact_paired_test():
    # the rival fails in 9 seeds where the claimed arm succeeds, never the reverse: 9 of 9 discordant
    d = v.paired_failures([False] * 10, [True] * 9 + [False], "fused", "new")
    assert d.verdict == v.REPRODUCED and d.share == (9, 9) and "of the 9 seeds where one fails, it is new in 9" in d.per_seed
    assert v.paired_failures([True] * 3 + [False] * 7, [False] * 10).verdict == v.INCONCLUSIVE  # 0 of 3: p = 1/8
    assert v.paired_failures([True] * 5 + [False] * 5, [False] * 10).verdict == v.CONTRADICTED  # 0 of 5: p = 1/32
    same = v.paired_failures([True, False, True], [True, False, True])
    assert same.verdict == v.INCONCLUSIVE and "no seed tells them apart" in same.statistic


def _comparison(b: str, p_claimed: float, p_reverse: float, **kw) -> v.Comparison:
    """A comparison with stated p-values (what ``claim_p`` and the family read), nothing computed."""
    return v.Comparison("fused", b, (1.0, 2.0), p_claimed, p_reverse, (0.5, 0.5), (0.0, 1.0), **kw)


def test_a_claims_family_p_is_the_largest_claimed_p_and_the_smallest_adjusted_other():
    claim = [v.Decision((_comparison("new", 0.0005, 0.9, margin=1.0, p_margin=0.01),
                         _comparison("naive", 0.02, 0.3, margin=2.0, p_margin=0.2)), 2)]
    p = v.claim_p(claim)
    assert p["claimed"] == 0.02  # intersection-union: the claim is as weak as its weakest test
    assert p["reverse"] == pytest.approx(min(2 * 0.3, 0.9))  # Holm over the claim's two reverse p's, the smallest
    assert p["margin"] == pytest.approx(0.02) and p["equivalent"] == 1.0


def test_holm_over_a_family_of_multi_test_claims_by_hand():
    # claim A: two tests at claimed p 0.0005 and 0.02, so A's p is 0.02; B: one test at 0.001; C: 0.3.
    # Holm, by hand: B (0.001 < 0.05/3) first, A (0.02 < 0.05/2) second, C (0.3 >= 0.05) fails.
    a = [v.Decision((_comparison("new", 0.0005, 0.9), _comparison("naive", 0.02, 0.9)), 2)]
    b = [v.Decision((_comparison("new", 0.001, 0.9),), 2)]
    c = [v.Decision((_comparison("new", 0.3, 0.6),), 2)]
    levels = v.family_levels([v.claim_p(x) for x in (a, b, c)])
    assert [lv.claimed for lv in levels] == pytest.approx([0.05 / 2, 0.05 / 3, 0.05])
    assert v.decide(a, levels[0])[0] == v.REPRODUCED and v.decide(c, levels[2])[0] == v.INCONCLUSIVE


def test_a_claim_of_parts_takes_not_testable_before_equivalent_before_a_margin():
    assert v.combine([v.NOT_TESTABLE, v.EQUIVALENT]) == v.NOT_TESTABLE
    assert v.combine([v.EQUIVALENT, v.NOT_TESTABLE]) == v.NOT_TESTABLE
    assert v.combine([v.MARGIN_RULED_OUT, v.EQUIVALENT]) == v.EQUIVALENT
    assert v.combine([v.INCONCLUSIVE, v.MARGIN_RULED_OUT]) == v.MARGIN_RULED_OUT
    assert v.combine([v.REPRODUCED, v.INCONCLUSIVE]) == v.PARTLY and v.combine([v.REPRODUCED, v.CONTRADICTED]) == v.CONTRADICTED
    assert v.combine([]) == v.INCONCLUSIVE


def test_a_comparisons_text_says_every_number_it_rests_on():
    values = {"fused": [10.0, 11.0, 12.2, 9.8, 11.4], "new": [9.0, 10.5, 11.0, 10.0, 10.5]}  # d: 1, .5, 1.2, -.2, .9
    c = v.compare(values, "fused", ["new"], margins={"new": 2.0}, equivalence=3.0).tests[0]
    lo, hi = c.interval
    assert c.text() == (f"fused - new: +0.68 [{lo:+.2f}, {hi:+.2f}], t p = {c.p_claimed:.3f} (reverse {c.p_reverse:.3f}), "
                        f"sign-flip p = {c.p_sign_flip[0]:.3f}; paper's margin +2.00: p = {c.p_margin:.3f}; "
                        f"within ±3: p = {c.p_equivalent:.3f} (the t-test and the sign-flip test disagree at 0.05)")
    assert c.p_claimed < 0.05 <= c.p_sign_flip[0]  # why it says they disagree (5 seeds: 1/32 steps)
    two = v.compare({"a": [1.0, 2.0], "b": [0.0, 0.5]}, "a", ["b"]).tests[0]
    assert two.text().startswith("a - b: +1.25 [") and "one seed" not in two.text()  # two seeds have an interval
    one = v.compare({"a": [1.0], "b": [0.0]}, "a", ["b"]).tests[0]
    assert one.text() == "a - b: +1.00 (one seed: no interval, no test)"
    split = v.compare({"a": [0.0, 0.1, 0.2, 10.0, 10.1], "b": [0.0] * 5}, "a", ["b"], digits=1).tests[0]
    assert split.text(1).endswith("(bimodal: 3 and 2 seeds split by a gap of 9.8, so the mean is of a mixture and the "
                                 "t-test's normality is doubtful (the sign-flip p is the check))")
    agree = v.compare({"a": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], "b": [0.0] * 6}, "a", ["b"]).tests[0]
    assert "disagree" not in agree.text() and agree.p_claimed < 0.05 and agree.p_sign_flip[0] < 0.05


def test_compare_records_what_it_was_given():
    values = {"fused": [1.0, 2.0, 3.0], "new": [2.0, 2.5, 5.0]}
    d = v.compare(values, "fused", ["new"], larger=False, equivalence=0.5, digits=1)
    assert d.tests[0].differences == (1.0, 0.5, 2.0)  # rival - claimed, exactly
    assert d.larger is False and d.measure == "" and d.seeds == 3 and d.tests[0].equivalence == 0.5
    assert d.per_seed == "fused: 1.0, 2.0, 3.0; new: 2.0, 2.5, 5.0"
    assert v.compare(values, "fused", ["new"], measure="eval_after").measure == "eval_after"
    with pytest.raises(ValueError, match="^compare needs at least one rival$"):
        v.compare(values, "fused", [])
    ints = v.compare({"a": [1, 2, 4], "b": [0, 0, 0]}, "a", ["b"]).tests[0]
    assert ints.differences == (1.0, 2.0, 4.0) and all(isinstance(x, float) for x in ints.differences)


def test_a_share_records_its_seeds_and_says_yes_or_no():
    d = v.share([True, False, True])
    assert d.seeds == 3 and d.per_seed == "yes, no, yes" and d.share == (2, 3)
    t = d.tests[0]
    assert t.p_claimed == pytest.approx(stats.binom.sf(1, 3, 0.5)) and t.p_reverse == pytest.approx(stats.binom.cdf(2, 3, 0.5))
    one = v.share([True])
    assert one.seeds == 1 and one.share == (1, 1) and one.tests[0].p_claimed == pytest.approx(0.5)
    empty = v.share([])
    assert empty.tests == () and empty.seeds == 0
    assert v.ShareTest(0, 0, 1.0, 1.0).text() == "no seed tells them apart (the same outcome in every seed)"


def test_paired_failures_count_the_discordant_seeds_exactly():
    d = v.paired_failures([False, True, False, False], [True, False, True, True], "fused", "new")
    t = d.tests[0]
    assert (t.k, t.n, d.seeds) == (3, 4, 4)
    assert t.p_claimed == pytest.approx(stats.binom.sf(2, 4, 0.5)) and t.p_reverse == pytest.approx(stats.binom.cdf(3, 4, 0.5))
    assert d.per_seed == "fused fails in 1 of 4 seeds, new in 3; of the 4 seeds where one fails, it is new in 3"
    none = v.paired_failures([False, True], [False, True]).tests[0]
    assert (none.k, none.n, none.p_claimed, none.p_reverse) == (0, 0, 1.0, 1.0)
    assert v.paired_failures([True], [False]).per_seed.startswith("claimed fails in 1 of 1 seeds, rival in 0")
    with pytest.raises(ValueError, match=r"^'new' has 1 seeds, 'fused' has 2: values must be paired$"):
        v.paired_failures([True, False], [True], "fused", "new")


def test_a_claim_without_tests_decides_nothing_and_a_family_takes_its_alpha():
    assert v.claim_p([]) == {"claimed": 1.0, "reverse": 1.0, "equivalent": 1.0, "margin": 1.0}
    levels = v.family_levels([{"claimed": 0.01, "reverse": 1.0, "equivalent": 1.0, "margin": 1.0}] * 2, alpha=0.1)
    assert [lv.claimed for lv in levels] == pytest.approx([0.05, 0.1])


def test_a_margin_of_zero_is_no_margin_and_a_flagged_text_keeps_its_statistic():
    values = {"fused": [1.0, 2.0, 3.0], "new": [0.5, 1.0, 1.5]}
    assert v.compare(values, "fused", ["new"], margins={"new": 0.0}).tests[0].margin is None
    assert v.compare(values, "fused", ["new"], margins={"new": 0.5}).tests[0].margin == 0.5
    split = v.compare({"a": [0.0, 0.1, 0.2, 10.0, 10.1], "b": [0.0] * 5}, "a", ["b"], digits=1).tests[0]
    assert split.text(1).startswith("a - b: +4.1 [") and "(bimodal: 3 and 2 seeds" in split.text(1)
