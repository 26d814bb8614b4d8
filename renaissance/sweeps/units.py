"""What runs together: a sweep's pending jobs cut into units (populations), and where a unit in
flight keeps its checkpoint.

A unit's partition follows from what is pending, so it changes as jobs finish: a rerun after an
interruption may cut the pending jobs otherwise than the run that checkpointed them. So a unit
writes the names of its jobs beside its checkpoint (``<hash>.jobs``), and ``sweep_units`` first
keeps, as they were, the units whose checkpoints are on disk and whose jobs are all still pending:
an interruption loses only the work since a unit's last checkpoint, whatever finished meanwhile."""
from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path

from renaissance.rl.taskconfig import TaskConfig, original_index, parents_of
from renaissance.sweeps import cache
from renaissance.sweeps.checkpoints import Checkpoint
from renaissance.sweeps.jobs import Job, Unit, read_result, sweep_jobs

#: A population of one agent runs other kernels than one of two or more (about 1e-7 apart after a
#: few updates): a job alone in its unit trains beside a discarded twin, so it is bitwise the job
#: it would have been in any population.
MIN_POPULATION = 2


def split_evenly(jobs: list[Job], parts: int, smallest: int = 1) -> list[Unit]:
    """``jobs`` in order, cut into at most ``parts`` contiguous units whose sizes differ by at most
    one, none smaller than ``smallest`` unless ``jobs`` are fewer."""
    parts = max(1, min(parts, len(jobs) // max(1, smallest)))
    size, extra = divmod(len(jobs), parts)
    out, start = [], 0
    for k in range(parts):
        end = start + size + (k < extra)
        out.append(tuple(jobs[start:end]))
        start = end
    return [u for u in out if u]


def sweep_units(task: TaskConfig, scale: str, workers: int = 2, parents_only: bool = False,
                max_population: int | None = None, jobs: Sequence[Job] | None = None) -> list[Unit]:
    """What runs together, among the jobs not yet finished (seed-major).

    SB3's loop: one job at a time. The population trainer: the pending parents of every seed
    form one population, and the pending arms another (those whose parents are already finished
    apart from those still waiting for theirs), each split into ``workers`` units of near-equal
    size (of two agents at least), so that no core idles while another trains the last seeds. Grouping moves no number:
    an agent's parameters, Adam state and episodes are bitwise the same whichever agents and
    however many (two or more) train beside it (``tests/test_population.py``); a job that would
    train alone gets a ballast twin (``execute_unit``). Each result records its unit.

    ``max_population``: no unit holds more agents than this; a group is cut into as many units
    as that takes, rounded up to a multiple of ``workers`` so that no unit of a group trains
    alone. A cap also bounds what a unit's checkpoint holds and what a kill loses (the updates
    since its last checkpoint: about a minute of a 13-agent locomotion unit, docs/command-line.md). ``jobs``: the
    sweep's jobs when the caller has them (``sweep_jobs``), else listed here."""
    if max_population is not None and max_population < MIN_POPULATION:
        raise ValueError(f"max_population must be at least {MIN_POPULATION} (a population's smallest), got {max_population}")
    pending = [j for j in (jobs if jobs is not None else sweep_jobs(task, scale, parents_only)) if not j.done]
    if task.trainer == "sb3":
        return [(j,) for j in pending]
    kept = checkpointed_units(pending)  # resumed as they were cut, whatever finished since
    held = {j for u in kept for j in u}
    pending = [j for j in pending if j not in held]
    parents = [j for j in pending if j.is_parent]
    arms = [j for j in pending if not j.is_parent]
    # "new" needs no parent, but trains with its seed's other arms (their budget, not the parents')
    ready = [j for j in arms if all(Job(task, scale, j.seed, p).done for p in parents_of(task))]
    waiting = [j for j in arms if j not in ready]
    groups = [parents]
    for arms in (ready, waiting):
        # one Adam steps a population: agents that keep their parent's Adam state (at the parents'
        # step count) train apart from those with a fresh one
        trained = [j for j in arms if task.original_optimizer == "trained" and original_index(j.name) is not None]
        groups += [[j for j in arms if j not in trained], trained]
    def parts(group: list[Job]) -> int:
        if max_population is None:
            return workers
        # a whole number of rounds: 5 capped units on 2 workers would leave one core idle while the
        # fifth trains alone, where 6 smaller ones finish in 3 rounds of 2 (the same jobs, a sixth less wall time)
        units = max(workers, -(-len(group) // max_population))
        return -(-units // workers) * workers

    return kept + [u for group in groups for u in split_evenly(group, parts(group), MIN_POPULATION)]


def checkpoint_path(unit: Unit) -> Path:
    """Where a population unit keeps its checkpoint (``renaissance.sweeps.checkpoints``): under
    ``<data>/checkpoints/``, named by the unit's jobs, so that a rerun of the same pending jobs
    finds it and any other unit does not."""
    name = hashlib.sha256("\n".join(map(str, unit)).encode()).hexdigest()[:16]
    return checkpoint_dir(unit[0].task, unit[0].scale) / f"{name}.pt"


def checkpoint_dir(task: TaskConfig, scale: str) -> Path:
    return cache.data_dir() / "checkpoints" / task.name / scale / task.key()


def record_unit(unit: Unit) -> None:
    """Write the names of ``unit``'s jobs beside its checkpoint, so that a rerun that would cut the
    pending jobs otherwise still finds it (``checkpointed_units``)."""
    path = checkpoint_path(unit).with_suffix(".jobs")
    if not path.exists():
        cache.atomic_write_bytes(path, "\n".join(map(str, unit)).encode())


def forget_unit(unit: Unit) -> None:
    """Remove a finished unit's listing (its checkpoint goes when it finishes: ``checkpoints``), and
    the checkpoint folders it leaves empty, up to ``<data>/checkpoints``."""
    listing = checkpoint_path(unit).with_suffix(".jobs")
    listing.unlink(missing_ok=True)
    top = cache.data_dir() / "checkpoints"
    folder = listing.parent
    while folder != top and top in folder.parents and folder.is_dir() and not any(folder.iterdir()):
        folder.rmdir()
        folder = folder.parent


def checkpointed_units(pending: list[Job]) -> list[Unit]:
    """The units whose checkpoints are on disk and whose jobs are all in ``pending``, in the
    order of ``pending`` (each job in one unit at most)."""
    if not pending:
        return []
    by_name = {str(j): j for j in pending}
    units, taken = [], set()
    for listing in sorted(checkpoint_dir(pending[0].task, pending[0].scale).glob("*.jobs")):
        names = listing.read_text().split("\n")
        if not listing.with_suffix(".pt").exists() or not set(names) <= set(by_name) or set(names) & taken:
            continue
        unit = tuple(by_name[n] for n in names)
        if checkpoint_path(unit) == listing.with_suffix(".pt"):  # the listing is the unit it names
            units.append(unit)
            taken |= set(names)
    return sorted(units, key=lambda u: pending.index(u[0]))


def checkpointed_steps_left(task: TaskConfig, scale: str) -> dict[str, int]:
    """Per job of a checkpointed unit (by its name, ``str(job)``), the PPO steps it has left to
    its target at the unit's last checkpoint: how far a unit in flight had got when it stopped."""
    left = {}
    for listing in sorted(checkpoint_dir(task, scale).glob("*.jobs")):
        checkpoint = Checkpoint(listing.with_suffix(".pt"))
        if not checkpoint.exists():
            continue
        state = checkpoint.load()
        names = listing.read_text().split("\n")
        if len(names) != len(state["agents"]):
            raise ValueError(f"{listing} names {len(names)} jobs, its checkpoint holds {len(state['agents'])} agents")
        for name, agent in zip(names, state["agents"]):
            left[name] = max(0, state["target"] - agent["num_timesteps"])
    return left


def kept(task: TaskConfig, scale: str, parents_only: bool = False) -> str:
    """What an interrupted sweep keeps, in one line: the jobs finished and cached, and the PPO steps
    the units in flight hold in their checkpoints (from which the next run resumes them)."""
    found = sweep_jobs(task, scale, parents_only)
    left = checkpointed_steps_left(task, scale)
    targets = {str(j): task.parent_steps if j.is_parent else task.retrain_steps for j in found}
    held = sum(max(0, targets.get(name, 0) - n) for name, n in left.items())
    return (f"interrupted: {sum(j.done for j in found)} of {len(found)} jobs finished and cached; "
            f"{len(left)} jobs in flight keep {held:,} PPO steps in their checkpoints; "
            "run the same command again to resume")


def cost_estimate(task: TaskConfig, scale: str, workers: int = 2, parents_only: bool = False) -> str:
    """What a sweep will cost before it starts, in one line: its pending jobs, the PPO steps they have
    left (a unit in flight from its last checkpoint), and the wall hours that takes on ``workers``
    processes at the rate this sweep's finished jobs recorded (a unit's agent-steps per second under
    the population trainer, a job's steps per second under SB3's loop). With no finished job yet,
    no rate is guessed: ``python -m renaissance bench TASK`` measures one."""
    found = sweep_jobs(task, scale, parents_only)
    pending = [j for j in found if not j.done]
    if not pending:
        return f"{task.name} ({scale}): every job is finished; nothing to train"
    in_flight = checkpointed_steps_left(task, scale)
    left = sum(in_flight.get(str(j), task.parent_steps if j.is_parent else task.retrain_steps) for j in pending)
    done = [read_result(j) for j in found if j.done]
    rates = [r.population_steps_per_second or r.steps_per_second for r in done
             if (r.population_steps_per_second or r.steps_per_second)]
    head = f"{task.name} ({scale}): {len(pending)} of {len(found)} jobs to train, {left:,} PPO steps left"
    if not rates:
        return head + f"; no rate measured for it yet (python -m renaissance bench {task.name} measures one)"
    rate = sum(rates) / len(rates)
    return head + (f"; about {left / (rate * workers) / 3600:.1f} h on {workers} workers at the {rate:,.0f} steps/s "
                   "its finished jobs ran at")


__all__ = ["MIN_POPULATION", "cost_estimate", "checkpoint_dir", "checkpoint_path", "checkpointed_steps_left", "checkpointed_units", "forget_unit", "kept", "record_unit", "split_evenly",
           "sweep_units"]
