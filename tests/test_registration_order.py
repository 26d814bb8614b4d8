"""What was registered came before the results it governs, as git records it: the confirmatory plan
before any confirmatory seed's result, the labels amendment before any result of the skill section,
the skill pilot's rule before the pilot's first snapshot, and the skill plan before any of its arms."""
import json
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True).stdout


@pytest.fixture(scope="module")
def history():
    if git("rev-parse", "--is-shallow-repository").strip() == "true":
        pytest.fail("a shallow clone cannot show the order: clone the whole history")
    order = git("rev-list", "--reverse", "HEAD").split()
    return {c: i for i, c in enumerate(order)}


def first_commit(history, *pathspecs: str) -> int | None:
    """The index in history of the first commit that added a file matching ``pathspecs``; None: never."""
    found = git("log", "--diff-filter=A", "--format=%H", "--", *pathspecs).split()
    return min((history[c] for c in found if c in history), default=None)


def test_the_confirmatory_plan_came_before_any_confirmatory_result(history):
    plan = first_commit(history, "data/preregistration/plan.json")
    assert plan is not None
    fresh = [f":(glob)data/results/{task}/full/*/seed{s}/**/result.json" for task in
             ("reacher", "walker2d", "halfcheetah", "fetchreach") for s in range(5, 25)]
    first = first_commit(history, *fresh)
    assert first is None or plan < first


def test_the_skill_rule_came_before_the_pilot_and_the_amendment_before_the_skill_results(history):
    from renaissance.paper import skill

    rule = first_commit(history, str(skill.RULE_FILE.relative_to(ROOT)))
    amendment = first_commit(history, "data/preregistration/amendment-2026-12-22-labels.json")
    assert rule is not None and amendment is not None
    for normalize in (False, True):  # the first pilot and its fallback
        key = skill.pilot_config("full", normalize).key()
        snapshots = first_commit(history, f":(glob)data/results/walker2d/full/{key}/**/result.json")
        assert snapshots is None or (rule < snapshots and amendment < snapshots), normalize


def test_the_skill_plan_came_before_any_of_its_arms(history):
    from renaissance.paper import skill_plan

    assert skill_plan.PLAN_FILE.exists(), "the skill section's plan is missing: no arm may train before it"
    plan = first_commit(history, str(skill_plan.PLAN_FILE.relative_to(ROOT)))
    arms = [f":(glob)data/results/walker2d/full/*/seed{s}/{arm}/result.json" for s in skill_plan.plan_seeds()
            for arm in ("new", "fused", "original_1", "original_2", "naive_averaging")]
    first = first_commit(history, *arms)
    assert plan is not None and (first is None or plan < first)
    amendment = first_commit(history, str(skill_plan.NORMALIZE_AMENDMENT.relative_to(ROOT)))
    assert amendment is not None and (first is None or amendment < first)


def test_the_blinded_re_estimation_came_before_any_second_stage_result(history):
    """The count is final before the second stage trains: its file is committed before any of its results."""
    from renaissance.paper import skill_plan, skill_run

    if not skill_run.REESTIMATION_FILE.exists():  # the first half still runs: no second-stage result may exist
        later = skill_plan.plan_seeds()[len(skill_run.first_half(skill_plan.plan_seeds())):]
        seeds = later + list(range(skill_plan.FIRST_SEED + len(skill_plan.plan_seeds()), skill_plan.FIRST_SEED + skill_plan.MAX_SEEDS))
    else:
        found = json.loads(skill_run.REESTIMATION_FILE.read_text())
        seeds = [s for s in found["seeds"] if s not in found["first half"]]
    arms = [f":(glob)data/results/walker2d/full/*/seed{s}/**/result.json" for s in seeds]
    first = first_commit(history, *arms)
    if skill_run.REESTIMATION_FILE.exists():
        done = first_commit(history, str(skill_run.REESTIMATION_FILE.relative_to(ROOT)))
        assert done is not None and (first is None or done < first)
    else:
        assert first is None, "a second-stage seed's result is committed before the re-estimation"
