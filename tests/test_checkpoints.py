"""Population checkpoints: a unit killed mid-training (SIGKILL) resumes from its last checkpoint and
ends bitwise where an uninterrupted unit ends; a replayed simulator lands where it stood."""
import dataclasses
import os
import signal
import subprocess
import sys
import textwrap
import time
import types

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.vec_env import DummyVecEnv, VecFrameStack, VecNormalize

from renaissance.paper import configs
from renaissance.rl.population.trainer import Population
from renaissance.rl.protocol import start_job
from renaissance.rl.training import GLOBAL_RNG_LOCK, PPOConfig, one_thread
from renaissance.sweeps import jobs, units
from renaissance.sweeps.checkpoints import Checkpoint, _one_env

STEPS = 64 * 30
TINY = dataclasses.replace(configs.ReacherConfig(), parent_steps=STEPS, retrain_steps=STEPS, eval_episodes=1,
                           curve_every=64, seeds=(0,), trainer="population",
                           ppo=PPOConfig(n_steps=64, batch_size=32, n_epochs=1))
NORMALIZED = dataclasses.replace(TINY, ppo=dataclasses.replace(TINY.ppo, normalize_obs=True))
# dict observations (observation, achieved and desired goal): the replay is checked key by key
FETCH = dataclasses.replace(configs.FetchReachConfig(), parent_steps=STEPS, retrain_steps=STEPS, eval_episodes=1,
                            curve_every=64, seeds=(0,), ppo=PPOConfig(n_steps=64, batch_size=32, n_epochs=1))


def population(task):
    with GLOBAL_RNG_LOCK:
        starts = [start_job(task, 0, p) for p in ("parent 1", "parent 2")]
    return Population([s.model for s in starts], seeds=[s.seed for s in starts])


def final_state(pop, episodes):
    return {"episodes": episodes, **{n: p.detach().clone() for n, p in pop.params.items()},
            "adam": [v["exp_avg_sq"].clone() for v in pop.optimizer.state.values()],
            "steps": [m.num_timesteps for m in pop.models],
            # each env's Monitor, by value (its episode times are wall clock: not compared)
            "monitors": [[m.get_env().get_attr(k)[0] for k in ("episode_returns", "episode_lengths", "total_steps")]
                         for m in pop.models],
            # SB3's episode-info and success buffers (what its logger averages), window included
            "buffers": [([(e["r"], e["l"]) for e in m.ep_info_buffer], m.ep_info_buffer.maxlen,
                         list(m.ep_success_buffer), m.ep_success_buffer.maxlen) for m in pop.models]}


def same(a, b):
    assert a["episodes"] == b["episodes"] and a["steps"] == b["steps"] and a["monitors"] == b["monitors"]
    assert a["buffers"] == b["buffers"]
    for k in a:
        if isinstance(a[k], torch.Tensor):
            assert torch.equal(a[k], b[k]), k
    assert all(torch.equal(x, y) for x, y in zip(a["adam"], b["adam"]))


class Interrupted(Exception):
    pass


def uninterrupted_run(task):
    with one_thread():
        pop = population(task)
        episodes, _ = pop.learn(STEPS)
    return final_state(pop, episodes)


@pytest.mark.parametrize("task, stop_at", [(TINY, 3), (TINY, 17), (NORMALIZED, 3), (NORMALIZED, 17), (FETCH, 17)],
                         ids=["3-plain", "17-plain", "3-normalized", "17-normalized", "17-dict"])
def test_a_unit_stopped_at_a_fixed_rollout_resumes_bitwise(task, stop_at, tmp_path):
    """In-process and fast: the unit stops inside its loop at rollout ``stop_at`` (after that
    rollout's update, before its checkpoint), and a fresh unit from the same starts resumes from
    the checkpoint of the rollout before, ending bitwise where an uninterrupted unit ends."""
    expected = uninterrupted_run(task)
    path = tmp_path / "unit.pt"

    def stop(steps):
        if steps == stop_at * task.ppo.n_steps:
            raise Interrupted

    with one_thread(), pytest.raises(Interrupted):
        population(task).learn(STEPS, progress=stop, checkpoint=Checkpoint(path, every=1))
    saved = torch.load(path, weights_only=False)
    assert saved["agents"][0]["num_timesteps"] == (stop_at - 1) * task.ppo.n_steps
    with one_thread():
        resumed = population(task)
        episodes, _ = resumed.learn(STEPS, checkpoint=Checkpoint(path, every=1))
    same(final_state(resumed, episodes), expected)


def test_a_replayed_simulator_that_lands_elsewhere_is_refused(tmp_path):
    path = tmp_path / "unit.pt"

    def stop(steps):
        if steps == 5 * TINY.ppo.n_steps:
            raise Interrupted

    with one_thread(), pytest.raises(Interrupted):
        population(TINY).learn(STEPS, progress=stop, checkpoint=Checkpoint(path, every=1))
    state = torch.load(path, weights_only=False)
    state["agents"][0]["last_obs"] = state["agents"][0]["last_obs"] + 1.0  # not where the replay lands
    torch.save(state, path)
    with one_thread(), pytest.raises(RuntimeError, match="agent 0: the replayed simulator is not where the checkpoint"):
        population(TINY).learn(STEPS, checkpoint=Checkpoint(path, every=1))


@pytest.mark.parametrize("task", [TINY], ids=["plain"])
def test_a_killed_unit_resumes_bitwise(task, tmp_path):
    """One real SIGKILL of a child process mid-training (the in-process cases above cover the rest)."""
    # every side on one thread, as sweep jobs train: torch's thread count picks its kernels, and a
    # test run before this one may have left the process at another count than a fresh child's
    # (the networks' orthogonal initialisation, too, runs kernels that depend on the count)
    with one_thread():
        pop = population(task)
        episodes, _ = pop.learn(STEPS)
    uninterrupted = final_state(pop, episodes)

    path = tmp_path / "unit.pt"
    script = textwrap.dedent(f"""
        import dataclasses, sys
        sys.path.insert(0, {str(os.path.dirname(__file__))!r})
        from test_checkpoints import TINY, NORMALIZED, STEPS, population
        from renaissance.sweeps.checkpoints import Checkpoint
        from renaissance.rl.training import one_thread
        with one_thread():
            population({'NORMALIZED' if task is NORMALIZED else 'TINY'}).learn(STEPS, checkpoint=Checkpoint({str(path)!r}, every=1))
    """)
    child = subprocess.Popen([sys.executable, "-c", script], env={**os.environ, "RENAISSANCE_PROGRESS": "0"})
    try:
        deadline = time.time() + 120
        while not path.exists() and time.time() < deadline and child.poll() is None:
            time.sleep(0.05)
        time.sleep(0.3)  # a few rollouts on
        assert child.poll() is None, "the unit finished before it could be killed: raise STEPS"
        os.kill(child.pid, signal.SIGKILL)
        child.wait()
    finally:
        if child.poll() is None:
            child.kill()
    saved = torch.load(path, weights_only=False)
    done = saved["agents"][0]["num_timesteps"]
    assert 0 < done < STEPS, done  # killed mid-training, with a checkpoint behind it

    with one_thread():
        resumed = population(task)
        episodes, _ = resumed.learn(STEPS, checkpoint=Checkpoint(path, every=1))
    same(final_state(resumed, episodes), uninterrupted)


def test_a_checkpoint_interval_is_at_least_one_rollout(tmp_path):
    with pytest.raises(ValueError, match="^a checkpoint interval is at least one rollout, got 0$"):
        Checkpoint(tmp_path / "x.pt", every=0)


def test_a_checkpoint_is_due_every_so_many_rollouts(tmp_path):
    checkpoint = Checkpoint(tmp_path / "x.pt", every=4)
    assert [checkpoint.due() for _ in range(9)] == [False, False, False, True, False, False, False, True, False]
    assert Checkpoint(tmp_path / "y.pt").every == 4  # EVERY by default


def test_a_checkpoint_needs_one_env_dummy_vec_envs(tmp_path):
    make = lambda: gym.make("Pendulum-v1")  # noqa: E731
    for venv, name in ((DummyVecEnv([make, make]), "DummyVecEnv"), (VecNormalize(DummyVecEnv([make, make])), "DummyVecEnv"),
                       (VecFrameStack(DummyVecEnv([make]), 2), "VecFrameStack")):
        fake = types.SimpleNamespace(models=[types.SimpleNamespace(get_env=lambda venv=venv: venv)])
        with pytest.raises(ValueError, match=f"^a checkpoint needs one-env DummyVecEnvs \\(or VecNormalize over one\\), got {name}$"):
            Checkpoint(tmp_path / "x.pt").attach(fake)


def test_a_one_env_observation_loses_its_batch_axis_dict_or_not():
    assert np.array_equal(_one_env(np.array([[1.0, 2.0]])), [1.0, 2.0])
    found = _one_env({"observation": np.array([[1.0, 2.0]]), "desired_goal": np.array([[3.0]])})
    assert found.keys() == {"observation", "desired_goal"} and np.array_equal(found["desired_goal"], [3.0])


def test_a_checkpointed_unit_is_resumed_as_it_was_cut_whatever_finished_since(monkeypatch, tmp_path):
    """The partition of pending jobs changes as jobs finish (16 pending originals are cut 8 + 8, but
    were one unit of 16 when 32 were pending): a rerun keeps a checkpointed unit whole, so its
    checkpoint is found; without its listing, the rerun would cut it anew and start it over."""
    from renaissance.sweeps import jobs, units

    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    task = dataclasses.replace(configs.as_published(TINY), seeds=tuple(range(8)))
    for j in jobs.sweep_jobs(task, "smoke"):  # every parent and fresh arm finished: only the originals wait
        if not j.name.startswith("original"):
            j.dir.mkdir(parents=True)
            (j.dir / "result.json").write_text("{}")
    first = units.sweep_units(task, "smoke", workers=2, max_population=8)
    assert [len(u) for u in first] == [8, 8]
    in_flight = first[1]
    units.record_unit(in_flight)
    units.checkpoint_path(in_flight).write_bytes(b"a checkpoint")
    for j in first[0][:6]:  # meanwhile six jobs of the other unit finished
        (j.dir / "result.json").parent.mkdir(parents=True, exist_ok=True)
        (j.dir / "result.json").write_text("{}")
    again = units.sweep_units(task, "smoke", workers=2, max_population=8)
    assert again[0] == in_flight and units.checkpoint_path(again[0]).exists()
    rest = [j for u in again[1:] for j in u]
    assert sorted(map(str, rest)) == sorted(map(str, first[0][6:]))
    units.forget_unit(in_flight)
    units.checkpoint_path(in_flight).unlink()
    assert all(u != in_flight for u in units.sweep_units(task, "smoke", workers=2, max_population=8)), \
        "without its checkpoint a unit is cut anew"


def test_removing_a_checkpoint_that_is_gone_is_quiet(tmp_path):
    checkpoint = Checkpoint(tmp_path / "unit.pt")
    checkpoint.remove()  # nothing there: no error (a unit that finished before its first checkpoint)
    (tmp_path / "unit.pt").write_bytes(b"x")
    assert checkpoint.exists()
    checkpoint.remove()
    assert not checkpoint.exists()


def test_a_finished_unit_leaves_no_empty_checkpoint_folder_and_keeps_a_neighbours(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    found = jobs.sweep_jobs(TINY, "smoke")
    first, second = tuple(found[:2]), tuple(found[2:4])
    for unit in (first, second):
        units.record_unit(unit)
        units.checkpoint_path(unit).write_bytes(b"a checkpoint")
    folder = units.checkpoint_dir(TINY, "smoke")
    units.checkpoint_path(first).unlink()  # as a sweep does when the unit's results are stored
    units.forget_unit(first)
    assert folder.is_dir() and sorted(p.name for p in folder.iterdir()) == sorted(
        [units.checkpoint_path(second).name, units.checkpoint_path(second).with_suffix(".jobs").name])
    units.checkpoint_path(second).unlink()
    units.forget_unit(second)
    assert (tmp_path / "checkpoints").is_dir() and not any((tmp_path / "checkpoints").iterdir())
