"""Summaries over seeds on made-up results (the claims built on them: test_claims.py)."""
import dataclasses

import numpy as np
import pytest

from renaissance.analysis import summaries
from renaissance.paper.configs import ARMS, PARENTS
from renaissance.rl.results import results_from_json


def fake(seed_curves, after):
    """{seed: {job: result}} with given per-arm curves and evaluation returns."""
    out = {}
    for s, (curves, evals) in enumerate(zip(seed_curves, after)):
        jobs = {p: {"eval_own": [1.0], "eval_new": [1.0]} for p in PARENTS}
        for a in ARMS:
            jobs[a] = {"curve": curves[a], "grid": list(range(1, len(curves[a]) + 1)), "eval_before": [0.0],
                       "eval_after": evals[a]}
        out[s] = jobs
    return results_from_json(out)


def test_curve_end_and_mean_ignore_empty_windows():
    res = fake([{a: [1.0, float("nan"), 3.0, 5.0] for a in ARMS}], [{a: [0.0] for a in ARMS}])
    assert summaries.curve_end(res, "fused", windows=2)[0] == 4.0
    assert summaries.curve_mean(res, "fused")[0] == 3.0
    assert summaries.curve_mean(res, "fused", until=3)[0] == 2.0  # grid 1, 2, 3: the NaN window is skipped
    with pytest.raises(ValueError, match="before the curve's first point"):
        summaries.curve_mean(res, "fused", until=0)


def test_statistics_across_tasks():
    scores = {"a": {"x": np.array([1.0, 1.0, 1.0]), "y": np.array([0.0, 0.0, 0.0])},
              "b": {"x": np.array([0.5, 0.5]), "y": np.array([0.5, 0.5])}}
    assert summaries.probability_of_improvement(scores, "x", "y") == (1.0 + 0.5) / 2
    assert summaries.iqm(np.array([0.0, 1.0, 2.0, 3.0, 100.0, -100.0, 1.5, 2.5])) == np.mean([1.0, 1.5, 2.0, 2.5])
    # every task constant within itself: a stratified resample is the data again, so the interval is a point,
    # the IQM of the pooled (1, 1, 1, 0.5, 0.5): one value trimmed from each end, the mean of (0.5, 1, 1)
    assert summaries.aggregate_iqm(scores, "x", resamples=200) == pytest.approx((2.5 / 3,) * 3)
    # within a task the seeds are resampled, the other task's stays: task a's (0, 1) resampled gives
    # (0, 0), (0, 1) or (1, 1) beside b's 0.5, three values, none trimmed: means 1/6, 1/2, 5/6
    mixed = {"a": {"x": np.array([0.0, 1.0])}, "b": {"x": np.array([0.5])}}
    mid, lo, hi = summaries.aggregate_iqm(mixed, "x", resamples=2_000)
    assert (mid, lo, hi) == pytest.approx((0.5, 1 / 6, 5 / 6))
    # the percentile bootstrap of a mean, against the same computation by hand (the same seeded resamples)
    values = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    lo, hi = summaries.bootstrap_ci(values, resamples=2_000)
    rng = np.random.default_rng(0)
    means = values[rng.integers(0, 5, size=(2_000, 5))].mean(axis=1)
    assert (lo, hi) == pytest.approx(tuple(np.quantile(means, [0.025, 0.975])), abs=0.25)
    assert summaries.bootstrap_ci(np.array([2.0, 2.0])) == (2.0, 2.0)


def test_success_table_and_population_rates():
    res = results_from_json({0: {**{p: {"eval_own": [0.0], "eval_own_success": [1.0, 0.0], "eval_new": [0.0]} for p in PARENTS},
                                 **{a: {"eval_before": [0.0], "eval_after_success": [1.0], "population_size": 5,
                                        "population_steps_per_second": 100.0 + i} for i, a in enumerate(ARMS)}}})
    table = summaries.success_table(res)
    assert table["parent 1"]["own variant"] == 0.5 and np.isnan(table["parent 1"]["new domain"])
    assert table["fused"]["after retraining"] == 1.0
    assert summaries.population_rates(res) == {5: 102.0}


def test_reach_summary_averages_over_seeds_and_counts_the_seeds_that_reach():
    def profile(distance, success):
        return {"final distance": distance, "closest distance": distance / 2, "travel": 0.1, "success": success,
                "saturated": 0.0}

    reach = {0: {"parent 1": profile(1.0, 0.0), "new": profile(0.01, 1.0)},
             3: {"parent 1": profile(0.02, 0.6), "new": profile(0.03, 0.4)}}
    out = summaries.reach_summary(reach)
    assert list(out) == ["parent 1", "new"]
    assert out["parent 1"]["final distance"] == pytest.approx(0.51) and out["new"]["success"] == pytest.approx(0.7)
    assert out["parent 1"]["seeds reaching"] == 1 and out["new"]["seeds reaching"] == 1 and out["new"]["seeds"] == 2


def test_seeds_with_parents_reaching_needs_both_parents():
    def job(success):
        return {"success": success}

    reach = {0: {"parent 1": job(0.0), "parent 2": job(1.0), "fused": job(1.0)},
             1: {"parent 1": job(0.5), "parent 2": job(0.9), "fused": job(0.0)},
             2: {"parent 1": job(1.0), "parent 2": job(0.4), "fused": job(1.0)}}
    assert summaries.seeds_with_parents_reaching(reach, PARENTS) == [1]
    assert summaries.seeds_with_parents_reaching(reach, PARENTS, success_at=0.4) == [1, 2]


def test_by_parents_reaching_splits_the_results_and_drops_empty_groups():
    reach = {0: {"parent 1": {"success": 0.0}, "parent 2": {"success": 1.0}},
             1: {"parent 1": {"success": 1.0}, "parent 2": {"success": 1.0}}}
    results = {0: {"fused": "r0"}, 1: {"fused": "r1"}}
    assert summaries.by_parents_reaching(results, reach, PARENTS) == {"both parents reach": {1: {"fused": "r1"}},
                                                            "a parent does not": {0: {"fused": "r0"}}}
    assert list(summaries.by_parents_reaching({1: results[1]}, reach, PARENTS)) == ["both parents reach"]


def test_reaching_table_names_the_seeds_that_miss_and_refuses_results_without_success():
    def seed(own, after):
        return {**{p: {"eval_own": [0.0], "eval_own_success": own[i]} for i, p in enumerate(PARENTS)},
                **{a: {"eval_before": [0.0], "eval_after": [0.0], "eval_after_success": after} for a in ARMS}}

    res = results_from_json({5: seed(([1.0, 1.0], [0.0, 1.0]), [1.0]), 9: seed(([1.0, 0.0], [0.0, 0.0]), [0.0]),
                             12: seed(([1.0, 1.0], [1.0, 1.0]), [1.0])})
    table = summaries.reaching_table(res)
    assert list(table) == [*PARENTS, *ARMS]
    assert table["parent 1"] == {"measured on": "own variant", "success": pytest.approx(5 / 6),
                                 "seeds reaching": "3 of 3", "seeds not reaching": "none"}
    assert table["parent 2"]["seeds reaching"] == "2 of 3" and table["parent 2"]["seeds not reaching"] == "9"
    assert table["fused"]["measured on"] == "after retraining" and table["fused"]["seeds not reaching"] == "9"
    res[9]["fused"] = dataclasses.replace(res[9]["fused"], eval_after_success=None)
    with pytest.raises(ValueError, match=r"fused: seeds \[9\] recorded no success for eval_after"):
        summaries.reaching_table(res)
