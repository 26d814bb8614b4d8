"""Parents trained once to the largest of several budgets, with a snapshot at each smaller one.

A budget pilot asks at which training budget a task's parents have a skill. Training one parent
per budget would cost the sum of the budgets; here each parent trains once, to the largest
(``task.parent_steps``), in the population trainer, and at the first rollout that reaches each
budget in ``budgets`` every agent is evaluated exactly as a finished parent is (its own variant and
the new domain, the same episode seeds) and saved, model and result, under its job's folder:
``<job>/budget <steps>/`` (``snapshot_dir``). The largest budget is the job's own result.

A snapshot is the parent a sweep with ``parent_steps = budget`` would train: SB3's PPO with the
defaults has constant schedules, so the steps before a budget do not depend on how many follow
(``tests/test_budgets.py`` checks it bitwise at smoke scale). Units checkpoint as a sweep's do and
resume across sessions; a snapshot already on disk is not written again. ``stop`` (a picklable
function of no argument, asked after each snapshot) ends every unit early, unfinished, with its
checkpoint kept: a pilot's rule that is met at a budget needs no larger one.
"""
from __future__ import annotations

import multiprocessing as mp
import random
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import torch

from renaissance.fusion.observations import ObsStats
from renaissance.rl import protocol, seeds, training
from renaissance.rl.results import JobResult
from renaissance.rl.taskconfig import TaskConfig, kw, parents_of
from renaissance.rl.training import GLOBAL_RNG_LOCK, one_thread
from renaissance.sweeps import cache
from renaissance.sweeps.checkpoints import Checkpoint
from renaissance.sweeps.executors import worker_init
from renaissance.sweeps.jobs import Job, sweep_jobs, write_config
from renaissance.sweeps.sweep import store
from renaissance.sweeps.units import MIN_POPULATION, checkpoint_path, forget_unit, record_unit, split_evenly


def snapshot_dir(job: Job, budget: int) -> Path:
    """Where parent ``job``'s snapshot at ``budget`` steps lives."""
    return job.dir / f"budget {budget}"


def snapshot_done(job: Job, budget: int) -> bool:
    return (snapshot_dir(job, budget) / "result.json").exists()


def check_budgets(task: TaskConfig, budgets: Sequence[int]) -> tuple[int, ...]:
    """``budgets`` sorted, each a positive int no larger than ``task.parent_steps``, which is the last."""
    out = tuple(sorted(set(int(b) for b in budgets)))
    if not out or any(b < 1 for b in out):
        raise ValueError(f"budgets must be positive step counts, got {list(budgets)}")
    if out[-1] != task.parent_steps:
        raise ValueError(f"the largest budget ({out[-1]:,}) must be the task's parent_steps ({task.parent_steps:,}): "
                         "the parents train to it")
    if task.trainer != "population":
        raise ValueError("a budget pilot trains in the population trainer: set trainer='population'")
    return out


class StopAtBudget(Exception):
    """Raised inside a unit's loop when ``stop()`` says the pilot needs no larger budget."""


def _evaluate(task: TaskConfig, job: Job, model: Any, stats: ObsStats | None, steps: int, budget: int,
              seconds: float) -> JobResult:
    i = parents_of(task).index(job.name)
    env_kwargs = kw(task.parent_kwargs[i])
    # evaluation draws nothing from the global generators (deterministic actions), but the
    # population's loop must not depend on it: keep them as they were
    states = torch.get_rng_state(), np.random.get_state(), random.getstate()
    try:
        evals = protocol._evaluations(model, task, stats, eval_own=(env_kwargs, seeds.own_variant_episodes(job.seed, i)),
                                      eval_new=(kw(task.new_kwargs), seeds.new_domain_episodes(job.seed)))
    finally:
        torch.set_rng_state(states[0])
        np.random.set_state(states[1])
        random.setstate(states[2])
    return JobResult(job=job.name, seed=job.seed, env_kwargs=env_kwargs, budget=budget, steps=steps, seconds=seconds, **evals)


def run_unit(unit: tuple[Job, ...], budgets: Sequence[int], checkpoint: str | None,
             stop: Callable[[], bool] | None = None) -> list[tuple[JobResult, Any]] | None:
    """Train ``unit``'s parents to ``task.parent_steps`` with a snapshot at each smaller budget
    (module docstring); their final ``(result, artifact)``, or None when ``stop`` ended it early."""
    from renaissance.rl.population.trainer import Population

    task = unit[0].task
    smaller = [b for b in budgets if b < task.parent_steps]
    with one_thread():
        with GLOBAL_RNG_LOCK:
            starts = [protocol.start_parent(j.task, j.seed, j.name) for j in unit]
            ballast = [protocol.start_parent(task, unit[0].seed, unit[0].name) for _ in range(MIN_POPULATION - len(unit))]
        agents = starts + ballast
        population = Population([s.model for s in agents], seeds=[s.seed for s in agents])
        n_steps = agents[0].model.n_steps
        t0 = time.perf_counter()

        def at_rollout(steps: int) -> None:
            due = [b for b in smaller if b <= steps < b + n_steps]  # the rollout that first reaches b
            for b in due:
                if all(snapshot_done(j, b) for j in unit):
                    continue
                population.export()  # the current parameters into each SB3 model (the loop keeps its own)
                for job, s in zip(unit, starts):
                    if snapshot_done(job, b):
                        continue
                    # VecNormalize's statistics as they stand at the budget (a copy: training goes on updating them)
                    stats = ObsStats.of(s.model.get_vec_normalize_env()) if task.ppo.normalize_obs else None
                    result = _evaluate(task, job, s.model, stats, steps, b, time.perf_counter() - t0)
                    store_snapshot(job, b, result, protocol.Artifact.of(s.model, stats))
                if stop is not None and stop():
                    raise StopAtBudget(b)

        saved = None if checkpoint is None else Checkpoint(checkpoint)
        try:
            episodes, seconds = population.learn(task.parent_steps, progress=at_rollout, checkpoint=saved)
        except StopAtBudget:
            return None
        record = {"trainer": "population", "population_size": len(agents), "seconds": seconds,
                  "steps_per_second": task.parent_steps / seconds,
                  "population_steps_per_second": len(agents) * task.parent_steps / seconds,
                  "unit": [str(j) for j in unit], "ballast": len(ballast), "machine": training.machine(),
                  "budgets": list(budgets)}
        return [s.finish(e, record) for s, e in zip(starts, episodes)]


def store_snapshot(job: Job, budget: int, result: JobResult, artifact: Any) -> None:
    """A snapshot's files, ``result.json`` last (its presence marks the snapshot done)."""
    folder = snapshot_dir(job, budget)
    for name, data in artifact.files.items():
        cache.atomic_write_bytes(folder / name, data)
    cache.atomic_write_json(folder / "result.json", result.to_json())


def train(task: TaskConfig, scale: str, budgets: Sequence[int], stop: Callable[[], bool] | None = None,
          workers: int = 2, log: Callable[[str], None] | None = None) -> None:
    """Every unfinished parent of ``task``'s seeds, in ``workers`` units trained side by side
    (spawned processes; in this process at smoke scale), to the largest budget with a snapshot at
    each. Resumable: finished parents are skipped, a unit in flight resumes from its checkpoint."""
    budgets = check_budgets(task, budgets)
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    write_config(task, scale)
    pending = [j for j in sweep_jobs(task, scale, parents_only=True) if not j.done]
    if not pending:
        return
    if stop is not None and stop():
        return
    units = split_evenly(pending, workers, MIN_POPULATION)
    say = log or (lambda _: None)
    for u in units:
        record_unit(u)

    def finish(u, outputs) -> None:
        if outputs is None:
            say(f"{time.strftime('%H:%M:%S')} {task.name} unit of {len(u)} parents stopped: the pilot's rule is met")
            return
        for j, (result, artifact) in zip(u, outputs):
            store(j, result, artifact)
        checkpoint_path(u).unlink(missing_ok=True)
        forget_unit(u)
        say(f"{time.strftime('%H:%M:%S')} {task.name} unit of {len(u)} parents done")

    for u in units:
        say(f"{time.strftime('%H:%M:%S')} {task.name} unit started: {', '.join(map(str, u))}"
            + (" (from its checkpoint)" if checkpoint_path(u).exists() else ""))
    if scale == "smoke" or workers == 1:
        for u in units:
            finish(u, run_unit(u, budgets, str(checkpoint_path(u)), stop))
        return
    with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"), initializer=worker_init) as pool:
        futures = [(u, pool.submit(run_unit, u, budgets, str(checkpoint_path(u)), stop)) for u in units]
        for u, f in futures:
            finish(u, f.result())


def snapshots(task: TaskConfig, scale: str, budgets: Sequence[int]) -> dict[int, dict[str, dict[int, JobResult]]]:
    """``{seed: {parent: {budget: result}}}`` of the snapshots on disk (the largest budget: the job's own result)."""
    budgets = check_budgets(task, budgets)
    out: dict[int, dict[str, dict[int, JobResult]]] = {}
    for job in sweep_jobs(task, scale, parents_only=True):
        found = {}
        for b in budgets:
            path = (job.dir if b == task.parent_steps else snapshot_dir(job, b)) / "result.json"
            if path.exists():
                found[b] = JobResult.from_json(cache.read_json(path))
        if found:
            out.setdefault(job.seed, {})[job.name] = found
    return out


__all__ = ["StopAtBudget", "check_budgets", "run_unit", "snapshot_dir", "snapshot_done", "snapshots", "store_snapshot",
           "train"]
