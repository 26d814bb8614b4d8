"""The run of "Parents that have the skill" (issue 50): the section's arms, in the plan's two stages.

Once a pilot has chosen the parents' budget B (``skill.chosen``), the section trains Walker2d
(ours) with parents at B on the plan's fresh seeds (``skill_plan.section_config``):

1. the first half of the planned seeds, parents and arms;
2. the blinded re-estimation of the plan (``skill_plan.reestimated_count``): each planned comparison's
   SD from the first half without its mean, the count raised (never lowered) to what it needs, at
   most 24, and claim (5)'s role fixed. It is written to ``REESTIMATION_FILE`` before any test is
   read (this module prints only the count and the spreads), and committed before any result of
   the second stage (``tests/test_registration_order.py``);
3. the rest of the seeds, up to the re-estimated count.

    python -m renaissance.paper.skill_run run       # or resume; tools/skill_section.sh in the background
    python -m renaissance.paper.skill_run status    # the stage, the seeds finished, the cost left

Every stage resumes from the cache and the population checkpoints, like any sweep.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Any

import pandas as pd

from renaissance.analysis import behaviour, power
from renaissance.paper import sections, skill, skill_plan
from renaissance.rl.results import Results
from renaissance.rl.taskconfig import TaskConfig, arms_of
from renaissance.sweeps import cache, jobs, sweep, units

REESTIMATION_FILE = cache.REPO_ROOT / "data" / "preregistration" / "skill-reestimation.json"
"""the blinded re-estimation's count, written once the first half is scored, before any test is read"""


def reestimation_file(scale: str = "full") -> Path:
    """Where the re-estimation is written: the registered file at full scale; beside the smoke
    results otherwise (a smoke run never writes into the pre-registration)."""
    return REESTIMATION_FILE if scale == "full" else cache.results_dir() / "skill-reestimation-smoke.json"
MAX_POPULATION = 16
"""the largest population unit, as the confirmatory run trained (a kill loses at most this many agents' progress)"""


def first_half(seeds: list[int]) -> list[int]:
    """The plan's first stage: the first half of its seeds, rounded up (10 of 19)."""
    return seeds[:(len(seeds) + 1) // 2]


def config_of(scale: str = "full") -> TaskConfig:
    """The section's config at the chosen B (refused while no pilot has chosen one). At smoke scale
    the pipeline's check: parents of 1,024 steps never walk, so no pilot chooses there, and the arms
    train at the smoke budget with the fallback's VecNormalize."""
    if scale != "full":
        return skill_plan.section_config(skill.SMOKE_BUDGETS[-1], scale, normalize=True)
    budget, normalize, why = skill.chosen(scale)
    if budget is None:
        raise SystemExit(f"no arm trains before a pilot chooses B: {why}")
    return skill_plan.section_config(budget, scale, normalize)


def reestimate(config: TaskConfig, scale: str = "full", seeds: list[int] | None = None) -> dict[str, Any]:
    """The blinded re-estimation on ``config``'s seeds (the first half): the count, one row per
    planned comparison (blinded SD, seeds needed), claim (5)'s power at the count and its role, and
    the seeds to score: the count's from the plan's first seed at full scale, ``seeds`` (the
    section's own) otherwise. Reads only the paired differences' root mean square, never a test's
    outcome."""
    plan = json.loads(skill_plan.PLAN_FILE.read_text())
    entry = next(iter(plan["sections"].values()))["ours"]
    results = sections.section("walker2d").results(config, scale)
    if sorted(results) != list(config.seeds):
        raise ValueError(f"the re-estimation needs every seed of the first half finished: have {sorted(results)}, "
                         f"need {list(config.seeds)}")
    moves = behaviour.of_jobs(config, scale, arms_of(config))
    scored = skill_plan.walker2d_with_walks(config, results, moves)
    count, rows = skill_plan.reestimated_count(entry, scored)
    walks = [power.paired_t_power(count, r["blinded sd"], skill_plan.WALK_MARGIN, entry["first-step level"])
             for r in rows if r["claim"] == 5]
    low = min(walks) if walks else None
    role = "primary" if low is not None and low >= plan["exploratory below"] else "exploratory"
    return {"date": time.strftime("%Y-%m-%d"), "first half": list(config.seeds), "planned seeds": len(entry["seeds"]),
            "count": count, "comparisons": rows,
            "seeds": list(range(skill_plan.FIRST_SEED, skill_plan.FIRST_SEED + count)) if scale == "full" else list(seeds or config.seeds),
            "claim 5 power at the count": None if low is None else round(low, 3), "claim 5 role": role,
            "rule": plan["re-estimation"]}


def final_seeds(scale: str = "full") -> list[int] | None:
    """The seeds the section scores: the re-estimated count's (None before the re-estimation)."""
    path = reestimation_file(scale)
    if not path.exists():
        return None
    return list(json.loads(path.read_text())["seeds"])


def stage(config: TaskConfig, scale: str = "full") -> tuple[str, TaskConfig]:
    """Where the run stands: ("first half" | "second stage", the config of the seeds it trains now)."""
    seeds = final_seeds(scale)
    if seeds is None:
        return "first half", dataclasses.replace(config, seeds=tuple(first_half(list(config.seeds))))
    return "second stage", dataclasses.replace(config, seeds=tuple(seeds))


def run(workers: int = 2, log: Any = print, scale: str = "full") -> int:
    """Train (or resume) the stage the run is in; at the first half's end, re-estimate and go on.
    Returns 0 when every seed is finished, 1 when a job failed (the others are kept)."""
    config = config_of(scale)
    while True:
        name, now = stage(config, scale)
        log(f"{time.strftime('%H:%M:%S')} {name}: seeds {now.seeds[0]}-{now.seeds[-1]} ({len(now.seeds)}); "
            f"{units.cost_estimate(now, scale, workers)}")
        try:
            sweep.run_sweep(now, scale, max_workers=workers, log=log, max_population=MAX_POPULATION, progress=False)
        except sweep.SweepError as e:
            log(f"error: {e}")
            return 1
        if name == "second stage":
            log(f"{time.strftime('%H:%M:%S')} every seed of the section is finished ({len(now.seeds)})")
            return 0
        found = reestimate(now, scale, list(config.seeds))
        cache.atomic_write_json(reestimation_file(scale), found)
        log(f"{time.strftime('%H:%M:%S')} re-estimated: {found['count']} seeds (planned {found['planned seeds']}); "
            f"claim (5) {found['claim 5 role']}; written to {cache.shown_path(reestimation_file(scale))}: commit it "
            "before any second-stage result")


def shown(scale: str = "full", train_missing: bool = True) -> tuple[TaskConfig | None, Results, str, bool]:
    """What notebook 08 shows of the arms: (config, results, why, whether the claims are read).

    Full scale: nothing before a pilot chose B, and nothing before the re-estimation (no arm's result
    is read before the count is final); then the finished seeds of the final count (the run trains
    them in the background: the notebook never does), and the claims once every one is finished.
    Smoke: the staged run trained here (``train_missing``), both stages, claims read."""
    if scale != "full":
        if train_missing:
            run(workers=1, log=lambda line: None, scale=scale)
        config = stage(config_of(scale), scale)[1]
        return config, sections.section("walker2d").results(config, scale), "smoke scale: the pipeline's check", True
    budget, normalize, why = skill.chosen(scale)
    if budget is None:
        return None, {}, f"no arm is trained: {why}", False
    name, config = stage(skill_plan.section_config(budget, scale, normalize), scale)
    if name == "first half":
        done = len(jobs.load_results(config, scale))
        return None, {}, (f"B = {budget:,}: the first half runs ({done} of {len(config.seeds)} seeds finished); nothing "
                          "of the arms is shown before the re-estimation fixes the count"), False
    results = sections.section("walker2d").results(config, scale)
    complete = sorted(results) == list(config.seeds)
    return config, results, (f"B = {budget:,}{' with VecNormalize' if normalize else ''}: {len(results)} of "
                             f"{len(config.seeds)} seeds finished" + ("" if complete else "; the claims are read "
                                                                     "once every one is")), complete


def answer_rows(scale: str = "full") -> tuple[pd.DataFrame, str]:
    """The section's rows for 06's answer, and where its run stands: one row per primary claim of
    its plan, the registered label once every seed of the final count is finished (``shown``); "not
    run" when neither pilot chose a budget (the rule ends the section there); else "pending"."""
    config, results, why, read = shown(scale, train_missing=False)
    unscored = "not run: no pilot chose a budget" if skill.STOPPED in why else "pending"
    scored = {}
    if read and results:
        moves = behaviour.of_jobs(config, scale, arms_of(config))
        scored = {c.primary: c for c in skill_plan.walker2d_with_walks(config, results, moves) if c.primary}
    entry = next(iter(json.loads(skill_plan.PLAN_FILE.read_text())["sections"].values()))["ours"]
    return pd.DataFrame([{"section": "Walker2d, skilled parents (08)", "claim": f"({c['number']}) {c['claim']}",
                          "role": c["role"].split(";")[0], "ours": scored[c["number"]].verdict if c["number"] in scored
                          else unscored, "seeds": len(results)} for c in entry["primary"]]), why


def status() -> str:
    budget, normalize, why = skill.chosen()
    if budget is None:
        return f"no arm trains yet: {why}"
    config = skill_plan.section_config(budget, "full", normalize)
    name, now = stage(config)
    finished = jobs.load_results(now, "full")
    return (f"B = {budget:,}{' with VecNormalize' if normalize else ''} ({why})\n{name}: "
            f"{len(finished)} of {len(now.seeds)} seeds finished in {cache.shown_path(jobs.sweep_dir(now, 'full'))}\n"
            f"{units.cost_estimate(now, 'full')}")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m renaissance.paper.skill_run",
                                description="The arms of 'Parents that have the skill', in the plan's two stages.")
    p.add_argument("command", choices=("run", "status"))
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    if args.command == "status":
        print(status())
        return 0
    return run(args.workers, log=lambda line: print(line, flush=True))


__all__ = ["MAX_POPULATION", "REESTIMATION_FILE", "answer_rows", "config_of", "reestimation_file", "final_seeds", "first_half", "main", "reestimate", "run",
           "shown", "stage", "status"]

if __name__ == "__main__":
    sys.exit(main())
