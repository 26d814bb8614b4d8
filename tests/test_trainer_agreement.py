"""The population trainer's Reacher section agrees with SB3's, job by job (committed full-scale results).

Each row compares the per-seed means of one evaluation (5 seeds a side) with Welch's t-test at 5 %
over the number of rows (Bonferroni): no difference detected. That is not agreement shown: TOST
within the practical margin (``compare_runs(equivalence=...)``) shows none at 5 seeds a side, and
notebook 02 says so. This is the check that decided which trainer the later sections use.
"""
import dataclasses

import numpy as np
import pytest

from renaissance.analysis import summaries
from renaissance.paper import configs
from renaissance.paper.configs import ARMS, PARENTS
from renaissance.rl.results import results_from_json
from renaissance.sweeps import jobs

SB3 = configs.ReacherConfig()
POPULATION = dataclasses.replace(SB3, trainer="population")
ROWS = [(p, k) for p in PARENTS for k in ("eval_own", "eval_new")] + [(a, k) for a in ARMS for k in ("eval_before", "eval_after")]


@pytest.fixture(scope="module")
def comparison():
    a, b = jobs.load_results(SB3, "full"), jobs.load_results(POPULATION, "full")
    assert len(a) == len(b) == len(SB3.seeds), "both Reacher sweeps must be committed in full"
    assert {r.trainer for s in b.values() for r in s.values()} == {"population"}
    return summaries.compare_runs(a, b, ROWS)


@pytest.mark.parametrize("row", [f"{n}: {k}" for n, k in ROWS])
def test_population_trainer_agrees_with_sb3_on_reacher(comparison, row):
    c = comparison[row]
    assert c["agrees"], (f"{row}: SB3 {c['mean a']:.2f} vs population {c['mean b']:.2f}, "
                         f"Welch p={c['welch p']:.4f}, Mann-Whitney p={c['mann-whitney p']:.4f} < {c['level']:.4f}")


def test_compare_runs_detects_a_real_difference_on_the_noisiest_row():
    """The check can fail where it is weakest: the row with the largest seed spread, shifted by four of
    its SDs, differs; a shift of a tenth of an SD is not detected (5 seeds cannot see it)."""
    a = jobs.load_results(SB3, "full")
    base = summaries.compare_runs(a, a, ROWS)
    noisiest = max(base, key=lambda k: base[k]["std a"])
    name, key = noisiest.split(": ")

    def shifted(by):
        out = {s: dict(by_job) for s, by_job in a.items()}
        for by_job in out.values():
            by_job[name] = dataclasses.replace(by_job[name], **{key: [x + by for x in by_job[name].returns(key)]})
        return summaries.compare_runs(a, out, ROWS)

    sd = base[noisiest]["std a"]
    assert not shifted(4 * sd)[noisiest]["agrees"]
    assert shifted(0.1 * sd)[noisiest]["agrees"]


def test_tost_shows_equivalence_only_inside_the_margin():
    tight = results_from_json({s: {"x": {"eval_after": [10.0 + 0.01 * s]}} for s in range(8)})
    near = results_from_json({s: {"x": {"eval_after": [10.2 + 0.01 * s]}} for s in range(8)})
    far = results_from_json({s: {"x": {"eval_after": [11.5 + 0.01 * s]}} for s in range(8)})
    assert summaries.compare_runs(tight, near, [("x", "eval_after")], equivalence=0.5)["x: eval_after"]["equivalent"]
    assert not summaries.compare_runs(tight, far, [("x", "eval_after")], equivalence=0.5)["x: eval_after"]["equivalent"]
    noisy = results_from_json({s: {"x": {"eval_after": [10.0 + 3.0 * (-1) ** s]}} for s in range(5)})
    assert not summaries.compare_runs(noisy, noisy, [("x", "eval_after")], equivalence=0.5)["x: eval_after"]["equivalent"]
    assert np.isclose(summaries.compare_runs(tight, tight, [("x", "eval_after")], equivalence=0.5)["x: eval_after"]["difference (b - a)"], 0)
