"""A handle on one sweep on disk: ``SweepFolder(config, scale)``.

It owns what a notebook or an analysis reads of a sweep: its results folder, its finished seeds'
results, its trained models, and one cache of results derived from them (a replay, a profile, a
one-shot fusion), a JSON file beside each seed's jobs. Derived results are computed once and read
back after; a file's name says what made it (and the procedure's version), so a changed procedure
gets a new file rather than a stale one.

    folder = SweepFolder(config, "full")
    folder.results()                         # {seed: {job: result}} of the finished seeds
    folder.result(0, "fused")                # a finished job's result.json
    model, stats = folder.model(0, "fused")  # its PPO and observation statistics
    folder.derived(0, "one_shot_v1.json", compute)           # computed once, then read back
    folder.derived_per_job(0, "behaviour.json", names, one)   # one entry per job, written as each ends
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from renaissance.rl.protocol import Artifact
from renaissance.rl.results import JobResult, Results
from renaissance.rl.taskconfig import TaskConfig, arms_of, parents_of
from renaissance.sweeps import cache, jobs

T = TypeVar("T")


@dataclass(frozen=True)
class SweepFolder:
    """One task's sweep at one scale: ``config`` (its cache key names the folder) and ``scale``."""

    config: TaskConfig
    scale: str

    @property
    def folder(self) -> Path:
        """The sweep's results folder (``data/results/<task>/<scale>/<key>`` or ``$RENAISSANCE_RUNS``)."""
        return jobs.sweep_dir(self.config, self.scale)

    def seed_dir(self, seed: int) -> Path:
        """The folder of seed ``seed``'s jobs, where its derived results sit too."""
        return self.folder / f"seed{seed}"

    def job(self, seed: int, name: str) -> jobs.Job:
        return jobs.Job(self.config, self.scale, seed, name)

    def done(self, seed: int, names: Sequence[str] | None = None) -> bool:
        """Are jobs ``names`` of seed ``seed`` (default: every parent and arm) finished?"""
        names = [*parents_of(self.config), *arms_of(self.config)] if names is None else names
        return all(self.job(seed, n).done for n in names)

    def results(self, names: Sequence[str] | None = None) -> Results:
        """``{seed: {job: result}}`` of the seeds whose jobs ``names`` (default: all) are finished."""
        return jobs.load_results(self.config, self.scale, names)

    def parents(self) -> Results:
        """The seeds whose parents are finished (Table IV fills in before the arms do)."""
        return self.results(parents_of(self.config))

    def result(self, seed: int, name: str) -> JobResult:
        """A finished job's ``result.json``, typed."""
        return jobs.read_result(self.job(seed, name))

    def model(self, seed: int, name: str) -> tuple[Any, Any]:
        """A finished job's PPO and its observation statistics (None without normalisation)."""
        return jobs.load_job_model(self.config, self.scale, seed, name)

    def artifact(self, seed: int, name: str) -> Artifact:
        """A finished job's files (``model.zip``, ``vecnormalize.json``), as a sweep hands them on."""
        return jobs.read_artifact(self.job(seed, name))

    def derived(self, seed: int, filename: str, compute: Callable[[], T], encode: Callable[[T], Any] | None = None,
                decode: Callable[[Any], T] | None = None) -> T:
        """``compute()`` once for seed ``seed``, kept as ``filename`` beside its jobs and read back
        after (``encode``/``decode``: to and from what the JSON file holds, when not the value itself)."""
        path = self.seed_dir(seed) / filename
        if path.exists():
            stored = cache.read_json(path)
            return decode(stored) if decode is not None else stored
        value = compute()
        cache.atomic_write_json(path, encode(value) if encode is not None else value)
        return value

    def derived_per_job(self, seed: int, filename: str, names: Sequence[str], compute: Callable[[str], Any],
                        keep: Callable[[Any], bool] | None = None) -> dict[str, Any]:
        """``{name: compute(name)}`` for jobs ``names`` of seed ``seed``, one entry each in
        ``filename`` beside its jobs: an entry is computed once and written as soon as it is, so
        an interrupted pass keeps what it finished. ``keep``: write only the entries it accepts
        (the rest are recomputed when asked again: a cheap read of what the results hold)."""
        path = self.seed_dir(seed) / filename
        stored = cache.read_json(path) if path.exists() else {}
        for name in names:
            if name not in stored:
                stored[name] = compute(name)
                if keep is None or keep(stored[name]):
                    cache.atomic_write_json(path, stored)
        return {name: stored[name] for name in names}


__all__ = ["SweepFolder"]
