"""Results as types: every committed ``result.json`` reads into its dataclass and writes back to the
same JSON, and what is not a result is refused with a message that says why."""
import json
from pathlib import Path

import pytest

from renaissance.paper.mnist import MnistResult
from renaissance.rl.results import EVALUATIONS, FIELDS, JobResult, results_from_json
from renaissance.sweeps import cache

RESULTS = Path(__file__).resolve().parent.parent / "data" / "results"


def committed() -> tuple[list[Path], list[Path]]:
    paths = sorted(RESULTS.rglob("result.json"))
    mnist = [p for p in paths if p.relative_to(RESULTS).parts[0] == "mnist"]
    return [p for p in paths if p not in set(mnist)], mnist


def test_every_committed_result_round_trips_through_its_type():
    jobs, mnist = committed()
    assert len(jobs) > 1000 and len(mnist) > 30, "the committed results are missing"
    for path in jobs:
        raw = cache.read_json(path)
        # json.dumps, not ==: the curves hold NaN, which is never equal to itself
        assert json.dumps(JobResult.from_json(raw).to_json(), sort_keys=True) == json.dumps(raw, sort_keys=True), path
    for path in mnist:
        raw = cache.read_json(path)
        assert json.dumps(MnistResult.from_json(raw).to_json(), sort_keys=True) == json.dumps(raw, sort_keys=True), path


def test_the_fields_a_result_json_holds_are_the_dataclass_fields():
    seen = set()
    for path in committed()[0]:
        seen |= set(cache.read_json(path))
    assert seen == set(FIELDS)  # no field the files never use, none they use that the type lacks


def test_what_is_not_a_job_result_is_refused():
    with pytest.raises(ValueError, match=r"unknown keys \['eval_later'\]"):
        JobResult.from_json({"job": "fused", "seed": 0, "eval_later": [1.0]})
    with pytest.raises(ValueError, match="it has no seed"):
        JobResult.from_json({"job": "fused"})
    with pytest.raises(ValueError, match=r"unknown keys \['arms', 'config'"):  # MNIST's result is another type
        JobResult.from_json(cache.read_json(committed()[1][0]))
    with pytest.raises(ValueError, match=r"not an MNIST seed's result.json: missing \['arms'"):
        MnistResult.from_json({k: v for k, v in cache.read_json(committed()[1][0]).items() if k != "arms"})


def test_evaluations_are_read_by_name_and_a_missing_one_says_which_job_lacks_it():
    r = JobResult("parent 1", 3, eval_own=[1.0, 2.0], eval_own_success=[1.0, 0.0])
    assert r.returns("eval_own") == [1.0, 2.0] and r.success("eval_own") == [1.0, 0.0]
    assert r.behaviour("eval_own") is None and r.has("eval_own") and not r.has("eval_after")
    with pytest.raises(KeyError, match=r"'parent 1' \(seed 3\) has no 'eval_after' evaluation"):
        r.returns("eval_after")
    with pytest.raises(ValueError, match="unknown evaluation 'eval_later'"):
        r.returns("eval_later")
    assert set(EVALUATIONS) <= set(FIELDS)


def test_results_from_json_fills_in_each_result_s_job_and_seed():
    typed = results_from_json({4: {"fused": {"eval_after": [2.0]}, "new": {"eval_after": [1.0]}}})
    assert typed == {4: {"fused": JobResult("fused", 4, eval_after=[2.0]), "new": JobResult("new", 4, eval_after=[1.0])}}
    assert typed[4]["fused"].to_json() == {"job": "fused", "seed": 4, "eval_after": [2.0]}
