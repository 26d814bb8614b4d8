"""Summaries and claims over seeds: the verdict rules on made-up results."""
import numpy as np
import pytest

from renaissance import claims, summaries
from renaissance.protocol import ARMS, PARENTS


def fake(seed_curves, after):
    """{seed: {job: result}} with given per-arm curves and evaluation returns."""
    out = {}
    for s, (curves, evals) in enumerate(zip(seed_curves, after)):
        jobs = {p: {"eval_own": [1.0], "eval_new": [1.0]} for p in PARENTS}
        for a in ARMS:
            jobs[a] = {"curve": curves[a], "grid": list(range(1, len(curves[a]) + 1)), "eval_before": [0.0],
                       "eval_after": evals[a]}
        out[s] = jobs
    return out


def test_walker_claim_verdicts():
    curves = {a: [0.0] * 5 for a in ARMS}
    curves["fused"] = [1200.0] * 5
    evals = {a: [100.0, 200.0] for a in ARMS}
    evals["fused"] = [300.0, 1500.0]
    res = fake([curves] * 3, [evals] * 3)
    c = {x.claim: x.verdict for x in claims.walker2d(res)}
    assert c["the fused agent is the only one surpassing 1000 per episode by the end of retraining"] == claims.REPRODUCED
    assert c["the fused agent has the highest minimum, maximum and mean evaluation reward"] == claims.REPRODUCED
    curves2 = dict(curves, new=[1100.0] * 5)
    c2 = {x.claim: x.verdict for x in claims.walker2d(fake([curves2] * 3, [evals] * 3))}
    assert c2["the fused agent is the only one surpassing 1000 per episode by the end of retraining"] == claims.PARTLY


def test_by_seeds_and_parts():
    assert [claims.by_seeds(h, 5) for h in (0, 2, 3)] == [claims.NOT, claims.PARTLY, claims.REPRODUCED]
    assert claims.by_parts([True, False]) == claims.PARTLY and claims.by_parts([False]) == claims.NOT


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
    mid, lo, hi = summaries.aggregate_iqm(scores, "x", resamples=200)
    assert lo <= mid <= hi
    lo, hi = summaries.bootstrap_ci(np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
    assert 1.0 <= lo < 3.0 < hi <= 5.0


def test_success_table_and_population_rates():
    res = {0: {**{p: {"eval_own": [0.0], "eval_own_success": [1.0, 0.0], "eval_new": [0.0]} for p in PARENTS},
               **{a: {"eval_before": [0.0], "eval_after_success": [1.0], "population_size": 5,
                      "population_steps_per_second": 100.0 + i} for i, a in enumerate(ARMS)}}}
    table = summaries.success_table(res)
    assert table["parent 1"]["own variant"] == 0.5 and np.isnan(table["parent 1"]["new domain"])
    assert table["fused"]["after retraining"] == 1.0
    assert summaries.population_rates(res) == {5: 102.0}


def test_next_best_needs_about_the_papers_steps_and_never_is_not_about():
    grid = [5_000 * k for k in range(1, 41)]  # FetchReach's 5k grid up to 200k

    def passing_at(steps):  # a curve that passes -2.5 at ``steps`` (None: never)
        return [-1.0 if steps is not None and g >= steps else -10.0 for g in grid]

    def verdict(others_at):
        curves = {a: passing_at(others_at) for a in ARMS}
        curves["fused"] = passing_at(25_000)
        res = fake([curves] * 3, [{a: [0.0] for a in ARMS}] * 3)
        for r in res.values():
            for a in ARMS:
                r[a]["grid"] = grid
        return {c.claim: c for c in claims.fetchreach(res)}["the next best agent needs about 100,000 timesteps"]

    assert verdict(100_000).verdict == claims.REPRODUCED
    assert verdict(30_000).verdict == claims.NOT  # nearly as fast as the fused agent: not "about 100k"
    never = verdict(None)
    assert never.verdict == claims.NOT and "never" in never.ours


def test_kinematics_claims_compare_joint_motion_profiles():
    def profile(*v):
        return dict(zip(("a", "b", "c"), v))

    kept = {"parent 1": profile(1, 0, 0), "parent 2": profile(0, 1, 0), "original 1": profile(0.9, 0, 0),
            "original 2": profile(0, 0.9, 0), "new": profile(0, 0, 1), "fused": profile(0, 0.1, 0.9)}
    verdicts = [c.verdict for c in claims.halfcheetah_kinematics({0: kept, 1: kept})]
    assert verdicts == [claims.REPRODUCED, claims.REPRODUCED]
    lost = dict(kept, **{"original 1": profile(0, 0, 1), "fused": profile(0.9, 0.05, 0)})  # forgot parent 1; fused like it
    verdicts = [c.verdict for c in claims.halfcheetah_kinematics({0: kept, 1: lost, 2: lost})]
    assert verdicts == [claims.PARTLY, claims.PARTLY]
    assert summaries.profile_distances(kept)["fused - new"] == pytest.approx(np.sqrt(0.01 + 0.01))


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
    assert summaries.seeds_with_parents_reaching(reach) == [1]
    assert summaries.seeds_with_parents_reaching(reach, success_at=0.4) == [1, 2]


def test_by_parents_reaching_splits_the_results_and_drops_empty_groups():
    reach = {0: {"parent 1": {"success": 0.0}, "parent 2": {"success": 1.0}},
             1: {"parent 1": {"success": 1.0}, "parent 2": {"success": 1.0}}}
    results = {0: {"fused": "r0"}, 1: {"fused": "r1"}}
    assert summaries.by_parents_reaching(results, reach) == {"both parents reach": {1: {"fused": "r1"}},
                                                            "a parent does not": {0: {"fused": "r0"}}}
    assert list(summaries.by_parents_reaching({1: results[1]}, reach)) == ["both parents reach"]
