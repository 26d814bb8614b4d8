"""What the paper's sections cost in compute, read from the sweeps' own records.

Every finished job records its trainer's time. A population job records its unit's agent-steps
per second (``population_steps_per_second``: all K agents' steps over the unit's wall time), so
its share of one core is ``steps / population_steps_per_second``; an SB3 job ran alone in its
process and records its ``seconds``. A seed's CPU time is the sum over its jobs, and a section's
wall time on ``workers`` cores about that over ``workers`` (the sweeps keep every worker busy with
units of several seeds, longest first; a last unit running alone makes the real wall a little
longer).

The records hold the day's host as much as the code: the same units ran 2.5x apart on two days
(``docs/trainers.md``). ``speedup`` scales them by a ratio of rates measured in one bench run (the
current path over the path the records ran on), for an estimate on today's code.
"""
from __future__ import annotations

import datetime
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from renaissance.paper import configs, preregistration
from renaissance.rl import taskconfig
from renaissance.rl.results import JobResult
from renaissance.sweeps import cache, jobs, units
from renaissance.sweeps.jobs import Job


def job_cpu_seconds(result: JobResult) -> float:
    """One core's seconds a finished job took: its share of its population unit, or its own seconds."""
    rate = result.population_steps_per_second
    return result.steps / rate if rate else float(result.seconds)


def seed_cpu_seconds(config: taskconfig.TaskConfig, seeds: Sequence[int], scale: str = "full") -> dict[int, float]:
    """CPU seconds of each of ``seeds`` whose jobs all finished (a seed with a job missing is left out)."""
    out = {}
    for seed in seeds:
        seed_jobs = [Job(config, scale, seed, name) for name in (*taskconfig.parents_of(config), *taskconfig.arms_of(config))]
        if seed_jobs and all(j.done for j in seed_jobs):
            out[seed] = sum(job_cpu_seconds(jobs.read_result(j)) for j in seed_jobs)
    return out


def seeds_left(config: taskconfig.TaskConfig, seeds: Sequence[int], scale: str = "full") -> float:
    """How many of ``seeds`` are left to train, counting a seed part-done by the share of its PPO
    steps behind it: its finished jobs' and, for a job of a unit in flight, the steps it had made
    at the unit's last checkpoint (a seed with its parents done and its arms not has 2 of 7 jobs'
    steps behind it)."""
    steps = {**{n: config.parent_steps for n in taskconfig.parents_of(config)},
             **{n: config.retrain_steps for n in taskconfig.arms_of(config)}}
    in_flight = units.checkpointed_steps_left(config, scale)
    left = 0.0
    for seed in seeds:
        done = 0
        for name, k in steps.items():
            job = Job(config, scale, seed, name)
            done += k if job.done else max(0, k - in_flight.get(str(job), k))
        left += 1 - done / sum(steps.values())
    return left


def steps_per_seed(config: taskconfig.TaskConfig) -> int:
    """PPO steps of one seed: its parents' and its arms'."""
    return len(config.parent_kwargs) * config.parent_steps + len(taskconfig.arms_of(config)) * config.retrain_steps


def estimate(speedups: Mapping[str, float] | None = None, rates: Mapping[str, Mapping[str, float]] | None = None,
             workers: int = 2,
             plan: Mapping[str, Any] | None = None, scale: str = "full") -> pd.DataFrame:
    """Per RL section and protocol: the pilot's recorded CPU hours per seed (seeds 0-4) and the
    finished fresh seeds' (the confirmatory run's, recorded on its own days); the wall hours of
    5 seeds on ``workers`` cores as recorded, and scaled by ``speedups[task]`` (default 1); with
    ``rates[task][trainer]`` (one core's agent-steps per second in a bench run, for the trainer the
    section runs with: ``"sb3"`` or ``"population"``), the same from that rate;
    and the pre-registered fresh seeds left (``seeds_left``: a part-done seed by its steps left), in wall
    hours both ways, and with rates, at the run's own rate too (``at_the_runs_rate``)."""
    plan = preregistration.read() if plan is None else plan
    speedups = speedups or {}
    rows = []
    for section, task in configs.SECTION_TITLES.items():
        for label, name in preregistration.PROTOCOLS.items():
            config = preregistration.config_of(section, name, scale)
            pilot = seed_cpu_seconds(config, range(preregistration.FIRST_FRESH_SEED), scale)
            if not pilot:
                continue
            per_seed = sum(pilot.values()) / len(pilot) / 3600
            s = speedups.get(task, 1.0)
            fresh = preregistration.planned_seeds(plan, section, name)
            done = seed_cpu_seconds(config, fresh, scale)
            left = seeds_left(config, fresh, scale)
            row = {"section": section, "protocol": label, "CPU h per seed (pilot)": per_seed,
                   "CPU h per seed (fresh)": sum(done.values()) / len(done) / 3600 if done else float("nan"),
                   "5 seeds, wall h (recorded)": 5 * per_seed / workers, "speedup": s,
                   "5 seeds, wall h (scaled)": 5 * per_seed / workers / s}
            if rates is not None:
                rate = rates[task][config.trainer]  # the trainer the section's config runs with
                row["CPU h per seed (bench rate)"] = steps_per_seed(config) / rate / 3600
                row["5 seeds, wall h (bench rate)"] = 5 * row["CPU h per seed (bench rate)"] / workers
            row |= {"planned fresh seeds": len(fresh), "finished": len(done), "seeds left": round(left, 2),
                    "left, wall h (scaled)": left * per_seed / workers / s}
            if rates is not None:
                row["left, wall h (bench rate)"] = left / 5 * row["5 seeds, wall h (bench rate)"]
            rows.append(row)
    table = pd.DataFrame(rows)
    return at_the_runs_rate(table) if rates is not None else table


def at_the_runs_rate(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` (``estimate``'s, with bench rates) with two columns more. ``fresh / bench``: each
    sweep's recorded CPU hours per fresh seed over what the bench's rate gives a seed (NaN before a
    fresh seed finishes). ``left, wall h (run's rate)``: the bench-rate hours left, times the median
    of those ratios over the sweeps that have one. The bench times training alone, one unit on one
    core with the other idle; the run keeps both cores busy and evaluates its agents, and the ratio
    is what that costs, measured on the run itself. With no ratio yet, the column is NaN."""
    out = table.copy()
    out["fresh / bench"] = out["CPU h per seed (fresh)"] / out["CPU h per seed (bench rate)"]
    ratio = out["fresh / bench"].median()  # NaNs skipped; NaN when no sweep has a fresh seed
    out["left, wall h (run's rate)"] = out["left, wall h (bench rate)"] * ratio
    return out


def hours_left(table: pd.DataFrame) -> str:
    """One line under ``costs``' table: the wall hours left, summed over the sweeps, at the three
    rates, and the ratio the run's rate rests on (its median, range and count), so that nobody
    sums columns or takes a median by hand. ``table`` is ``at_the_runs_rate``'s."""
    ratios = table["fresh / bench"].dropna()
    if ratios.empty:
        return "no sweep has a fresh seed yet: the run's rate is not measured"
    parts = [f"{table[c].sum():.1f} h {name}" for c, name in (
        ("left, wall h (bench rate)", "at the bench's rates"),
        ("left, wall h (scaled)", "scaled from the pilot's records"),
        ("left, wall h (run's rate)", "at the run's rate"))]
    return (f"left: {', '.join(parts)} (the run's rate is the bench's times {ratios.median():.2f}, the median "
            f"of fresh / bench over {len(ratios)} sweep{'' if len(ratios) == 1 else 's'}, "
            f"{ratios.min():.2f}-{ratios.max():.2f})")


RUN_LOGS = cache.REPO_ROOT / "data" / "preregistration" / "run"
"""tools/confirm_all.sh's committed logs: ``log`` (each sweep's start and end) and ``load``"""


def _stamp(text: str) -> datetime.datetime:
    return datetime.datetime.strptime(text, "%Y-%m-%dT%H:%M:%SZ")


def wall_times(logs: Path = RUN_LOGS) -> pd.DataFrame:
    """Per confirmatory sweep (section and protocol, in the order they ran): its segments (a session
    that ended mid-sweep leaves a start with no end; that segment ends at the last load sample before
    the next start, the sampler dying with the session), the wall hours of its segments, and the
    machine's 5-minute load average over them (mean and max of the samples inside). Sweeps that found
    everything cached (under a minute) are left out."""
    events = []
    for line in (Path(logs) / "log").read_text().splitlines():
        parts = line.split()
        if len(parts) >= 5 and parts[0] == "===":
            events.append((_stamp(parts[1]), parts[2], parts[3], parts[4]))
    load_path = Path(logs) / "load"
    loads = [(_stamp(p[0]), float(p[2])) for p in (line.split() for line in
             (load_path.read_text().splitlines() if load_path.exists() else ())) if len(p) >= 3]
    spans: dict[tuple[str, str], list[tuple[datetime.datetime, datetime.datetime | None]]] = {}
    for i, (when, kind, section, proto) in enumerate(events):
        if kind != "start":
            continue
        later = events[i + 1] if i + 1 < len(events) else None
        ended = bool(later and later[1] == "end" and later[2:] == (section, proto))
        if ended:
            end = later[0]
        else:  # interrupted: the last load sample before the next start, if any
            limit = later[0] if later else datetime.datetime.max
            inside = [t for t, _ in loads if when <= t < limit]
            end = max(inside) if inside else None
        spans.setdefault((section, proto), []).append((when, end, ended))
    rows = []
    for (section, proto), segs in spans.items():
        timed = [(a, b) for a, b, _ in segs if b is not None]
        hours = sum((b - a).total_seconds() for a, b in timed) / 3600
        if hours < 1 / 60 and len(timed) == len(segs):
            continue
        samples = [x for t, x in loads if any(a <= t <= b for a, b in timed)]
        rows.append({"section": section, "protocol": proto, "segments": len(segs), "finished": segs[-1][2],
                     "first start": segs[0][0].strftime("%Y-%m-%d %H:%M"), "wall h": round(hours, 2),
                     "untimed segments": len(segs) - len(timed),
                     "load, mean": round(sum(samples) / len(samples), 2) if samples else float("nan"),
                     "load, max": max(samples) if samples else float("nan")})
    return pd.DataFrame(rows)


__all__ = ["RUN_LOGS", "at_the_runs_rate", "estimate", "job_cpu_seconds", "seed_cpu_seconds", "seeds_left", "steps_per_seed", "wall_times"]
