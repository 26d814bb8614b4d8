"""The unit scheduler: needs first, a bounded number in flight, a failure stops only what needs it."""
from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import pytest

from renaissance.sweeps.scheduler import UnitScheduler


class FakeJob:
    def __init__(self, name: str, needs: tuple = ()):
        self.name, self.needs, self.done = name, needs, False

    def __repr__(self) -> str:
        return self.name


def test_units_run_after_their_needs_at_most_max_workers_at_once_and_a_failure_blocks_only_its_dependants():
    p1, p2 = FakeJob("p1"), FakeJob("p2")
    a1, a2, bad, after_bad = FakeJob("a1", (p1,)), FakeJob("a2", (p2,)), FakeJob("bad"), None
    after_bad = FakeJob("after bad", (bad,))
    units = [(a1,), (a2,), (after_bad,), (p1,), (p2,), (bad,)]
    order, lock, in_flight, most = [], threading.Lock(), [0], [0]

    def work(unit):
        with lock:
            in_flight[0] += 1
            most[0] = max(most[0], in_flight[0])
        try:
            if unit[0] is bad:
                raise RuntimeError("boom")
            return [unit[0].name]
        finally:
            with lock:
                in_flight[0] -= 1

    def finish(unit, outputs):
        order.append(outputs[0])
        unit[0].done = True

    heard = []
    with ThreadPoolExecutor(max_workers=4) as pool:
        failed = UnitScheduler(units, lambda u: {n for j in u for n in j.needs} - set(u), pool, 2,
                               lambda ex, u: ex.submit(work, u), finish, on_fail=lambda u, why: heard.append(why)).run()
    assert order.index("p1") < order.index("a1") and order.index("p2") < order.index("a2")
    assert most[0] <= 2
    assert failed == {bad: "RuntimeError: boom", after_bad: "not run: a parent failed"}
    assert heard == ["RuntimeError: boom"] and not after_bad.done


def test_a_scheduler_needs_a_worker():
    with pytest.raises(ValueError, match="max_workers must be at least 1"):
        UnitScheduler([], lambda u: set(), None, 0, None, None)


def test_the_in_flight_limit_holds_while_units_are_still_running():
    """Units that take time: a scheduler without the limit would start all four at once (each waits
    until three are in flight, or 0.3 s), so at most two in flight means the limit held."""
    units = [(FakeJob(f"u{k}"),) for k in range(4)]
    lock, in_flight, most = threading.Lock(), [0], [0]
    crowded = threading.Event()

    def work(unit):
        with lock:
            in_flight[0] += 1
            most[0] = max(most[0], in_flight[0])
            if in_flight[0] >= 3:
                crowded.set()
        crowded.wait(timeout=0.3)
        with lock:
            in_flight[0] -= 1
        return [unit[0].name]

    def finish(unit, outputs):
        unit[0].done = True

    with ThreadPoolExecutor(max_workers=4) as pool:
        failed = UnitScheduler(units, lambda u: set(), pool, 2, lambda ex, u: ex.submit(work, u), finish).run()
    assert failed == {} and all(u[0].done for u in units)
    assert most[0] == 2 and not crowded.is_set()
