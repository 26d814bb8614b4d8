"""A section's two protocols side by side: the as-published columns fill in as its sweep finishes,
Table IV as soon as a seed's parents are done, and say "—" while nothing is; finished jobs
re-evaluated under other env keywords replay their recorded episodes."""
import dataclasses

import pytest

from renaissance.analysis import section
from renaissance.paper import configs, published
from renaissance.rl.results import JobResult, results_from_json
from renaissance.sweeps import jobs, sweep

ARMS = ("new", "fused", "original 1", "original 2", "naive averaging")


def typed(raw: dict) -> dict:
    return results_from_json(raw)


def finished(parents: float, arms: float | None = None) -> dict:
    """One seed's results: both parents scoring ``parents`` and ``parents + 1``, every arm ``arms``."""
    seed = {p: {"eval_own": [parents + k, parents + k + 1.0]} for k, p in enumerate(("parent 1", "parent 2"))}
    return seed | ({a: {"eval_after": [arms, arms + 1.0]} for a in ARMS} if arms is not None else {})


def test_protocol_tables_show_pending_when_the_published_sweep_has_no_seed():
    ours = typed({0: finished(1.0, 3.0)})
    tables = published.protocol_tables("Walker2d", ours, {})
    v = tables["Table V (after retraining)"]
    assert v.loc["fused", "ours (mean ± episode std)"] == "3.50 ± 0.50"
    assert v.loc["fused", "as published (mean ± episode std)"] == "—"
    assert v.loc["fused", "paper"] == "1520.59 ± 232.58"
    assert tables["Table IV (parents, own variant)"].loc["parent 2", "as published: seeds"] == 0
    assert published.protocol_reading("Walker2d", ours, {}) == "The as-published sweep has no finished seed yet."


def test_finished_parents_fill_table_iv_and_the_reading_before_the_arms_do():
    ours, parents = typed({0: finished(1.0, 3.0)}), typed({0: finished(10.0), 1: finished(20.0)})
    tables = published.protocol_tables("HalfCheetah", ours, {}, parents)
    iv = tables["Table IV (parents, own variant)"]
    assert iv.loc["parent 1", "as published (mean ± episode std)"] == "15.50 ± 0.50"  # seeds 10.5 and 20.5
    assert iv.loc["parent 2", "as published: seeds"] == 2
    assert tables["Table V (after retraining)"].loc["fused", "as published (mean ± episode std)"] == "—"
    reading = published.protocol_reading("HalfCheetah", ours, {}, parents)
    assert reading.startswith("The as-published sweep has no finished seed yet. Its parents are finished:")
    assert "the parents score 15.50 and 16.50 under the paper's protocol (2 seeds), against 1.50 and 2.50" in reading


def test_parents_by_run_puts_each_sweep_in_a_column_and_a_dash_where_none_finished():
    runs = {"ours": typed({0: finished(1.0)}), "one difference alone": {}, "as published": typed({0: finished(10.0), 1: finished(20.0)})}
    table = published.parents_by_run("HalfCheetah", runs)
    assert list(table.columns) == ["paper", "ours", "one difference alone", "as published"]
    assert table.loc["parent 2", "paper"] == "2013.14 ± 8.02"
    assert table.loc["parent 2", "ours"] == "2.50 ± 0.50 (1)"
    assert table.loc["parent 1", "as published"] == "15.50 ± 0.50 (2)"
    assert table.loc["parent 1", "one difference alone"] == "—"
    assert list(published.parents_by_run(None, runs).columns) == list(runs)  # one's own task: no paper column


def test_the_published_train_or_read_with_only_reads_that_differences_own_sweep(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    config, results, parents = published.train_or_read("halfcheetah", "smoke", train_missing=False, only=["episode_end"])
    assert config.key() == configs.section_config("halfcheetah", "smoke", protocol="published", only=["episode_end"]).key()
    assert config.key() != configs.section_config("halfcheetah", "smoke", protocol="published").key()
    assert results == parents == {}
    assert capsys.readouterr().out.startswith("as published (episode_end alone): 0 of ")


def test_load_results_gives_the_parents_of_a_seed_whose_arms_are_pending(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    config = dataclasses.replace(configs.section_config("reacher", "smoke"), seeds=(0, 1))
    for name in ("parent 1", "parent 2", "new"):
        d = jobs.job_dir(config, "smoke", 0, name)
        d.mkdir(parents=True)
        (d / "result.json").write_text(f'{{"job": "{name}", "seed": 0}}')
    assert jobs.load_results(config, "smoke") == {}
    assert jobs.load_results(config, "smoke", ("parent 1", "parent 2")) == {
        0: {"parent 1": JobResult("parent 1", 0), "parent 2": JobResult("parent 2", 0)}}
    with pytest.raises(ValueError, match=r"no job named \['parent 3'\]; its jobs are \['parent 1', 'parent 2', 'new'"):
        jobs.load_results(config, "smoke", ("parent 3",))


def test_evaluate_under_replays_the_recorded_episodes_and_changes_only_what_it_is_given(tmp_path, monkeypatch):
    from renaissance.rl.training import PPOConfig

    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    config = dataclasses.replace(configs.ReacherConfig(), parent_steps=64, retrain_steps=64, eval_episodes=2,
                                 curve_every=64, seeds=(0,),
                                 ppo=PPOConfig(n_steps=64, batch_size=32, n_epochs=1))
    for name in ("parent 1", "parent 2"):
        sweep.train_or_read_job(jobs.Job(config, "test", 0, name))
    replay = section.evaluate_under(config, "test", {})
    assert list(replay.columns) == ["recorded", "replayed"]
    assert (replay["recorded"] == replay["replayed"]).all()  # the very episodes, bitwise
    other = section.evaluate_under(config, "test", {"quadrants": (3,)})
    assert other["recorded"].equals(replay["recorded"])
    assert (other["under quadrants=(3,)"] != other["recorded"]).all()  # targets elsewhere: other returns
    assert section.evaluate_under(config, "test", {}, names=["new"]).empty  # no finished "new": no rows
    sweep.train_or_read_job(jobs.Job(config, "test", 0, "new"))
    arm = section.evaluate_under(config, "test", {}, names=["new"])  # an arm: the new domain's episodes
    assert (arm["recorded"] == arm["replayed"]).all()
    monkeypatch.setattr(section, "evaluate", lambda *a, **k: pytest.fail("a cached evaluation ran again"))
    assert section.evaluate_under(config, "test", {"quadrants": (3,)}).equals(other)
    with pytest.raises(ValueError, match=r"no job named \['parent 9'\]"):
        section.evaluate_under(config, "test", {}, names=["parent 9"])
