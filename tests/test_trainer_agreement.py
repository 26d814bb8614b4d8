"""The population trainer's Reacher section agrees with SB3's, job by job (committed full-scale results).

Each row compares the per-seed means of one evaluation (5 seeds a side) with Welch's t-test and
the Mann-Whitney U test at 5 % over the number of rows (Bonferroni). This is the check that
decided which trainer the later sections use (notebooks/02_reacher.py shows it in full).
"""
import dataclasses

import pytest

from renaissance import summaries, sweep, tasks
from renaissance.paper import configs
from renaissance.paper.configs import ARMS, PARENTS

SB3 = configs.ReacherConfig()
POPULATION = dataclasses.replace(SB3, trainer="population")
ROWS = [(p, k) for p in PARENTS for k in ("eval_own", "eval_new")] + [(a, k) for a in ARMS for k in ("eval_before", "eval_after")]


@pytest.fixture(scope="module")
def comparison():
    a, b = sweep.load_results(SB3, "full"), sweep.load_results(POPULATION, "full")
    assert len(a) == len(b) == len(SB3.seeds), "both Reacher sweeps must be committed in full"
    assert {r["trainer"] for s in b.values() for r in s.values()} == {"population"}
    return summaries.compare_runs(a, b, ROWS)


@pytest.mark.parametrize("row", [f"{n}: {k}" for n, k in ROWS])
def test_population_trainer_agrees_with_sb3_on_reacher(comparison, row):
    c = comparison[row]
    assert c["agrees"], (f"{row}: SB3 {c['mean a']:.2f} vs population {c['mean b']:.2f}, "
                         f"Welch p={c['welch p']:.4f}, Mann-Whitney p={c['mann-whitney p']:.4f} < {c['level']:.4f}")


def test_compare_runs_detects_a_real_difference():
    """The check can fail: a copy of the SB3 results shifted by 20 on one arm disagrees there."""
    a = sweep.load_results(SB3, "full")
    shifted = {s: {n: dict(r) for n, r in jobs.items()} for s, jobs in a.items()}
    for jobs in shifted.values():
        jobs["fused"]["eval_after"] = [x + 20.0 for x in jobs["fused"]["eval_after"]]
    c = summaries.compare_runs(a, shifted, ROWS)
    assert not c["fused: eval_after"]["agrees"]
    assert all(v["agrees"] for k, v in c.items() if k != "fused: eval_after")
