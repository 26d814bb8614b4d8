"""The budget pilot's trainer (``renaissance.sweeps.budgets``): a snapshot at a budget is, bitwise, the
parent a sweep with that many parent steps trains; a rerun resumes without rewriting; bad budgets
are refused with the reason."""
import dataclasses
import io

import numpy as np
import pytest
import torch
from stable_baselines3 import PPO

from renaissance.paper import skill, skill_plan
from renaissance.sweeps import budgets, cache
from renaissance.sweeps.jobs import Job
from renaissance.sweeps.sweep import run_sweep


def _weights(path) -> dict[str, torch.Tensor]:
    return PPO.load(io.BytesIO(path.read_bytes()), device="cpu").policy.state_dict()


@pytest.fixture
def pilot(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    config = skill.pilot_config("smoke")
    budgets.train(config, "smoke", skill.SMOKE_BUDGETS, workers=1)
    return config


@pytest.mark.parametrize("normalize", [False, True], ids=["plain", "vecnormalize"])
def test_a_snapshot_is_the_parent_of_that_budget(tmp_path, monkeypatch, normalize):
    """A snapshot is, bitwise, the parent a sweep of that budget trains: model and evaluations, and
    under the rule's fallback (VecNormalize) the observation statistics as they stood at the budget."""
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    config = skill.pilot_config("smoke", normalize=normalize)
    budgets.train(config, "smoke", skill.SMOKE_BUDGETS, workers=1)
    small = skill.SMOKE_BUDGETS[0]
    straight = dataclasses.replace(config, parent_steps=small)
    run_sweep(straight, "smoke", parents_only=True, progress=False)
    for name in ("parent 1", "parent 2"):
        snap = budgets.snapshot_dir(Job(config, "smoke", 0, name), small)
        done = Job(straight, "smoke", 0, name).dir
        a, b = _weights(snap / "model.zip"), _weights(done / "model.zip")
        assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
        mine, theirs = cache.read_json(snap / "result.json"), cache.read_json(done / "result.json")
        assert mine["eval_own"] == theirs["eval_own"] and mine["eval_new"] == theirs["eval_new"]
        assert mine["steps"] == small
        if normalize:
            assert (snap / "vecnormalize.json").read_bytes() == (done / "vecnormalize.json").read_bytes()
            final = Job(config, "smoke", 0, name).dir / "vecnormalize.json"
            assert final.read_bytes() != (snap / "vecnormalize.json").read_bytes()  # training went on updating them


def test_the_fallback_pilot_waits_for_the_first_to_choose_no_budget(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    with pytest.raises(SystemExit, match="only when the first chose no budget; the first: undecided"):
        skill.main(["pilot", "--scale", "smoke", "--normalize"])


def test_the_table_has_every_budget_and_a_rerun_writes_nothing(pilot):
    frame = skill.table(pilot, "smoke")
    assert sorted(set(frame["budget"])) == list(skill.SMOKE_BUDGETS)
    assert len(frame) == 2 * len(skill.SMOKE_BUDGETS)
    snap = budgets.snapshot_dir(Job(pilot, "smoke", 0, "parent 1"), skill.SMOKE_BUDGETS[0]) / "result.json"
    before = snap.stat().st_mtime_ns
    budgets.train(pilot, "smoke", skill.SMOKE_BUDGETS, workers=1)
    assert snap.stat().st_mtime_ns == before


def test_a_stop_ends_the_units_unfinished(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    config = skill.pilot_config("smoke")
    budgets.train(config, "smoke", skill.SMOKE_BUDGETS, stop=_always, workers=1)  # asked before anything trains
    assert not any(Job(config, "smoke", 0, p).done for p in ("parent 1", "parent 2"))
    budgets.train(config, "smoke", skill.SMOKE_BUDGETS, stop=_after_first_snapshot, workers=1)
    assert budgets.snapshot_done(Job(config, "smoke", 0, "parent 1"), skill.SMOKE_BUDGETS[0])
    assert not Job(config, "smoke", 0, "parent 1").done


_calls = {"n": 0}


def _always() -> bool:
    return True


def _after_first_snapshot() -> bool:
    _calls["n"] += 1
    return _calls["n"] > 1  # the first call is train's own, before any unit starts


@pytest.mark.parametrize("bad, message", [((0, 1024), "positive"), ((512,), "must be the task's parent_steps"),
                                          ((), "positive")])
def test_bad_budgets_are_refused(bad, message):
    with pytest.raises(ValueError, match=message):
        budgets.check_budgets(skill.pilot_config("smoke"), bad)


def test_the_rule_chooses_the_smallest_budget_that_passes():
    import pandas as pd

    config = skill.pilot_config("full")
    rows = [{"seed": s, "parent": p, "budget": b, "walks": (0.8 if b >= 2_000_000 and s != 4 else 0.1)}
            for s in range(5) for p in ("parent 1", "parent 2") for b in skill.RULE["budgets"]]
    frame = pd.DataFrame(rows)
    assert skill.chosen_budget(frame, config)[0] == 2_000_000
    frame.loc[(frame["seed"] == 3) & (frame["parent"] == "parent 2"), "walks"] = 0.69  # now 3 of 5 pass
    assert skill.chosen_budget(frame, config)[0] is None
    assert skill.chosen_budget(frame[frame["budget"] == 1_000_000], config)[1].startswith("undecided")
    summary = skill.per_budget(frame, config)  # what the notebook counts, per budget and parent
    assert list(summary["seeds passing"]) == ["0 of 5", "3 of 5", "3 of 5", "3 of 5"]
    assert list(summary["parent 2: seeds at 70%+"]) == [0, 3, 3, 3] and list(summary["parent 1: seeds at 70%+"]) == [0, 4, 4, 4]
    at_1m, later = round((0.1 * 4 + 0.69) / 5, 2), round((0.8 * 3 + 0.69 + 0.1) / 5, 2)  # seed 3's 0.69 at every budget
    assert list(summary["parent 2: mean walk share"]) == [at_1m, later, later, later]
    text = skill.reading({"first": (frame, config), "fallback": (frame, skill.pilot_config("full", normalize=True))})
    assert text.count("no budget passes the rule") == 2 and "parent that holds it back is parent 2" in text
    assert text.endswith("The section goes no further: no arm is trained, as the rule says.")
    frame.loc[frame["seed"] == 3, "walks"] = 0.9  # 4 of 5 at 2M: a budget chosen, and no such sentence
    assert "goes no further" not in skill.reading({"first": (frame, config)})


def test_the_committed_rule_is_the_code_s():
    skill.check_rule_file()


def test_the_blinded_re_estimation_raises_the_count_and_never_lowers_it():
    import json

    from renaissance.analysis import claim, verdicts

    assert skill_plan.blinded_sd([3.0, -4.0]) == pytest.approx(np.sqrt(12.5))  # about 0, not about the mean
    entry = next(iter(json.loads(skill_plan.PLAN_FILE.read_text())["sections"].values()))["ours"]
    planned = len(entry["seeds"])

    def first_half(spread):
        rng = np.random.default_rng(0)
        values = {"fused": rng.normal(0, spread, 10), **{a: np.zeros(10) for a in ("new", "original 1", "original 2",
                                                                                      "naive averaging")}}
        return [claim.make("W", "c", "-", verdicts.compare(values, "fused", ["new", "original 1", "original 2"]), primary=1)]

    calm, _ = skill_plan.reestimated_count(entry, first_half(1.0))
    wild, rows = skill_plan.reestimated_count(entry, first_half(1500.0))
    assert calm == planned and planned < wild <= skill_plan.MAX_SEEDS
    assert {r["test"] for r in rows} == {"fused - new", "fused - original 1", "fused - original 2"}
    # claim (2) is exploratory in the plan: however wide its spread, it raises no count
    values = {"fused": np.random.default_rng(1).normal(0, 4000.0, 10), "naive averaging": np.zeros(10)}
    exploratory = [claim.make("W", "c", "-", verdicts.compare(values, "fused", ["naive averaging"]), primary=2)]
    assert skill_plan.reestimated_count(entry, exploratory) == (planned, [])
    as_primary = [dataclasses.replace(exploratory[0], primary=3)]  # the same spread under primary claim (3) does
    assert skill_plan.reestimated_count(entry, as_primary)[0] > planned


def test_the_rule_decides_nothing_before_every_parent_has_its_snapshot():
    """No snapshot at all is undecided, not "no budget passes" (it once was: the seeds came from the table)."""
    import pandas as pd

    config = skill.pilot_config("full")
    empty = pd.DataFrame(columns=["seed", "parent", "budget", "walks"])
    assert skill.chosen_budget(empty, config)[1] == "undecided: not every parent has reached 1,000,000 steps yet"
    rows = [{"seed": s, "parent": p, "budget": b, "walks": 1.0 if s < 4 else 0.0}
            for s in config.seeds for p in ("parent 1", "parent 2") for b in skill.RULE["budgets"][:1]]
    assert skill.chosen_budget(pd.DataFrame(rows), config)[0] == 1_000_000  # 4 of 5 seeds: the rule's count
    partial = pd.DataFrame(rows[:-1])  # seed 4's parent 2 not there yet
    assert skill.chosen_budget(partial, config)[1].startswith("undecided")


def test_the_pilots_time_left_counts_every_parents_steps_until_they_finish(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    config = skill.pilot_config("smoke")
    steps = config.parent_steps
    assert skill.time_left(config, "smoke", rate=512.0) == (
        f"2 parents to finish, {2 * steps:,} steps left in all, {steps:,} in the unit furthest behind; "
        f"about {steps / 512 / 3600:.1f} h at 512 steps/s per agent (the first pilot's rate)")
    assert skill.time_left(config, "smoke").startswith("2 parents to finish")  # no finished parent: no rate to quote
    budgets.train(config, "smoke", skill.SMOKE_BUDGETS, workers=1)
    assert skill.time_left(config, "smoke") == "every parent has finished"
