"""Running units of jobs on an executor: dependencies first, a bounded number in flight, a broken pool rebuilt.

A unit is a tuple of jobs (anything with a ``done`` property) that trains together. A unit is
ready when every job it needs outside itself (``needs(unit)``) is done; a unit whose needs
failed is failed without running. At most ``max_workers`` units run at a time.

When a worker process dies, a local ``ProcessPoolExecutor`` breaks, and with it every unit
running in it. The scheduler then rebuilds the pool (``new_pool``) and reruns those units one at
a time ("suspects"), so only a unit that kills its worker again is lost. An executor the
scheduler does not own (``new_pool=None``: a Dask cluster, which retries a dead worker's task by
itself) is never rebuilt.
"""
from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

Unit = tuple  # of jobs, each with a ``done`` property


class UnitScheduler:
    """Run ``pending`` units on ``executor`` until each is done or failed (``run``).

    ``submit(executor, unit) -> Future`` starts a unit; ``finish(unit, outputs)`` stores a
    finished unit's outputs; ``on_fail(unit, why)``, if given, hears of each unit that fails."""

    def __init__(self, pending: Sequence[Unit], needs: Callable[[Unit], set], executor: Executor, max_workers: int,
                 submit: Callable[[Executor, Unit], Future], finish: Callable[[Unit, Any], None],
                 new_pool: Callable[[], Executor] | None = None, on_fail: Callable[[Unit, str], None] | None = None):
        if max_workers < 1:
            raise ValueError(f"max_workers must be at least 1, got {max_workers}")
        self.pending = list(pending)
        self.needs, self.executor, self.max_workers = needs, executor, max_workers
        self.submit, self.finish, self.new_pool, self.on_fail = submit, finish, new_pool, on_fail
        self.running: dict[Future, Unit] = {}
        self.failed: dict[Hashable, str] = {}
        """each failed job and why"""
        self.suspects: set[Unit] = set()  # were running when a local pool broke: rerun alone

    def _fail(self, unit: Unit, why: str) -> None:
        for j in unit:
            if not j.done:
                self.failed[j] = why

    def _ready(self) -> list[Unit]:
        for u in [u for u in self.pending if self.needs(u) & set(self.failed)]:
            self._fail(u, "not run: a parent failed")
            self.pending.remove(u)
        ready = [u for u in self.pending if all(p.done for p in self.needs(u))]
        isolated = [u for u in ready if u in self.suspects]
        if isolated:  # a suspect reruns alone
            return isolated[:1] if not self.running else []
        if any(u in self.suspects for u in self.running.values()):
            return []
        return ready

    def _start(self, ready: list[Unit]) -> bool:
        """Start what fits; True when the pool broke before a unit could start."""
        for u in ready[: max(0, self.max_workers - len(self.running))]:
            try:
                self.running[self.submit(self.executor, u)] = u
            except BrokenProcessPool:  # a worker died since the last wait: rebuild
                if self.new_pool is None:
                    raise
                return True
            self.pending.remove(u)
        return False

    def _collect(self) -> bool:
        """Wait for a unit to end and store it; True when the pool broke."""
        broken = False
        for fut in wait(self.running, return_when=FIRST_COMPLETED)[0]:
            u = self.running.pop(fut)
            try:
                outputs = fut.result()
            except BrokenProcessPool as e:
                broken = True
                if self.new_pool is not None and u not in self.suspects:
                    self.suspects.add(u)
                    self.pending.insert(0, u)
                else:
                    self._fail(u, f"its worker process died ({e})".splitlines()[0])
                continue
            except Exception as e:  # a worker's error (or a Dask worker lost for good): this unit alone
                why = f"{type(e).__name__}: {e}".splitlines()[0]
                self._fail(u, why)
                if self.on_fail is not None:
                    self.on_fail(u, why)
                continue
            self.finish(u, outputs)
        return broken

    def _rebuild(self) -> None:
        for fut, u in list(self.running.items()):  # the rest of the broken pool's units
            self.running.pop(fut)
            self.suspects.add(u)
            self.pending.insert(0, u)
        self.executor.shutdown(cancel_futures=True)
        self.executor = self.new_pool()

    def run(self) -> dict[Hashable, str]:
        """Run until nothing more can run; returns the failed jobs and why (empty: all done)."""
        while self.pending or self.running:
            broken = self._start(self._ready())
            if not self.running and not broken:
                break  # only units blocked by failures remain
            if self.running:
                broken = self._collect() or broken
            if broken and self.new_pool is not None:
                self._rebuild()
        return self.failed


__all__ = ["UnitScheduler"]
