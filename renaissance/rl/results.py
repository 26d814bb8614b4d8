"""A finished job's result, typed: ``JobResult`` is one ``result.json`` (a parent's or a retraining
arm's), read from and written to the same JSON. The JSON stays the boundary: its keys are the
field names, a field that is None is absent from the file, and ``JobResult.from_json(d).to_json()
== d`` for every committed result (``tests/test_results.py``). A sweep's results are
``{seed: {job name: JobResult}}`` (``Results``).

Evaluations are four lists of per-episode returns, each with its optional companions
``<evaluation>_success`` (goal reached, per episode), ``_behaviour`` (what the body did, per
episode: ``renaissance.analysis.behaviour``) and ``_episode_seeds`` (to replay them):

- ``eval_own``, ``eval_new``: a parent on its own variant and on the new domain;
- ``eval_before``, ``eval_after``: an arm on the new domain before and after retraining.

Length: one dataclass of the file's 33 keys, each with its one-line docstring, and the two
converters; splitting it would split one file's schema.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from renaissance.rl.docfields import document_fields

EVALUATIONS = ("eval_own", "eval_new", "eval_before", "eval_after")
"""The evaluations a result may hold (a parent: the first two; an arm: the last two)."""


@document_fields
@dataclass(frozen=True)
class JobResult:
    """One job's ``result.json``. Only ``job`` and ``seed`` are always there; the rest is None where
    the job (parent or arm, trainer, code version) did not record it."""

    job: str
    """the job's name: a parent ("parent 1") or an arm ("new", "fused", "original 1", ...)"""
    seed: int
    """the sweep seed"""
    steps: int | None = None
    """timesteps it trained for"""
    seconds: float | None = None
    """wall seconds of its training"""
    env_kwargs: dict[str, Any] | None = None
    """a parent's variant (keyword arguments of its env)"""
    eval_own: list[float] | None = None
    """a parent's returns on its own variant, per evaluation episode"""
    eval_own_success: list[float] | None = None
    """per episode of ``eval_own``: 1.0 where the goal was reached (goal tasks only)"""
    eval_own_behaviour: list[dict[str, Any]] | None = None
    """per episode of ``eval_own``: what the body did"""
    eval_own_episode_seeds: list[int] | None = None
    """the env seed of each episode of ``eval_own``"""
    eval_new: list[float] | None = None
    """a parent's returns on the new domain, per evaluation episode"""
    eval_new_success: list[float] | None = None
    """per episode of ``eval_new``: 1.0 where the goal was reached"""
    eval_new_behaviour: list[dict[str, Any]] | None = None
    """per episode of ``eval_new``: what the body did"""
    eval_new_episode_seeds: list[int] | None = None
    """the env seed of each episode of ``eval_new``"""
    eval_before: list[float] | None = None
    """an arm's returns on the new domain before retraining, per evaluation episode"""
    eval_before_success: list[float] | None = None
    """per episode of ``eval_before``: 1.0 where the goal was reached"""
    eval_before_behaviour: list[dict[str, Any]] | None = None
    """per episode of ``eval_before``: what the body did"""
    eval_before_episode_seeds: list[int] | None = None
    """the env seed of each episode of ``eval_before``"""
    eval_after: list[float] | None = None
    """an arm's returns on the new domain after retraining, per evaluation episode"""
    eval_after_success: list[float] | None = None
    """per episode of ``eval_after``: 1.0 where the goal was reached"""
    eval_after_behaviour: list[dict[str, Any]] | None = None
    """per episode of ``eval_after``: what the body did"""
    eval_after_episode_seeds: list[int] | None = None
    """the env seed of each episode of ``eval_after``"""
    episodes: list[list[float]] | None = None
    """training episodes as ``[timestep at its end, return, length]``"""
    grid: list[int] | None = None
    """the learning curve's timesteps (every ``curve_every``)"""
    curve: list[float] | None = None
    """mean return of the training episodes ending in each window of ``grid`` (NaN where none did)"""
    trainer: str | None = None
    """which loop trained it: "sb3" or "population" (absent in the earliest results: SB3's)"""
    steps_per_second: float | None = None
    """its training timesteps per wall second"""
    machine: dict[str, Any] | None = None
    """the machine and library versions it trained on (``training.machine``)"""
    population_size: int | None = None
    """agents trained in lockstep beside it (population trainer)"""
    population_steps_per_second: float | None = None
    """the population's timesteps per wall second, all agents together"""
    unit: list[str] | None = None
    """the jobs of the unit it trained in"""
    ballast: int | None = None
    """agents added to the population only to keep its size (their results are not kept)"""
    budget: int | None = None
    """a budget snapshot's timesteps (``sweeps.budgets``; the snapshot of a longer run)"""
    budgets: list[int] | None = None
    """the budgets at which a longer run was snapshotted"""

    @classmethod
    def from_json(cls, record: Mapping[str, Any]) -> "JobResult":
        """The result of one ``result.json``'s dict; a key this class does not know is an error
        (a result written by newer code, or not a job's result at all: MNIST's is ``MnistResult``)."""
        unknown = sorted(set(record) - set(FIELDS))
        if unknown:
            raise ValueError(f"not a job's result.json: unknown keys {unknown} (known: {', '.join(FIELDS)})")
        missing = [k for k in ("job", "seed") if k not in record]
        if missing:
            raise ValueError(f"not a job's result.json: it has no {' or '.join(missing)}")
        return cls(**record)

    def to_json(self) -> dict[str, Any]:
        """The dict ``result.json`` holds: every field that is not None."""
        return {f: v for f in FIELDS if (v := getattr(self, f)) is not None}

    def returns(self, evaluation: str) -> list[float]:
        """The per-episode returns of ``evaluation`` (one of ``EVALUATIONS``); an error if this job has none."""
        values = self._of(evaluation, "")
        if values is None:
            raise KeyError(f"{self.job!r} (seed {self.seed}) has no {evaluation!r} evaluation")
        return values

    def success(self, evaluation: str) -> list[float] | None:
        """Per episode of ``evaluation``: 1.0 where the goal was reached; None where not recorded."""
        return self._of(evaluation, "_success")

    def success_share(self, evaluation: str) -> float:
        """The share of ``evaluation``'s episodes that ended in success; NaN where none was recorded
        (only envs that report ``is_success`` record it)."""
        success = self.success(evaluation)
        return float("nan") if not success else sum(success) / len(success)

    def behaviour(self, evaluation: str) -> list[dict[str, Any]] | None:
        """Per episode of ``evaluation``: what the body did; None where not recorded."""
        return self._of(evaluation, "_behaviour")

    def has(self, evaluation: str) -> bool:
        """Does this job hold ``evaluation``'s returns?"""
        return self._of(evaluation, "") is not None

    def _of(self, evaluation: str, companion: str) -> Any:
        if evaluation not in EVALUATIONS:
            raise ValueError(f"unknown evaluation {evaluation!r}: expected one of {EVALUATIONS}")
        return getattr(self, evaluation + companion)


FIELDS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(JobResult))

Results = dict[int, dict[str, JobResult]]
"""A sweep's finished results: ``{seed: {job name: JobResult}}``."""


def results_from_json(records: Mapping[int, Mapping[str, Mapping[str, Any]]]) -> Results:
    """``{seed: {job: JobResult}}`` from ``{seed: {job: result.json's dict}}``; a dict may leave out
    ``job`` and ``seed``, which are where it sits (results written by hand, or in a test)."""
    return {seed: {job: JobResult.from_json({"job": job, "seed": seed, **record}) for job, record in by_job.items()}
            for seed, by_job in records.items()}


__all__ = ["EVALUATIONS", "FIELDS", "JobResult", "Results", "results_from_json"]
