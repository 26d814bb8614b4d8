"""The protocol: tiny sweeps, resuming, atomic results, clear errors."""
import dataclasses
import json
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from renaissance import experiment, tasks
from renaissance.experiment import ARMS, PARENTS, Job

TINY = dataclasses.replace(
    tasks.ReacherConfig(), parent_steps=128, retrain_steps=128, eval_episodes=1, curve_every=64, seeds=(0,),
    ppo=experiment.PPOConfig(n_steps=64, batch_size=32, n_epochs=1),
)


@pytest.fixture
def results_root(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    return tmp_path


def mtimes(task, scale):
    return {j.name: (j.dir / "result.json").stat().st_mtime_ns for j in experiment.sweep_jobs(task, scale) if j.done}


def test_interrupted_sweep_resumes_without_redoing_finished_jobs(results_root):
    with ThreadPoolExecutor(1) as ex:
        first = experiment.run_sweep(TINY, "test", executor=ex, max_workers=1, progress=False)
    assert set(first[0]) == set(PARENTS + ARMS)
    before = mtimes(TINY, "test")
    # simulate an interruption: two jobs never finished, one left a half-written temp file
    for name in ("fused", "naive averaging"):
        (Job(TINY, "test", 0, name).dir / "result.json").unlink()
    (Job(TINY, "test", 0, "fused").dir / ".result.json.x.tmp").write_text('{"half": ')
    assert experiment.load_results(TINY, "test") == {}  # an incomplete seed is not a result
    ran = []
    original = experiment.retrain_arm

    def spy(job):
        ran.append(job.name)
        return original(job)

    experiment.retrain_arm = spy
    try:
        with ThreadPoolExecutor(1) as ex:
            again = experiment.run_sweep(TINY, "test", executor=ex, max_workers=1, progress=False)
    finally:
        experiment.retrain_arm = original
    assert sorted(ran) == ["fused", "naive averaging"]
    after = mtimes(TINY, "test")
    assert all(after[n] == before[n] for n in before if n not in ran)
    assert set(again[0]) == set(PARENTS + ARMS)
    r = again[0]["fused"]
    assert len(r["eval_after"]) == 1 and r["grid"] == [64, 128]
    json.dumps(r)  # plain JSON


def test_process_pool_sweep_matches_in_process_results(results_root):
    """The default executor (spawned processes) gives the same results as running in-process."""
    task = dataclasses.replace(TINY, name="reacher-pool")
    with ThreadPoolExecutor(1) as ex:
        local = experiment.run_sweep(task, "a", executor=ex, max_workers=1, progress=False)
    pooled = experiment.run_sweep(task, "b", progress=False)
    for name in PARENTS + ARMS:
        assert pooled[0][name]["episodes"] == local[0][name]["episodes"], name
        assert pooled[0][name]["eval_after" if name in ARMS else "eval_own"] == \
            local[0][name]["eval_after" if name in ARMS else "eval_own"], name


def test_curve_on_grid_and_threshold():
    episodes = [(50, 1.0, 50), (100, 3.0, 50), (150, 5.0, 50), (300, 9.0, 50)]
    grid, curve = experiment.curve_on_grid(episodes, 300, 100)
    assert grid == [100, 200, 300]
    assert curve[0] == 2.0 and curve[1] == 5.0 and curve[2] == 9.0
    assert experiment.steps_to_threshold(grid, curve, 4.0) == 200
    assert experiment.steps_to_threshold(grid, curve, 10.0) is None
    _, gap = experiment.curve_on_grid(episodes, 400, 100)
    assert np.isnan(gap[3])


def test_config_key_ignores_seeds_and_tracks_everything_else():
    assert TINY.key() == dataclasses.replace(TINY, seeds=(3, 4)).key()
    assert TINY.key() != dataclasses.replace(TINY, retrain_steps=256).key()
    assert TINY.key() != dataclasses.replace(TINY, ppo=dataclasses.replace(TINY.ppo, learning_rate=1e-3)).key()


def test_unknown_scale_is_an_error():
    with pytest.raises(ValueError, match="unknown scale"):
        tasks.for_scale(tasks.ReacherConfig(), "medium")


def test_sweep_with_observation_normalisation(results_root):
    task = dataclasses.replace(TINY, name="reacher-norm", ppo=dataclasses.replace(TINY.ppo, normalize_obs=True))
    with ThreadPoolExecutor(1) as ex:
        res = experiment.run_sweep(task, "test", executor=ex, max_workers=1, progress=False)
    assert set(res[0]) == set(PARENTS + ARMS)
    p1 = experiment.load_job_model(task, "test", 0, "parent 1")[1]
    p2 = experiment.load_job_model(task, "test", 0, "parent 2")[1]
    assert p1 is not None and p2 is not None and not np.allclose(p1.mean, p2.mean)
    # the fused arm's statistics started from the parents' pooled ones and kept updating
    fused_stats = experiment.load_job_model(task, "test", 0, "fused")[1]
    assert fused_stats.count > p1.count + p2.count
