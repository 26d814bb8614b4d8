"""The skill section's run (``renaissance.paper.skill_run``): no arm before a pilot chooses B, the
plan's two stages with the blinded re-estimation written between them, a rerun that trains nothing."""
import json

import pytest

from renaissance.paper import skill, skill_plan, skill_run


def test_the_first_half_rounds_up():
    assert skill_run.first_half(list(range(100, 119))) == list(range(100, 110))
    assert skill_run.first_half([0, 1]) == [0]


def test_no_arm_trains_before_a_pilot_chooses_a_budget(monkeypatch):
    monkeypatch.setattr(skill, "chosen", lambda scale="full": (None, False, "undecided: not yet"))
    with pytest.raises(SystemExit, match="no arm trains before a pilot chooses B: undecided: not yet"):
        skill_run.config_of("full")


def test_the_fallbacks_budget_trains_parents_and_arms_with_vecnormalize():
    assert skill_plan.section_config(2_000_000, "smoke", normalize=True).ppo.normalize_obs
    assert not skill_plan.section_config(2_000_000, "smoke").ppo.normalize_obs


def test_a_smoke_run_has_both_stages_and_the_re_estimation_between_them(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    config = skill_run.config_of("smoke")
    assert config.ppo.normalize_obs  # the fallback's recipe, the one the pilot runs now
    assert skill_run.stage(config, "smoke")[1].seeds == (0,)  # the first half
    lines = []
    assert skill_run.run(workers=1, log=lines.append, scale="smoke") == 0
    starts = [line.split(" ", 1)[1] for line in lines if ": seeds " in line]
    assert [s.split(";")[0] for s in starts] == ["first half: seeds 0-0 (1)", "second stage: seeds 0-1 (2)"]
    found = json.loads(skill_run.reestimation_file("smoke").read_text())
    assert found["first half"] == [0] and found["seeds"] == [0, 1] and found["count"] >= found["planned seeds"]
    assert {r["claim"] for r in found["comparisons"]} == {1, 3, 5}  # primary only: (2) is exploratory, (4) a share
    assert found["claim 5 role"] == ("primary" if found["claim 5 power at the count"] >= 0.5 else "exploratory")
    assert not skill_run.REESTIMATION_FILE.is_relative_to(tmp_path) and skill_run.reestimation_file("smoke").is_relative_to(tmp_path)
    assert skill_run.stage(config, "smoke")[0] == "second stage"
    rows, _ = skill_run.answer_rows("smoke")  # 06's rows: every primary claim of the plan, labelled
    assert list(rows["claim"].str[:3]) == ["(1)", "(2)", "(3)", "(4)", "(5)"] and set(rows["seeds"]) == {2}
    assert not any(rows["ours"].str.startswith("pending"))
    again = []
    assert skill_run.run(workers=1, log=again.append, scale="smoke") == 0  # finished: nothing trains again
    assert not any("started" in line for line in again) and "every job is finished" in again[0]


def test_the_notebook_reads_no_arm_before_the_count_is_final(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    monkeypatch.setattr(skill_run, "REESTIMATION_FILE", tmp_path / "none.json")
    monkeypatch.setattr(skill, "chosen", lambda scale="full": (None, False, "undecided"))
    assert skill_run.shown("full") == (None, {}, "no arm is trained: undecided", False)
    monkeypatch.setattr(skill, "chosen", lambda scale="full": (2_000_000, True, "fallback"))
    config, results, why, claims = skill_run.shown("full")
    assert config is None and results == {} and not claims
    assert why == ("B = 2,000,000: the first half runs (0 of 10 seeds finished); nothing of the arms is shown before "
                   "the re-estimation fixes the count")
    rows, said = skill_run.answer_rows("full")
    assert len(rows) == 5 and all(rows["ours"] == "pending") and set(rows["seeds"]) == {0} and said == why


def test_when_neither_pilot_chooses_the_section_reads_not_run(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    nothing = skill.table(skill.pilot_config("full"), "full").iloc[:0]  # both pilots read every budget, none passed
    monkeypatch.setattr(skill, "table", lambda config, scale="full": nothing)
    monkeypatch.setattr(skill, "chosen_budget", lambda frame, config, scale="full": (None, skill.NO_BUDGET))
    budget, normalize, why = skill.chosen("full")
    assert budget is None and normalize and why.endswith(skill.STOPPED)
    rows, said = skill_run.answer_rows("full")
    assert said == f"no arm is trained: {why}" and all(rows["ours"] == "not run: no pilot chose a budget")
    monkeypatch.setattr(skill, "chosen_budget", lambda frame, config, scale="full": (None, "undecided: not yet"))
    assert all(skill_run.answer_rows("full")[0]["ours"] == "pending")  # a pilot still running is not a stop
