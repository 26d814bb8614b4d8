"""Sweeps: tiny protocols end to end, resuming, failures, the process pool and Dask agreeing."""
import dataclasses
import json
import os
import shutil
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from renaissance.analysis import summaries
from renaissance.paper import configs
from renaissance.paper.configs import ARMS, PARENTS
from renaissance.rl import protocol, taskconfig, tasks
from renaissance.rl.results import JobResult
from renaissance.rl.training import PPOConfig
from renaissance.sweeps import executors, jobs, listing, sweep, units
from renaissance.sweeps.jobs import Job

TINY = dataclasses.replace(
    configs.ReacherConfig(), parent_steps=128, retrain_steps=128, eval_episodes=1, curve_every=64, seeds=(0,),
    ppo=PPOConfig(n_steps=64, batch_size=32, n_epochs=1),
)


@pytest.fixture
def results_root(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    return tmp_path


@pytest.fixture(scope="module")
def finished_tiny(tmp_path_factory):
    """One finished tiny sweep of ``TINY`` (scale "test", trained in this process), shared by the
    tests that need one: (its data folder, its results). A test copies the folder into its own
    ``results_root`` (``copy_finished``) before it changes anything."""
    root = tmp_path_factory.mktemp("finished")
    with pytest.MonkeyPatch.context() as mp, ThreadPoolExecutor(1) as ex:
        mp.setenv("RENAISSANCE_DATA", str(root))
        results = sweep.run_sweep(TINY, "test", executor=ex, max_workers=1, progress=False)
    return root, results


def copy_finished(finished_tiny, results_root):
    """The shared sweep's files in this test's data folder (modification times kept); its results."""
    shutil.copytree(finished_tiny[0], results_root, dirs_exist_ok=True)
    return finished_tiny[1]


def mtimes(task, scale):
    return {j.name: (j.dir / "result.json").stat().st_mtime_ns for j in jobs.sweep_jobs(task, scale) if j.done}


def test_interrupted_sweep_resumes_without_redoing_finished_jobs(results_root, finished_tiny):
    first = copy_finished(finished_tiny, results_root)
    assert set(first[0]) == set(PARENTS + ARMS)
    before = mtimes(TINY, "test")
    # simulate an interruption: two jobs never finished, one left a half-written temp file
    for name in ("fused", "naive averaging"):
        (Job(TINY, "test", 0, name).dir / "result.json").unlink()
    (Job(TINY, "test", 0, "fused").dir / ".result.json.x.tmp").write_text('{"half": ')
    assert jobs.load_results(TINY, "test") == {}  # an incomplete seed is not a result
    ran = []
    original = protocol.retrain_arm

    def spy(task, seed, name, parents):
        ran.append(name)
        return original(task, seed, name, parents)

    protocol.retrain_arm = spy
    try:
        with ThreadPoolExecutor(1) as ex:
            again = sweep.run_sweep(TINY, "test", executor=ex, max_workers=1, progress=False)
    finally:
        protocol.retrain_arm = original
    assert sorted(ran) == ["fused", "naive averaging"]
    after = mtimes(TINY, "test")
    assert all(after[n] == before[n] for n in before if n not in ran)
    assert set(again[0]) == set(PARENTS + ARMS)
    r = again[0]["fused"]
    assert len(r.eval_after) == 1 and r.grid == [64, 128]
    assert JobResult.from_json(json.loads(json.dumps(r.to_json()))).to_json().keys() == r.to_json().keys()  # plain JSON, and back


def test_process_pool_sweep_matches_in_process_results(results_root, finished_tiny):
    """The default executor (spawned processes) gives the same results as running in-process."""
    local = finished_tiny[1]
    pooled = sweep.run_sweep(TINY, "pool", progress=False)
    for name in PARENTS + ARMS:
        assert pooled[0][name].episodes == local[0][name].episodes, name
        assert pooled[0][name].returns("eval_after" if name in ARMS else "eval_own") == \
            local[0][name].returns("eval_after" if name in ARMS else "eval_own"), name



@pytest.mark.parametrize("trainer", ["population", "sb3"])
def test_units_run_in_threads_at_once_train_as_they_do_one_after_another(trainer):
    """SB3 seeds and draws from process-global generators: a thread-pool sweep (tests, a Dask
    worker with several threads) must give each agent the initialisation and training it gets alone."""
    task = dataclasses.replace(TINY, seeds=(0, 1), init="shared", trainer=trainer)
    seed_units = [[Job(task, "test", seed, p) for p in PARENTS] for seed in task.seeds]
    alone = [sweep.execute_unit(u, [None, None]) for u in seed_units]
    with ThreadPoolExecutor(2) as ex:
        together = list(ex.map(lambda u: sweep.execute_unit(u, [None, None]), seed_units))
    for unit, got in zip(seed_units, together):
        expected = alone[seed_units.index(unit)]
        for (r, a), (r0, a0) in zip(got, expected):
            assert r.episodes == r0.episodes and r.eval_own == r0.eval_own, unit
            assert a.load()[0].policy.state_dict().keys() == a0.load()[0].policy.state_dict().keys()
            for k, v in a.load()[0].policy.state_dict().items():
                assert np.array_equal(v.numpy(), a0.load()[0].policy.state_dict()[k].numpy()), (unit, k)

def test_curve_on_grid_and_threshold():
    episodes = [(50, 1.0, 50), (100, 3.0, 50), (150, 5.0, 50), (300, 9.0, 50)]
    grid, curve = protocol.curve_on_grid(episodes, 300, 100)
    assert grid == [100, 200, 300]
    assert curve[0] == 2.0 and curve[1] == 5.0 and curve[2] == 9.0
    assert summaries.steps_to_threshold(grid, curve, 4.0) == 200
    assert summaries.steps_to_threshold(grid, curve, 10.0) is None
    _, gap = protocol.curve_on_grid(episodes, 400, 100)
    assert np.isnan(gap[3])


def test_config_key_ignores_seeds_and_tracks_everything_else():
    assert TINY.key() == dataclasses.replace(TINY, seeds=(3, 4)).key()
    assert TINY.key() != dataclasses.replace(TINY, retrain_steps=256).key()
    assert TINY.key() != dataclasses.replace(TINY, ppo=dataclasses.replace(TINY.ppo, learning_rate=1e-3)).key()


def test_unknown_scale_is_an_error():
    with pytest.raises(ValueError, match="unknown scale"):
        tasks.for_scale(configs.ReacherConfig(), "medium")


def test_sweep_with_observation_normalisation(results_root):
    task = dataclasses.replace(TINY, name="reacher-norm", ppo=dataclasses.replace(TINY.ppo, normalize_obs=True))
    with ThreadPoolExecutor(1) as ex:
        res = sweep.run_sweep(task, "test", executor=ex, max_workers=1, progress=False)
    assert set(res[0]) == set(PARENTS + ARMS)
    p1 = jobs.load_job_model(task, "test", 0, "parent 1")[1]
    p2 = jobs.load_job_model(task, "test", 0, "parent 2")[1]
    assert p1 is not None and p2 is not None and not np.allclose(p1.mean, p2.mean)
    # the fused arm's statistics started from the parents' pooled ones and kept updating
    fused_stats = jobs.load_job_model(task, "test", 0, "fused")[1]
    assert fused_stats.count > p1.count + p2.count


def without_timings(results):
    return {s: {n: {k: v for k, v in r.to_json().items() if k not in ("seconds", "steps_per_second")} for n, r in by_job.items()}
            for s, by_job in results.items()}


def cached_files(task, scale):
    return {j.name: {f: (j.dir / f).read_bytes() for f in ("model.zip",) if (j.dir / f).exists()}
            for j in jobs.sweep_jobs(task, scale)}


def test_dask_local_cluster_sweep_matches_the_sweep_run_in_process(results_root, finished_tiny):
    """Real worker processes with no filesystem of their own: same results and same models as the
    shared sweep trained in this process (which the local pool matches, above)."""
    local = copy_finished(finished_tiny, results_root)
    with executors.dask_executor("local", n_workers=2) as (executor, threads):
        assert threads == 2
        on_dask = sweep.run_sweep(TINY, "dask", executor=executor, max_workers=threads, progress=False)
    assert without_timings(on_dask) == without_timings(local)
    from renaissance.fusion.policies import actor_layers

    for name in PARENTS + ARMS:
        a = jobs.load_job_model(TINY, "test", 0, name)[0]
        b = jobs.load_job_model(TINY, "dask", 0, name)[0]
        for (wa, ba), (wb, bb) in zip(actor_layers(a), actor_layers(b)):
            assert np.array_equal(wa, wb) and np.array_equal(ba, bb), name


def test_unreachable_dask_scheduler_is_one_clear_error():
    with pytest.raises(ValueError, match="cannot reach a Dask scheduler at tcp://127.0.0.1:9"):
        with executors.dask_executor("tcp://127.0.0.1:9", connect_timeout=2):
            pass


def test_a_failing_job_loses_only_itself_and_its_dependants(results_root, monkeypatch):
    task = dataclasses.replace(TINY, name="reacher-fail")
    original = protocol.train_parent

    def parent_2_dies(task_, seed, name):
        if name == "parent 2":
            raise RuntimeError("simulated crash\nsecond line of a traceback")
        return original(task_, seed, name)

    monkeypatch.setattr(protocol, "train_parent", parent_2_dies)
    lines = []
    with ThreadPoolExecutor(1) as ex, pytest.raises(sweep.SweepError) as err:
        sweep.run_sweep(task, "test", executor=ex, max_workers=1, progress=False, log=lines.append)
    assert [line.split(" ", 1)[1] for line in lines] == [  # a background run's log: what runs, what ended
        "reacher-fail seed 0: parent 1 started (1 job)",
        "reacher-fail seed 0: parent 1 done (1/7 jobs)",
        "reacher-fail seed 0: parent 2 started (1 job)",
        "reacher-fail seed 0: parent 2 FAILED: RuntimeError: simulated crash",
        "reacher-fail seed 0: new started (1 job)",
        "reacher-fail seed 0: new done (2/7 jobs)",
    ]
    message = str(err.value)
    assert "reacher-fail seed 0 parent 2: RuntimeError: simulated crash" in message
    assert "second line" not in message
    assert "reacher-fail seed 0 fused: not run: a parent failed" in message
    done = {j.name for j in jobs.sweep_jobs(task, "test") if j.done}
    assert done == {"parent 1", "new"}  # what did not need parent 2 ran and is cached
    monkeypatch.setattr(protocol, "train_parent", original)
    with ThreadPoolExecutor(1) as ex:
        res = sweep.run_sweep(task, "test", executor=ex, max_workers=1, progress=False)  # the rerun resumes
    assert set(res[0]) == set(PARENTS + ARMS)


def test_execute_needs_no_filesystem_and_store_marks_done_last(results_root, tmp_path):
    task = dataclasses.replace(TINY, name="reacher-pure")
    result, artifact = sweep.execute(Job(task, "test", 0, "parent 1"))
    assert not any(results_root.rglob("*.zip"))  # nothing written by the worker side
    assert set(artifact.files) == {"model.zip"}
    job = Job(task, "test", 0, "parent 1")
    sweep.store(job, result, artifact)
    assert job.done and (job.dir / "model.zip").read_bytes() == artifact.files["model.zip"]
    with pytest.raises(ValueError, match="needs the artifacts of all 2 parents"):
        sweep.execute(Job(task, "test", 0, "fused"), None)


CRASHY = '''
import os
from gymnasium.envs.classic_control.pendulum import PendulumEnv
from gymnasium.envs.registration import register, registry


class CrashEnv(PendulumEnv):
    def __init__(self, die=False, render_mode=None):
        super().__init__(render_mode=render_mode)
        self.die = die

    def step(self, action):
        if self.die:
            os._exit(3)  # the worker process dies, as on a segfault in the physics or an out-of-memory kill
        return super().step(action)


if "Crash-v0" not in registry:
    register(id="Crash-v0", entry_point=CrashEnv, max_episode_steps=200)
'''


@pytest.fixture
def crashing_task(tmp_path, monkeypatch):
    """Parent 2's environment kills whatever process steps it; everything else is Pendulum."""
    (tmp_path / "crashy_env.py").write_text(CRASHY)
    monkeypatch.syspath_prepend(str(tmp_path))  # spawned workers inherit the parent's sys.path
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))  # and Dask's nannies the environment
    return dataclasses.replace(TINY, name="crashy", env_id="crashy_env:Crash-v0", parent_kwargs=(
        (("die", False),), (("die", True),)), new_kwargs=(("die", False),), threshold=None)


@pytest.mark.parametrize("engine", ["pool", "dask"])
def test_a_dying_worker_loses_its_job_alone(results_root, crashing_task, engine):
    if engine == "pool":
        with pytest.raises(sweep.SweepError) as err:
            sweep.run_sweep(crashing_task, engine, progress=False)
    else:
        with executors.dask_executor("local", n_workers=2) as (executor, threads), pytest.raises(sweep.SweepError) as err:
            sweep.run_sweep(crashing_task, engine, executor=executor, max_workers=threads, progress=False)
    message = str(err.value)
    assert "crashy seed 0 parent 2: " in message, message
    assert "crashy seed 0 parent 1" not in message and "crashy seed 0 new:" not in message
    done = {j.name for j in jobs.sweep_jobs(crashing_task, engine) if j.done}
    assert done == {"parent 1", "new"}


def test_population_trainer_sweep_is_cached_apart_deterministic_and_resumable(results_root):
    task = dataclasses.replace(TINY, name="reacher-pop", trainer="population")
    assert task.key() != dataclasses.replace(task, trainer="sb3").key()
    assert dataclasses.replace(task, trainer="sb3").key() == dataclasses.replace(TINY, name="reacher-pop").key()
    assert [len(u) for u in units.sweep_units(task, "test")] == [2, 3, 2]  # arms over both workers
    with ThreadPoolExecutor(1) as ex:
        first = sweep.run_sweep(task, "test", executor=ex, max_workers=1, progress=False)
    assert {r.trainer for r in first[0].values()} == {"population"}
    assert first[0]["parent 1"].population_size == 2 and first[0]["fused"].population_size == 5  # one worker
    assert first[0]["fused"].unit == [f"reacher-pop seed 0 {a}" for a in ARMS] and first[0]["fused"].ballast == 0
    # an interrupted unit reruns whole, and reproduces exactly what it had made
    fused_dir = Job(task, "test", 0, "fused").dir
    before = {f: (fused_dir / f).read_bytes() for f in ("result.json", "model.zip")}
    kept = (Job(task, "test", 0, "new").dir / "result.json").stat().st_mtime_ns
    (fused_dir / "result.json").unlink()
    with ThreadPoolExecutor(1) as ex:
        again = sweep.run_sweep(task, "test", executor=ex, max_workers=1, progress=False)
    assert (Job(task, "test", 0, "new").dir / "result.json").stat().st_mtime_ns == kept
    assert again[0]["fused"].unit == ["reacher-pop seed 0 fused"] and again[0]["fused"].ballast == 1
    # alone (beside its ballast twin) it reproduces what it made among five
    unit_fields = ("unit", "ballast", "population_size")
    strip = lambda r: {k: v for k, v in r.items() if "seconds" not in k and "per_second" not in k and k not in unit_fields}  # noqa: E731
    assert strip(again[0]["fused"].to_json()) == strip(json.loads(before["result.json"]))
    from renaissance.fusion.policies import actor_layers

    a = jobs.load_job_model(task, "test", 0, "fused")[0]
    import io

    from stable_baselines3 import PPO

    b = PPO.load(io.BytesIO(before["model.zip"]), device="cpu")
    for (wa, _), (wb, _) in zip(actor_layers(a), actor_layers(b)):
        assert np.array_equal(wa, wb)


def test_unknown_trainer_is_an_error():
    with pytest.raises(ValueError, match="unknown trainer 'jax'"):
        dataclasses.replace(TINY, trainer="jax")


def test_an_extra_arm_runs_beside_finished_jobs_from_the_same_parents(results_root, finished_tiny):
    base = TINY
    copy_finished(finished_tiny, results_root)
    before = mtimes(base, "test")
    extra = dataclasses.replace(base, extra_arms=("one-shot: naive averaging + correction",))
    assert extra.key() == base.key()  # the same directory: the other jobs are reused
    with ThreadPoolExecutor(1) as ex:
        res = sweep.run_sweep(extra, "test", executor=ex, max_workers=1, progress=False)
    arm = res[0]["one-shot: naive averaging + correction"]
    assert len(arm.eval_after) == 1 and arm.eval_before != res[0]["naive averaging"].eval_before
    assert all(mtimes(base, "test")[n] == t for n, t in before.items())  # nothing else ran again
    with pytest.raises(ValueError, match="unknown extra arm 'one-shot: magic'"):
        dataclasses.replace(base, extra_arms=("one-shot: magic",))


def test_sweep_command_line_takes_extra_arms_and_rejects_unknown_ones(monkeypatch, capsys):
    from renaissance.__main__ import main

    seen = []
    monkeypatch.setattr(sweep, "run_sweep", lambda config, scale, max_workers, log, parents_only, max_population=None: seen.append(config) or {})
    assert main(["sweep", "reacher", "--scale", "smoke", "--extra-arm", "naive averaging + correction",
                 "--extra-arm", "activations-OT"]) == 0
    assert seen[0].extra_arms == ("one-shot: naive averaging + correction", "one-shot: activations-OT")
    assert seen[0].key() == configs.section_config("reacher", "smoke").key()  # the five arms' jobs are reused
    with pytest.raises(SystemExit) as exit_:
        main(["sweep", "reacher", "--extra-arm", "magic"])
    assert exit_.value.code == 2 and "invalid choice: 'magic'" in capsys.readouterr().err


def test_parents_only_trains_the_parents_and_a_later_sweep_the_arms_from_them(results_root, monkeypatch, capsys):
    from renaissance.__main__ import main

    task = dataclasses.replace(TINY, name="reacher-parents-only", seeds=(0, 1))
    with ThreadPoolExecutor(1) as ex:
        parents = sweep.run_sweep(task, "test", executor=ex, max_workers=1, progress=False, parents_only=True)
    assert {s: set(r) for s, r in parents.items()} == {0: set(PARENTS), 1: set(PARENTS)}
    assert not any(j.done for j in jobs.sweep_jobs(task, "test") if not j.is_parent)
    assert jobs.load_results(task, "test") == {}  # no seed is complete yet
    before = mtimes(task, "test")
    with ThreadPoolExecutor(1) as ex:
        full = sweep.run_sweep(task, "test", executor=ex, max_workers=1, progress=False)
    assert set(full[0]) == set(full[1]) == set(PARENTS + ARMS)
    assert all(mtimes(task, "test")[n] == t for n, t in before.items())  # the parents did not train again

    seen = []
    monkeypatch.setattr(sweep, "run_sweep", lambda config, scale, max_workers, log, parents_only, max_population=None:
                        seen.append(parents_only) or {0: {}})
    assert main(["sweep", "reacher", "--scale", "smoke", "--parents-only"]) == 0
    assert seen == [True] and "1/1 seeds with both parents" in capsys.readouterr().out


def test_job_folders_are_distinct_and_portable():
    from renaissance.rl.taskconfig import ONE_SHOT, ONE_SHOT_VARIANTS

    names = PARENTS + ARMS + tuple(ONE_SHOT + v for v in ONE_SHOT_VARIANTS)
    folders = [jobs.job_folder(n) for n in names]
    assert len(set(folders)) == len(names)
    assert not any(set(f) & set('<>:"/\\|?* ') for f in folders)  # a Windows checkout holds them
    assert jobs.job_folder("original 1") == "original_1"  # committed results' folders did not move


def test_seeds_with_parents_lists_only_seeds_whose_two_parents_are_done(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    config = dataclasses.replace(configs.section_config("reacher", "smoke"), seeds=(0, 1, 2))
    for seed, parents in ((0, ("parent 1", "parent 2")), (1, ("parent 1",))):
        for name in parents:
            d = jobs.job_dir(config, "smoke", seed, name)
            d.mkdir(parents=True)
            (d / "result.json").write_text("{}")
    assert jobs.seeds_with_parents(config, "smoke") == [0]


def test_a_smoke_sweep_runs_in_this_process_and_reports_a_jobs_own_error(results_root, monkeypatch):
    def no_pool(*args, **kwargs):
        raise AssertionError("a smoke-scale sweep must not start worker processes")

    monkeypatch.setattr(sweep, "ProcessPoolExecutor", no_pool)
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        results = sweep.run_sweep(TINY, "smoke", progress=False)
        # the jobs train on one thread, and the notebook that ran them keeps its own count
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(threads)
    assert set(results[0]) == set(PARENTS + ARMS)
    broken = dataclasses.replace(TINY, name="broken", parent_kwargs=((("quadrants", (5,)),), (("quadrants", (2,)),)))
    # a bad variant fails before any job, naming the variant (it used to fail inside its job)
    with pytest.raises(ValueError, match=r"broken, parent 1: gym.make\(.*quadrants must be distinct"):
        sweep.run_sweep(broken, "smoke", progress=False)


def test_a_config_or_env_from_main_runs_in_this_process_instead_of_killing_workers(results_root, monkeypatch):
    import gymnasium as gym

    local_class = dataclasses.dataclass(frozen=True)(type("MassConfig", (configs.ReacherConfig,), {"__module__": "__main__"}))
    base = dataclasses.replace(TINY, name="local")
    local = local_class(**{f.name: getattr(base, f.name) for f in dataclasses.fields(base)})
    assert "MassConfig is defined in __main__" in executors.needs_this_process(local)
    assert executors.needs_this_process(TINY) is None

    def no_pool(*args, **kwargs):
        raise AssertionError("workers could not import this config: it must run in this process")

    monkeypatch.setattr(sweep, "ProcessPoolExecutor", no_pool)
    lines = []
    results = sweep.run_sweep(local, "test", progress=False, log=lines.append)
    assert set(results[0]) == set(PARENTS + ARMS) and "running in this process" in lines[0]

    def make_local(**kwargs):
        return gym.make("renaissance/ReacherQuadrants-v0", **kwargs).unwrapped

    make_local.__module__ = "__main__"
    gym.register("mainns/Local-v0", entry_point=make_local)
    try:
        reason = executors.needs_this_process(dataclasses.replace(TINY, env_id="mainns/Local-v0"))
    finally:
        del gym.registry["mainns/Local-v0"]
    assert reason == "its env mainns/Local-v0 is registered from __main__"


def test_kwargs_given_as_dicts_become_the_sorted_tuples_of_the_committed_keys():
    c = dataclasses.replace(configs.Walker2dConfig(),
                            parent_kwargs=({"power_coefs": {"foot_left_joint": 10.0, "foot_joint": 40.0}},
                                           {"power_coefs": {"foot_joint": 20.0, "foot_left_joint": 25.0}}),
                            new_kwargs={"power_coefs": {"foot_joint": 30.0, "foot_left_joint": 30.0}})
    assert c == configs.Walker2dConfig() and c.key() == configs.Walker2dConfig().key()
    hash(c)  # usable as a Job's field
    with pytest.raises(ValueError, match="2 to 49 parents"):
        dataclasses.replace(TINY, parent_kwargs=({"quadrants": (1,)},))
    with pytest.raises(ValueError, match="keyword arguments must be a dict"):
        dataclasses.replace(TINY, new_kwargs=("quadrants",))


def test_three_parents_train_fuse_and_retrain_with_an_original_arm_each(results_root):
    three = dataclasses.replace(TINY, name="reacher-3", parent_kwargs=(*TINY.parent_kwargs, {"quadrants": (3,)}))
    assert taskconfig.parents_of(three) == ("parent 1", "parent 2", "parent 3")
    assert taskconfig.arms_of(three) == ("new", "fused", "original 1", "original 2", "original 3", "naive averaging")
    assert taskconfig.arms_of(TINY) == ARMS and taskconfig.parents_of(TINY) == PARENTS  # the paper's two: unchanged
    assert three.key() != TINY.key() and list(three.domains()) == ["parent 1", "parent 2", "parent 3", "new domain"]
    with ThreadPoolExecutor(1) as ex:
        results = sweep.run_sweep(three, "test", executor=ex, max_workers=1, progress=False)
    seed0 = results[0]
    assert set(seed0) == set(taskconfig.parents_of(three) + taskconfig.arms_of(three))
    assert seed0["parent 3"].env_kwargs == {"quadrants": [3]}  # read back from result.json
    # "original 3" starts from parent 3: before retraining it plays parent 3's new-domain episodes
    assert seed0["original 3"].eval_before == seed0["parent 3"].eval_new
    assert protocol.seed_of(0, "parent 3") == 3 and taskconfig.original_index("original 3") == 2
    with pytest.raises(ValueError, match="2 to 49 parents"):
        dataclasses.replace(TINY, parent_kwargs=TINY.parent_kwargs[:1])


def test_own_tasks_write_apart_from_the_papers_results_with_their_config_beside_them(results_root, monkeypatch):
    mine = dataclasses.replace(TINY, name="my-reacher")
    assert jobs.sweep_dir(TINY, "test").is_relative_to(results_root / "results")  # a paper section
    assert jobs.sweep_dir(mine, "test") == results_root / "runs" / "my-reacher" / "test" / mine.key()
    monkeypatch.setenv("RENAISSANCE_RUNS", str(results_root / "elsewhere"))
    assert jobs.sweep_dir(mine, "test").is_relative_to(results_root / "elsewhere")
    with ThreadPoolExecutor(1) as ex:
        sweep.run_sweep(mine, "test", executor=ex, max_workers=1, progress=False)
    config = json.loads((jobs.sweep_dir(mine, "test") / "config.json").read_text())
    assert config["key"] == mine.key() and config["config"]["name"] == "my-reacher"
    assert config["class"] == "renaissance.paper.configs.ReacherConfig"
    [run] = listing.list_sweeps()
    assert run["task"] == "my-reacher" and run["seeds complete"] == 1 and run["jobs finished"] == 7


def test_a_population_cap_bounds_every_unit_and_covers_every_pending_job(results_root):
    task = dataclasses.replace(TINY, trainer="population", seeds=tuple(range(6)))
    free = units.sweep_units(task, "test", workers=2)
    assert [len(u) for u in free] == [6, 6, 15, 15]  # the 12 parents, then the 30 arms, over two workers
    capped = units.sweep_units(task, "test", workers=2, max_population=4)
    # 12 parents under a cap of 4 need 3 units; 4 of 3 keep both workers busy to the end
    assert [len(u) for u in capped] == [3, 3, 3, 3] + [4, 4, 4, 4, 4, 4, 3, 3]
    assert [len(u) for u in units.sweep_units(task, "test", workers=3, max_population=4)] == [4] * 3 + [4] * 3 + [3] * 6
    assert sorted(map(str, (j for u in capped for j in u))) == sorted(map(str, (j for u in free for j in u)))
    with pytest.raises(ValueError, match="max_population must be at least 2"):
        units.sweep_units(task, "test", max_population=1)


def test_a_population_sweep_checkpoints_its_units_and_leaves_no_checkpoint_behind(results_root, monkeypatch):
    from renaissance.sweeps import checkpoints

    saved = []
    real = checkpoints.Checkpoint.save
    monkeypatch.setattr(checkpoints, "EVERY", 1)
    monkeypatch.setattr(checkpoints.Checkpoint, "save", lambda self, *a: (saved.append(self.path), real(self, *a)))
    task = dataclasses.replace(TINY, trainer="population", parent_steps=256, retrain_steps=256)
    with ThreadPoolExecutor(1) as ex:  # not our pool: no checkpoints
        sweep.run_sweep(task, "test", executor=ex, max_workers=1, progress=False)
    assert saved == []
    for j in jobs.sweep_jobs(task, "test"):
        (j.dir / "result.json").unlink()
    sweep.run_sweep(task, "test", executor=executors.InlineExecutor(), max_workers=1, progress=False)
    assert saved and all(p.is_relative_to(results_root / "checkpoints") for p in saved)
    assert not list((results_root / "checkpoints").rglob("*.pt"))  # each removed once its unit was stored


def test_an_env_registered_in_ones_own_module_trains_in_worker_processes(results_root):
    """The id is registered in this process only (tests/own_envs.py): the pool's workers get its
    registration from the driver, and train (no 'Namespace own not found' in every worker)."""
    import own_envs  # noqa: F401  (registers own/Pendulum-v0 here, and only here)

    task = taskconfig.TaskConfig(name="own-pendulum", env_id="own/Pendulum-v0", parent_kwargs=({"g": 9.0}, {"g": 11.0}),
                               new_kwargs={"g": 10.0}, parent_steps=128, retrain_steps=128, eval_episodes=1,
                               curve_every=64, seeds=(0,), ppo=PPOConfig(n_steps=64, batch_size=32, n_epochs=1))
    assert executors.registration_of("own/Pendulum-v0")["entry_point"].endswith("PendulumEnv")
    assert executors.registration_of("renaissance/ReacherQuadrants-v0") is None
    results = sweep.run_sweep(task, "test", max_workers=2, progress=False)
    assert set(results[0]) == set(PARENTS + ARMS)


def test_bad_values_fail_before_any_folder_or_process_exists(results_root):
    with pytest.raises(ValueError, match="TaskConfig.threshold must be None or a finite number"):
        dataclasses.replace(TINY, threshold="-900")
    with pytest.raises(ValueError, match=r"TaskConfig.parent_steps must be a positive int .* got 4000.0 \(float\)"):
        dataclasses.replace(TINY, parent_steps=4e3)
    with pytest.raises(ValueError, match="TaskConfig.seeds must be a non-empty sequence"):
        dataclasses.replace(TINY, seeds=3)
    with pytest.raises(ValueError, match="parent 1's keyword arguments must be a dict"):
        dataclasses.replace(TINY, parent_kwargs=[6.0, 10.0])
    with pytest.raises(ValueError, match="PPOConfig.gamma must be a number in"):
        PPOConfig(gamma=1.5)
    from renaissance.analysis import section

    with pytest.raises(ValueError, match="unknown scale 'medium'"):
        section.train_or_read(TINY, "medium")
    typo = dataclasses.replace(TINY, new_kwargs=(("quadrantz", (1,)),))
    with pytest.raises(ValueError, match=r"reacher, new domain: gym.make\(.*unexpected keyword argument 'quadrantz'"):
        sweep.run_sweep(typo, "test")
    unknown = dataclasses.replace(TINY, env_id="nowhere/Env-v0")
    with pytest.raises(ValueError, match="register 'nowhere/Env-v0' in an importable module"):
        sweep.run_sweep(unknown, "test")
    assert not (results_root / "results").exists()  # no folder was made


def test_a_results_root_that_cannot_be_written_is_one_line_and_exit_code_2(tmp_path, monkeypatch, capsys):
    from renaissance.__main__ import main
    from renaissance.sweeps import preflight

    afile = tmp_path / "afile"
    afile.write_text("")
    monkeypatch.setenv("RENAISSANCE_DATA", str(afile))
    assert main(["sweep", "reacher", "--scale", "smoke"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is a file, not a folder" in err[0]
    locked = tmp_path / "locked"
    locked.mkdir()
    monkeypatch.setenv("RENAISSANCE_DATA", str(locked / "data"))
    # this machine's tests run as root, whom permissions do not stop: the check asks os.access
    monkeypatch.setattr(preflight.os, "access", lambda path, mode: os.fspath(path) != os.fspath(locked))
    assert main(["sweep", "reacher", "--scale", "smoke"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not writable" in err[0] and not (locked / "data").exists()
    monkeypatch.undo()
    monkeypatch.setenv("RENAISSANCE_DATA", "/proc/renaissance-data")  # exists, is a folder, takes no folder
    assert main(["sweep", "reacher", "--scale", "smoke"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: results root /proc/renaissance-data/results: /proc is not writable")


def test_ctrl_c_says_what_is_kept_and_how_to_resume(results_root, monkeypatch, capsys):
    from renaissance.__main__ import main

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep, "run_sweep", interrupted)
    config = configs.section_config("reacher", "smoke")
    done = jobs.sweep_jobs(config, "smoke")[0]
    done.dir.mkdir(parents=True)
    (done.dir / "result.json").write_text(json.dumps({"job": done.name, "seed": done.seed}))
    assert main(["sweep", "reacher", "--scale", "smoke"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    total = len(jobs.sweep_jobs(config, "smoke"))
    assert err == [f"interrupted: 1 of {total} jobs finished and cached; 0 jobs in flight keep 0 PPO steps in "
                   "their checkpoints; run the same command again to resume"]


def test_a_sweep_keeps_the_record_of_where_its_folder_was_before_a_key_moved(results_root):
    path = jobs.write_config(TINY, "test")
    record = json.loads(path.read_text())
    record["previous keys"] = ["0123456789ab"]
    path.write_text(json.dumps(record))
    jobs.write_config(TINY, "test")  # as every run_sweep does
    assert json.loads(path.read_text())["previous keys"] == ["0123456789ab"]


def test_a_folders_config_records_every_seed_run_into_it(results_root):
    pilot = dataclasses.replace(TINY, seeds=(0, 1))
    path = jobs.write_config(pilot, "test")
    jobs.write_config(dataclasses.replace(TINY, seeds=(5, 6)), "test")  # a confirmatory run's fresh seeds
    assert json.loads(path.read_text())["config"]["seeds"] == [0, 1, 5, 6]
    jobs.write_config(dataclasses.replace(TINY, extra_arms=("one-shot: naive averaging",)), "test")  # 07's arm
    jobs.write_config(TINY, "test")  # 02's run, without it
    assert json.loads(path.read_text())["config"]["extra_arms"] == ["one-shot: naive averaging"]


def test_a_sweep_states_its_cost_before_it_starts(results_root):
    config = dataclasses.replace(TINY, seeds=(0, 1))
    found = jobs.sweep_jobs(config, "test")
    steps = sum(config.parent_steps if j.is_parent else config.retrain_steps for j in found)
    assert units.cost_estimate(config, "test") == (
        f"{config.name} (test): {len(found)} of {len(found)} jobs to train, {steps:,} PPO steps left; no rate "
        f"measured for it yet (python -m renaissance bench {config.name} measures one)")
    first = found[0]
    first.dir.mkdir(parents=True)
    (first.dir / "result.json").write_text(json.dumps({"job": first.name, "seed": 0, "steps_per_second": 100.0}))
    left = steps - config.parent_steps
    assert units.cost_estimate(config, "test", workers=2).endswith(
        f"{len(found) - 1} of {len(found)} jobs to train, {left:,} PPO steps left; about "
        f"{left / 200 / 3600:.1f} h on 2 workers at the 100 steps/s its finished jobs ran at")
