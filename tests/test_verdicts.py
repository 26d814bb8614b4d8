"""The verdict rule: every outcome is reachable on synthetic per-seed data, and each test is the stated one."""
import numpy as np
import pytest

from renaissance import verdicts as v


def test_every_outcome_of_a_comparative_claim_is_reachable():
    ahead = {"fused": [10.0, 11.0, 12.0, 10.5, 11.5], "new": [1.0, 2.0, 1.5, 0.5, 1.2], "naive": [3.0, 2.0, 4.0, 3.5, 2.5]}
    assert v.compare(ahead, "fused", ["new", "naive"]).verdict == v.REPRODUCED
    behind = {**ahead, "naive": [20.0, 21.0, 22.0, 20.5, 21.5]}
    assert v.compare(behind, "fused", ["new", "naive"]).verdict == v.CONTRADICTED
    tied = {"fused": [1.0, 2.0, 3.0, 4.0, 5.0], "new": [2.0, 1.0, 4.0, 3.0, 5.5]}
    assert v.compare(tied, "fused", ["new"]).verdict == v.INCONCLUSIVE
    # a claim about the smallest value: lower is the claimed order
    assert v.compare(ahead, "new", ["fused", "naive"], larger=False).verdict == v.REPRODUCED


def test_comparisons_are_paired_by_seed():
    # seeds differ wildly, but in every seed fused is a little above new: paired, that is decisive
    base = np.array([1.0, 100.0, 1000.0, 10.0, 5000.0])
    values = {"fused": base + 1.0 + np.array([0.0, 0.1, 0.2, 0.05, 0.15]), "new": base}
    d = v.compare(values, "fused", ["new"])
    assert d.verdict == v.REPRODUCED and d.seeds == 5
    assert "fused - new: +1.10" in d.statistic and "fused: " in d.per_seed


def test_holms_correction_is_applied_within_a_claim():
    assert np.allclose(v.holm([0.01, 0.04, 0.03]), [0.03, 0.06, 0.06])
    # four rivals each at one-sided p of about 0.02: alone it would pass, four of them do not
    d = np.array([1.0, 2.2, -0.4, 1.6, 0.2]) * 0.75 + 0.3
    p = v.one_sided_p(d)[0]
    assert p < v.ALPHA < 4 * p
    values = {"fused": list(d), **{f"r{i}": [0.0] * 5 for i in range(4)}}
    assert v.compare(values, "fused", ["r0"]).verdict == v.REPRODUCED
    assert v.compare(values, "fused", ["r0", "r1", "r2", "r3"]).verdict == v.INCONCLUSIVE


def test_every_outcome_of_a_threshold_claim_is_reachable():
    assert v.share([True] * 5).verdict == v.REPRODUCED  # p = 1/32
    assert v.share([False] * 5).verdict == v.CONTRADICTED
    assert v.share([True, True, True, False, False]).verdict == v.INCONCLUSIVE
    assert v.share([True, True, True, True, False]).verdict == v.INCONCLUSIVE  # p = 6/32
    d = v.share([True] * 5)
    assert d.share == (5, 5) and "5 of 5 seeds" in d.statistic and "interval 48%-100%" in d.statistic


def test_parts_that_split_make_partly():
    yes, no, unsure = v.share([True] * 5), v.share([False] * 5), v.share([True, False] * 2)
    assert v.combine([yes, yes]) == v.REPRODUCED
    assert v.combine([no, no]) == v.CONTRADICTED
    assert v.combine([unsure]) == v.INCONCLUSIVE
    assert v.combine([yes, no]) == v.PARTLY and v.combine([yes, unsure]) == v.PARTLY


def test_seeds_needed_grows_as_the_effect_shrinks_and_is_none_without_one():
    clear = v.compare({"a": [1.5, -0.5, 2.5, 0.3, 0.7], "b": [0.0] * 5}, "a", ["b"])  # mean 0.9, sd 1.1
    faint = v.compare({"a": [0.6, -0.8, 1.6, 0.0, -0.4], "b": [0.0] * 5}, "a", ["b"])  # mean 0.2
    assert clear.verdict == faint.verdict == v.INCONCLUSIVE
    n_clear, n_faint = v.seeds_needed(clear), v.seeds_needed(faint)
    assert n_clear is not None and 5 < n_clear <= v.MAX_SEEDS
    assert n_faint is None or n_faint > n_clear
    none = v.compare({"a": [1.0, -1.0, 1.0, -1.0], "b": [0.0] * 4}, "a", ["b"])
    assert v.seeds_needed(none) is None  # mean difference 0: no number of seeds decides it
    assert v.seeds_needed(v.share([True, True, False, False])) is None
    assert 6 < v.seeds_needed(v.share([True, True, True, False, True, True])) <= v.MAX_SEEDS  # 5 of 6
    decided = v.share([True] * 5)
    assert v.seeds_needed(decided) == 5


def test_unpaired_values_are_refused():
    with pytest.raises(ValueError, match="must be paired"):
        v.compare({"a": [1.0, 2.0], "b": [1.0]}, "a", ["b"])
    with pytest.raises(ValueError, match="at least one rival"):
        v.compare({"a": [1.0, 2.0]}, "a", [])
