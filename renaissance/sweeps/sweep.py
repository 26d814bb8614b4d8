"""Sweeps: every job of a task, cached on disk, run on a local process pool or a Dask cluster.

A job is one step of the protocol for one seed (a parent, or a retraining arm). Its result
goes to ``data/results/<task>/<scale>/<config key>/seed<k>/<job>/`` (``model.zip``,
``vecnormalize.json`` when normalising, ``result.json``); a job is finished exactly when its
``result.json`` exists, and finished jobs are skipped, so an interrupted sweep resumes where
it stopped.

Workers share no filesystem with the driver. The driver reads a job's inputs (the parents'
model bytes) from the cache and sends them with the job; the worker runs ``execute`` (pure:
bytes in, result and bytes out) and the driver alone writes the cache, each file atomically,
``result.json`` last. Any ``concurrent.futures.Executor`` works: a local process pool over
both cores by default, ``Client(address).get_executor()`` for a Dask cluster
(``dask_executor``). A job that fails, or whose worker dies, is reported when the others
have finished; every finished job stays on disk for the next run.
"""
from __future__ import annotations

import multiprocessing as mp
import time
from collections.abc import Callable
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from typing import Any

from renaissance.rl import protocol, training
from renaissance.rl.protocol import Artifact
from renaissance.rl.results import JobResult, Results
from renaissance.rl.taskconfig import TaskConfig, parents_of
from renaissance.rl.training import GLOBAL_RNG_LOCK, one_thread
from renaissance.sweeps import cache
from renaissance.sweeps.executors import InlineExecutor, needs_this_process, registration_of, worker_init
from renaissance.sweeps.jobs import Job, Unit, load_results, read_artifact, read_result, sweep_jobs, write_config
from renaissance.sweeps.preflight import check_before_compute
from renaissance.sweeps.progress import progress_bar
from renaissance.sweeps.scheduler import UnitScheduler
from renaissance.sweeps.units import MIN_POPULATION, checkpoint_path, forget_unit, record_unit, sweep_units


def _names(unit: tuple[Job, ...]) -> str:
    """``"seed 0: parent 1, parent 2; seed 1: parent 1"``: a unit's jobs, by seed."""
    seeds: dict[int, list[str]] = {}
    for j in unit:
        seeds.setdefault(j.seed, []).append(j.name)
    return "; ".join(f"seed {s}: {', '.join(names)}" for s, names in seeds.items())


def execute(job: Job, parents: list[Artifact] | None = None) -> tuple[JobResult, Artifact]:
    """Run one job from its inputs alone (no filesystem): safe in any worker process or machine. It
    runs on one torch thread (``training.one_thread``), and leaves the caller's thread count as it was."""
    with one_thread(), GLOBAL_RNG_LOCK:  # SB3 builds and trains from global generators: one job at a time
        if job.is_parent:
            return protocol.train_parent(job.task, job.seed, job.name)
        return protocol.retrain_arm(job.task, job.seed, job.name, parents)


def store(job: Job, result: JobResult, artifact: Artifact) -> None:
    """Write a job's outputs to the cache (driver side): files first, ``result.json`` last."""
    for name, data in artifact.files.items():
        cache.atomic_write_bytes(job.dir / name, data)
    cache.atomic_write_json(job.dir / "result.json", result.to_json())  # its presence marks the job finished


def inputs_of(job: Job) -> list[Artifact] | None:
    return [read_artifact(p) for p in job.needs] or None


def train_or_read_job(job: Job) -> JobResult:
    """Run one job in this process and cache it (or read it if finished)."""
    if job.done:
        return read_result(job)
    result, artifact = execute(job, inputs_of(job))
    store(job, result, artifact)
    return result


def execute_unit(unit: Unit, inputs: list[list[Artifact] | None],
                 checkpoint: str | None = None) -> list[tuple[JobResult, Artifact]]:
    """Run a unit's jobs from their inputs alone: SB3's loop for a single job of an "sb3" task,
    else the population trainer over all of them in lockstep (with a ballast twin for a job
    alone, see ``MIN_POPULATION``), on one torch thread as ``execute``. ``checkpoint``: a file
    path where a population saves its state every few rollouts and resumes from (the one
    filesystem access a unit makes; None on a cluster without a shared filesystem)."""
    with one_thread():
        return _execute_unit(unit, inputs, checkpoint)


def _execute_unit(unit: Unit, inputs: list[list[Artifact] | None],
                  checkpoint: str | None = None) -> list[tuple[JobResult, Artifact]]:
    if unit[0].task.trainer == "sb3":
        return [execute(j, inp) for j, inp in zip(unit, inputs)]
    from renaissance.rl.population.trainer import Population

    with GLOBAL_RNG_LOCK:  # the starts seed SB3's global generators; the population then draws from its own
        starts = [protocol.start_job(j.task, j.seed, j.name, inp) for j, inp in zip(unit, inputs)]
        ballast = [protocol.start_job(unit[0].task, unit[0].seed, unit[0].name, inputs[0])
                   for _ in range(MIN_POPULATION - len(unit))]
    steps = {s.steps for s in starts}
    if len(steps) != 1:
        raise ValueError(f"a population trains every agent for the same steps, got {sorted(steps)}")
    steps = steps.pop()
    agents = starts + ballast
    from renaissance.sweeps.checkpoints import Checkpoint

    saved = None if checkpoint is None else Checkpoint(checkpoint)
    episodes, seconds = Population([s.model for s in agents], seeds=[s.seed for s in agents]).learn(steps, checkpoint=saved)
    record = {"trainer": "population", "population_size": len(agents), "seconds": seconds,
              "steps_per_second": steps / seconds, "population_steps_per_second": len(agents) * steps / seconds,
              "unit": [str(j) for j in unit], "ballast": len(ballast), "machine": training.machine()}
    return [s.finish(e, record) for s, e in zip(starts, episodes)]


class SweepError(RuntimeError):
    """Some jobs failed; every other job finished and is cached."""


def _needs(unit: Unit) -> set[Job]:
    return {p for j in unit for p in j.needs} - set(unit)


def run_sweep(task: TaskConfig, scale: str, executor: Executor | None = None, max_workers: int = 2,
              progress: bool = True, log: Callable[[str], None] | None = None,
              parents_only: bool = False, max_population: int | None = None) -> Results:
    """Run every unfinished job of ``task``; return ``{seed: {job name: result}}``.

    ``max_population``: the largest unit of the population trainer (``sweep_units``).

    ``parents_only``: run the parents alone (Table IV), and return the seeds with both parents
    finished, parents only: a look at a variant's parents before its arms' compute is spent. A
    later call without it runs the arms from these parents.

    Units of work (``sweep_units``: single jobs, or the population trainer's groups) go to
    ``executor`` (default: a local process pool of ``max_workers``; at smoke scale, or for a config
    or env defined in ``__main__`` that workers could not import (``needs_this_process``), an
    ``InlineExecutor`` in this process), at most ``max_workers`` at a
    time, parents first; arms wait for their parents. ``log``, if given, gets one line per
    unit started, finished or failed (for a background run's log file). Interrupt it at any point: finished
    jobs are on disk and the next call skips them. If jobs fail, the others still run; then
    ``SweepError`` names each failed job and its error.

    A worker process that dies breaks a local pool and every unit running in it: the pool is
    rebuilt and those units rerun one at a time, so only the unit that kills its worker again is
    lost. (A Dask cluster does the same by itself: it retries a dead worker's task elsewhere.)
    """
    if max_workers < 1:
        raise ValueError(f"max_workers must be at least 1, got {max_workers}")
    check_before_compute(task, scale)
    jobs = sweep_jobs(task, scale, parents_only)
    write_config(task, scale)
    pending = sweep_units(task, scale, max_workers, parents_only, max_population, jobs)
    if executor is None and scale == "smoke":
        executor = InlineExecutor()
    reason = needs_this_process(task) if executor is None else None
    if reason is not None:  # spawned workers would die looking it up: run here instead
        if log:
            log(f"{time.strftime('%H:%M:%S')} {task.name}: running in this process, one unit at a time ({reason}); "
                f"define it in an importable module to use {max_workers} worker processes")
        executor = InlineExecutor()
    own = executor is None
    # a local pool or this process share the filesystem: populations checkpoint (a Dask cluster may not)
    keeps_checkpoints = (own or isinstance(executor, InlineExecutor)) and task.trainer == "population"

    registrations = tuple(r for r in [registration_of(task.env_id)] if r is not None)

    def new_pool() -> Executor:
        return ProcessPoolExecutor(max_workers=max_workers, mp_context=mp.get_context("spawn"), initializer=worker_init,
                                   initargs=(registrations,))

    if own and pending:
        executor = new_pool()
    bar = progress_bar(total=len(jobs), initial=sum(j.done for j in jobs), desc=f"{task.name} jobs", disable=not progress)

    def submit(pool: Executor, u: Unit) -> Future:
        saved = checkpoint_path(u) if keeps_checkpoints else None
        if saved is not None:
            record_unit(u)  # a rerun that cuts the pending jobs otherwise still resumes this unit
        fut = pool.submit(execute_unit, u, [inputs_of(j) for j in u], None if saved is None else str(saved))
        if log:  # what is in flight: an interruption loses these jobs' work since their last checkpoint
            resumed = " from its checkpoint" if saved is not None and saved.exists() else ""
            log(f"{time.strftime('%H:%M:%S')} {task.name} {_names(u)} started{resumed} "
                f"({len(u)} {'job' if len(u) == 1 else 'jobs'})")
        return fut

    def finish(u: Unit, outputs) -> None:
        for j, (result, artifact) in zip(u, outputs):
            if not j.done:  # a rerun unit: keep what had finished before
                store(j, result, artifact)
                bar.update(1)
        if keeps_checkpoints:
            checkpoint_path(u).unlink(missing_ok=True)  # its results are stored: nothing to resume
            forget_unit(u)
        bar.set_postfix_str(f"{len(u)} jobs done")
        if log:
            log(f"{time.strftime('%H:%M:%S')} {task.name} {_names(u)} done ({sum(j.done for j in jobs)}/{len(jobs)} jobs)")

    def on_fail(u: Unit, why: str) -> None:
        if log:
            log(f"{time.strftime('%H:%M:%S')} {task.name} {_names(u)} FAILED: {why}")

    scheduler = UnitScheduler(pending, _needs, executor, max_workers, submit, finish,
                              new_pool=new_pool if own else None, on_fail=on_fail)
    try:
        failed = scheduler.run()
    finally:
        bar.close()
        if own and scheduler.executor is not None:
            scheduler.executor.shutdown(cancel_futures=True)
    if failed:
        lines = "\n".join(f"  {j}: {why}" for j, why in failed.items())
        rest = len(jobs) - len(failed)
        cached = f"the other {rest} are cached" if rest else "nothing is cached"
        raise SweepError(f"{len(failed)} of {len(jobs)} jobs failed ({cached}; rerun to retry):\n{lines}")
    return load_results(task, scale, parents_of(task) if parents_only else None)


def train_or_read(task: TaskConfig, scale: str, train_missing: bool = True, **options: Any) -> Results:
    """The sweep's finished seeds, ``{seed: {job: result}}``: what is missing is trained first
    (``run_sweep(task, scale, **options)``), or with ``train_missing=False`` only what is on disk
    is read (``jobs.load_results``). The one train-or-read path: every notebook's goes through here."""
    return run_sweep(task, scale, **options) if train_missing else load_results(task, scale)


__all__ = ["SweepError", "execute", "execute_unit", "train_or_read_job", "run_sweep", "store", "train_or_read"]
