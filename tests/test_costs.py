"""The compute estimate reads the sweeps' own records: a job's share of a core, a seed's sum."""
from __future__ import annotations

import dataclasses

import pytest

from renaissance.paper import configs, costs
from renaissance.rl import taskconfig
from renaissance.rl.results import JobResult
from renaissance.sweeps import cache, jobs

CONFIG = dataclasses.replace(configs.ReacherConfig(), parent_steps=1000, retrain_steps=2000, seeds=(0, 1))


@pytest.fixture
def results_root(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    return tmp_path


def test_a_population_job_costs_its_share_of_its_unit_and_an_sb3_job_its_seconds():
    assert costs.job_cpu_seconds(JobResult("fused", 0, steps=1000, population_steps_per_second=250.0, seconds=99.0)) == 4.0
    assert costs.job_cpu_seconds(JobResult("fused", 0, steps=1000, seconds=7.5)) == 7.5


def test_a_seed_costs_the_sum_of_its_jobs_and_an_unfinished_seed_is_left_out(results_root):
    names = (*taskconfig.parents_of(CONFIG), *taskconfig.arms_of(CONFIG))
    for seed in (0, 1):
        for name in names[: None if seed == 0 else -1]:  # seed 1 misses its last arm
            path = jobs.job_dir(CONFIG, "full", seed, name) / "result.json"
            path.parent.mkdir(parents=True)
            cache.atomic_write_json(path, {"job": name, "seed": seed, "steps": 1000, "population_steps_per_second": 500.0})
    assert costs.seed_cpu_seconds(CONFIG, (0, 1)) == {0: 2.0 * len(names)}
    assert costs.steps_per_seed(CONFIG) == 2 * 1000 + 5 * 2000
    # seed 0 is done, seed 1 misses one arm's 2000 of its 12000 steps, seed 2 has not started
    assert costs.seeds_left(CONFIG, (0, 1, 2)) == pytest.approx(2000 / 12000 + 1)


def test_a_unit_in_flight_counts_the_steps_of_its_last_checkpoint(results_root):
    import torch

    from renaissance.sweeps import units
    from renaissance.sweeps.jobs import Job

    unit = tuple(Job(CONFIG, "full", 2, name) for name in taskconfig.parents_of(CONFIG))
    units.record_unit(unit)
    # the parents of seed 2 had made 600 and 250 of their 1000 steps when the unit stopped
    torch.save({"target": 1000, "agents": [{"num_timesteps": 600}, {"num_timesteps": 250}]}, units.checkpoint_path(unit))
    assert units.checkpointed_steps_left(CONFIG, "full") == {str(unit[0]): 400, str(unit[1]): 750}
    assert costs.seeds_left(CONFIG, (2,)) == pytest.approx(1 - 850 / 12000)
    units.checkpoint_path(unit).with_suffix(".jobs").write_text(str(unit[0]))
    with pytest.raises(ValueError, match="names 1 jobs, its checkpoint holds 2 agents"):
        units.checkpointed_steps_left(CONFIG, "full")


def test_the_confirmatory_wall_times_come_from_the_run_logs(tmp_path):
    """A sweep's segments: one that ended, one cut by a session's end (it ends at the last load
    sample before the next start), and a sweep that found everything cached (left out)."""
    from renaissance.paper import costs

    (tmp_path / "log").write_text(
        "=== 2026-12-18T10:00:00Z start reacher published\n"
        "=== 2026-12-18T10:00:05Z end reacher published rc=0\n"
        "=== 2026-12-18T10:00:05Z start walker2d published\n"
        "=== 2026-12-18T13:00:00Z start reacher published\n"
        "=== 2026-12-18T13:00:01Z end reacher published rc=0\n"
        "=== 2026-12-18T13:00:01Z start walker2d published\n"
        "=== 2026-12-18T14:30:01Z end walker2d published rc=0\n")
    (tmp_path / "load").write_text(
        "2026-12-18T10:05:05Z 2.00 2.50 2.00 3/100 1\n"
        "2026-12-18T12:00:05Z 3.00 3.50 3.00 3/100 1\n"  # the last sample of the cut segment
        "2026-12-18T13:30:01Z 1.00 1.50 1.00 3/100 1\n")
    frame = costs.wall_times(tmp_path)
    assert list(frame["section"]) == ["walker2d"]
    row = frame.iloc[0]
    assert row["segments"] == 2 and bool(row["finished"]) and row["untimed segments"] == 0
    assert row["wall h"] == round((12.0 - (10 + 5 / 3600)) + 1.5, 2)
    assert row["load, mean"] == 2.5 and row["load, max"] == 3.5


def test_the_runs_rate_slows_the_bench_by_the_median_ratio_of_the_finished_sweeps():
    """Three sweeps with fresh seeds ran 1.2x, 1.5x and 3x slower than the bench's rate: the hours
    left of the sweep without fresh seeds are its bench-rate hours times the median, 1.5."""
    import math

    import pandas as pd

    table = pd.DataFrame({"CPU h per seed (fresh)": [0.6, 0.75, 3.0, float("nan")],
                          "CPU h per seed (bench rate)": [0.5, 0.5, 1.0, 0.4],
                          "left, wall h (bench rate)": [0.0, 0.0, 1.0, 4.0]})
    out = costs.at_the_runs_rate(table)
    assert list(out["fresh / bench"].round(6))[:3] == [1.2, 1.5, 3.0] and math.isnan(out["fresh / bench"].iloc[3])
    assert list(out["left, wall h (run's rate)"]) == pytest.approx([0.0, 0.0, 1.5, 6.0])
    assert table.shape[1] == 3  # the caller's table is left as it was
    none_yet = costs.at_the_runs_rate(table.assign(**{"CPU h per seed (fresh)": float("nan")}))
    assert none_yet["left, wall h (run's rate)"].isna().all()


def test_the_hours_left_are_summed_and_the_ratio_they_rest_on_is_named():
    """The line under ``costs``' table: sums over the sweeps at each rate, and the median, range
    and count of the ratios; with no fresh seed yet, it says the run's rate is not measured."""
    import pandas as pd

    table = costs.at_the_runs_rate(pd.DataFrame({
        "CPU h per seed (fresh)": [0.6, 0.75, 3.0, float("nan")],
        "CPU h per seed (bench rate)": [0.5, 0.5, 1.0, 0.4],
        "left, wall h (bench rate)": [0.0, 0.0, 1.0, 4.0],
        "left, wall h (scaled)": [0.0, 0.0, 2.0, 4.5]}))
    assert costs.hours_left(table) == (
        "left: 5.0 h at the bench's rates, 6.5 h scaled from the pilot's records, 7.5 h at the run's rate "
        "(the run's rate is the bench's times 1.50, the median of fresh / bench over 3 sweeps, 1.20-3.00)")
    none_yet = costs.at_the_runs_rate(table.assign(**{"CPU h per seed (fresh)": float("nan")}))
    assert costs.hours_left(none_yet) == "no sweep has a fresh seed yet: the run's rate is not measured"
