"""A sweep's jobs and where they live: a job is one step of the protocol for one seed (a parent,
or a retraining arm), finished exactly when its ``result.json`` exists under
``<root>/<task>/<scale>/<config key>/seed<k>/<job>/`` (``sweep_dir``, ``job_dir``)."""
from __future__ import annotations

import dataclasses
import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from renaissance.rl.protocol import Artifact
from renaissance.rl.results import JobResult, Results
from renaissance.rl.taskconfig import NEW, TaskConfig, arms_of, parents_of
from renaissance.sweeps import cache

ARTIFACT_FILES = ("model.zip", "vecnormalize.json")


@dataclass(frozen=True)
class Job:
    """One unit of work of one seed: a parent (``parents_of(task)``) or a retraining arm (``arms_of(task)``)."""

    task: TaskConfig
    scale: str
    seed: int
    name: str

    @property
    def dir(self) -> Path:
        return job_dir(self.task, self.scale, self.seed, self.name)

    @property
    def done(self) -> bool:
        return (self.dir / "result.json").exists()

    @property
    def needs(self) -> tuple["Job", ...]:
        """The jobs whose artifacts this one starts from (an arm's parents)."""
        if self.is_parent or self.name == NEW:
            return ()
        return tuple(Job(self.task, self.scale, self.seed, p) for p in parents_of(self.task))

    @property
    def is_parent(self) -> bool:
        return self.name in parents_of(self.task)

    def __str__(self) -> str:
        return f"{self.task.name} seed {self.seed} {self.name}"


Unit = tuple[Job, ...]
"""jobs that run together: one population (or one job of SB3's loop)"""


def sweep_dir(task: TaskConfig, scale: str) -> Path:
    """Where a task's results go: ``<root>/<task>/<scale>/<config key>/``, the root being
    ``$RENAISSANCE_DATA/results`` for the paper's sections and ``$RENAISSANCE_RUNS`` (default
    ``$RENAISSANCE_DATA/runs``) for any other task (``cache.task_root``). A sweep writes the
    config it ran as ``config.json`` there."""
    return cache.task_root(task.name) / task.name / scale / task.key()


def write_config(task: TaskConfig, scale: str) -> Path:
    """``config.json`` in ``sweep_dir``: the config's class and fields, so a results folder says
    what made it (``list_sweeps`` reads it); its ``seeds`` and ``extra_arms`` are every one run into the folder."""
    path = sweep_dir(task, scale) / "config.json"
    fields = dataclasses.asdict(task)
    fields.pop("equivalence_margin")  # the analysis's: it made nothing in the folder
    record = json.loads(json.dumps({"class": f"{type(task).__module__}.{type(task).__qualname__}", "scale": scale,
                                    "key": task.key(), "config": fields}, default=str))
    old = cache.read_json(path) if path.exists() else None
    if old is not None and old.get("key") == record["key"]:
        if "previous keys" in old:
            record["previous keys"] = old["previous keys"]  # where the folder was before a key moved (tools/)
        # every seed and extra arm run into the folder (the pilot's and a confirmatory run's; a
        # notebook's extra arm beside the paper's five), not the last run's alone
        before = old.get("config", {})
        record["config"]["seeds"] = sorted(set(before.get("seeds", ())) | set(record["config"]["seeds"]))
        record["config"]["extra_arms"] = list(dict.fromkeys([*before.get("extra_arms", ()), *record["config"]["extra_arms"]]))
    if old != record:
        cache.atomic_write_json(path, record)
    return path


def job_dir(task: TaskConfig, scale: str, seed: int, name: str) -> Path:
    return sweep_dir(task, scale) / f"seed{seed}" / job_folder(name)


def job_folder(name: str) -> str:
    """A job's folder name: spaces become ``_``, and characters a Windows checkout cannot hold
    (``<>:"/\\|?*``) are dropped ("one-shot: naive averaging" -> "one-shot_naive_averaging")."""
    return re.sub(r'[<>:"/\\|?*]', "", name).replace(" ", "_")


def read_artifact(job: Job) -> Artifact:
    """A finished job's files from the cache."""
    files = {f: (job.dir / f).read_bytes() for f in ARTIFACT_FILES if (job.dir / f).exists()}
    if "model.zip" not in files:
        raise FileNotFoundError(f"{job}: no model.zip in {job.dir}")
    return Artifact(files)


def load_job_model(task: TaskConfig, scale: str, seed: int, name: str, env=None):
    """A finished job's PPO (bound to ``env`` if given) and its observation statistics (None without)."""
    return read_artifact(Job(task, scale, seed, name)).load(env=env)


def sweep_jobs(task: TaskConfig, scale: str, parents_only: bool = False) -> list[Job]:
    """All jobs of a task, seed-major: each seed's parents, then its arms (none with ``parents_only``)."""
    names = parents_of(task) + (() if parents_only else arms_of(task))
    return [Job(task, scale, s, name) for s in task.seeds for name in names]


def job_names(task: TaskConfig, names: Sequence[str] | None = None) -> tuple[str, ...]:
    """``names`` checked against ``task``'s jobs (its parents, then its arms; all of them by default)."""
    every = parents_of(task) + arms_of(task)
    if names is None:
        return every
    if set(names) - set(every):
        raise ValueError(f"{task.name} has no job named {sorted(set(names) - set(every))}; its jobs are {list(every)}")
    return tuple(names)


def load_results(task: TaskConfig, scale: str,
                 names: Sequence[str] | None = None) -> Results:
    """Finished results: ``{seed: {job name: result}}``, for the seeds with every job finished,
    or with every one of ``names`` finished (only those jobs then: ``names=parents_of(task)`` gives
    the parents of seeds whose arms are still running)."""
    out = {}
    for s in task.seeds:
        jobs = [Job(task, scale, s, n) for n in job_names(task, names)]
        if all(j.done for j in jobs):
            out[s] = {j.name: read_result(j) for j in jobs}
    return out


def read_result(job: Job) -> JobResult:
    """A finished job's ``result.json``, typed."""
    return JobResult.from_json(cache.read_json(job.dir / "result.json"))


def seeds_with_parents(task: TaskConfig, scale: str) -> list[int]:
    """The seeds of ``task`` whose two parents are finished on disk (their arms may not be)."""
    return [s for s in task.seeds if all(Job(task, scale, s, p).done for p in parents_of(task))]


__all__ = ["ARTIFACT_FILES", "Job", "Unit", "job_dir", "job_folder", "job_names", "load_job_model", "load_results",
           "read_artifact", "read_result", "seeds_with_parents", "sweep_dir", "sweep_jobs", "write_config"]
