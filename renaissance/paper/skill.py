"""Parents that have the skill (issue 50), its pilot: the parents' budget B, chosen by a registered rule.

At the paper's 500k steps our Walker2d parents stand (0 of 50 own-variant pilot episodes walk, for
each parent), and so, by their returns, did the paper's. This section first finds a parents'
budget at which they walk, by a rule fixed before its pilot ran (``RULE``, committed as
``data/preregistration/skill-pilot-rule.json``), then fuses parents trained to it.

The pilot trains only parents: the paper's two foot-power variants, SB3's PPO defaults, its 2x64
networks, in the population trainer, each parent once to the largest budget with a snapshot at
each smaller one (``renaissance.budgets``), evaluated on its own variant as every parent is (10
episodes; walks = 5 m or more forward without falling, ``behaviour.gait``). No arm trains in the
pilot, so the budget cannot lean on the claims.

The section's plan (its config at B, claims and seed count) is ``renaissance.paper.skill_plan``;
the run of its arms, ``renaissance.paper.skill_run``.
"""
from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from renaissance.analysis import behaviour
from renaissance.paper import configs
from renaissance.rl.taskconfig import TaskConfig, parent_index, parents_of
from renaissance.sweeps import budgets, cache, jobs, units
from renaissance.sweeps.jobs import sweep_jobs

RULE_FILE = cache.REPO_ROOT / "data" / "preregistration" / "skill-pilot-rule.json"
"""the pilot's rule as committed before the pilot's first result"""
RULE: dict[str, Any] = {
    "section": "Walker2d, parents that have the skill (issue 50)",
    "budgets": [1_000_000, 2_000_000, 3_000_000, 4_000_000],
    "seeds": [0, 1, 2, 3, 4],
    "episodes": 10,
    "walks": f"an own-variant evaluation episode walks when the torso travels at least {behaviour.WALKS_METRES:g} m "
             "forward and the episode does not end early (a fall): renaissance.behaviour.gait",
    "seed passes": 0.7,
    "seeds needed": 4,
    "rule": "B is the smallest budget at which, in at least 4 of the 5 seeds, each of the seed's two parents walks "
            "in at least 70 % of its 10 own-variant evaluation episodes. Budgets are read smallest first; training "
            "stops at B.",
    "if none": "the same pilot with observation normalisation (VecNormalize, as rl-baselines3-zoo trains Walker2d), "
               "declared as a deviation in the config; if that fails too, the section reports that SB3-default PPO "
               "with 2x64 networks does not learn to walk within 4M steps, with the curve, and goes no further",
    "only parents": "no arm is trained before the section's plan is committed",
}
NO_BUDGET = "no budget passes the rule"
"""a pilot's outcome when every budget was read and none passed"""
STOPPED = "neither pilot chose a budget, so the section goes no further: no arm is trained"
"""the end of ``chosen``'s reason when both pilots passed no budget (the rule's "if none")"""
SMOKE_BUDGETS = (512, 1024)
"""smoke scale: two rollouts of 512 steps (the smoke PPO's n_steps)"""


def pilot_config(scale: str = "full", normalize: bool = False) -> TaskConfig:
    """Walker2d (ours) with the parents trained to the largest budget, on the pilot's seeds.

    Deviations from the paper's section: ``parent_steps`` (the paper: 500k; the question of this
    section is what longer-trained parents give), and, only if the rule's fallback is taken,
    ``normalize_obs``."""
    config = configs.section_config("walker2d", scale)
    steps = RULE["budgets"][-1] if scale == "full" else SMOKE_BUDGETS[-1]
    seeds = tuple(RULE["seeds"]) if scale == "full" else config.seeds
    ppo = dataclasses.replace(config.ppo, normalize_obs=True) if normalize else config.ppo
    return dataclasses.replace(config, parent_steps=steps, seeds=seeds, ppo=ppo)


def pilot_budgets(scale: str = "full") -> tuple[int, ...]:
    return tuple(RULE["budgets"]) if scale == "full" else SMOKE_BUDGETS


def table(config: TaskConfig, scale: str = "full") -> pd.DataFrame:
    """One row per seed, parent and budget reached: the own-variant walk share, mean return and
    mean distance (``behaviour.label`` of each recorded episode)."""
    rows = []
    for seed, parents in budgets.snapshots(config, scale, pilot_budgets(scale)).items():
        for parent, found in parents.items():
            for b, result in found.items():
                episodes = [behaviour.label(config, body, r) for body, r in
                            zip(result.eval_own_behaviour, result.eval_own)]
                rows.append({"seed": seed, "parent": parent, "budget": b, "steps": result.steps,
                             "walks": float(np.mean([e["gait"] == "walks" for e in episodes])),
                             "falls": float(np.mean([e["gait"] == "falls" for e in episodes])),
                             "return": float(np.mean(result.eval_own)),
                             "metres": float(np.mean([e["metres"] for e in episodes]))})
    return pd.DataFrame(rows, columns=["seed", "parent", "budget", "steps", "walks", "falls", "return", "metres"])


def seeds_passing(frame: pd.DataFrame, budget: int, parents: Sequence[str], seeds: Sequence[int]) -> tuple[int, int] | None:
    """At ``budget``: (of ``seeds``, those where every parent walks in at least the rule's share,
    and how many seeds), or None while some seed's parent has no snapshot there (no snapshot at all
    included: an empty table decides nothing)."""
    at = frame[frame["budget"] == budget] if len(frame) else frame
    have = set(zip(at["seed"], at["parent"])) if len(at) else set()
    if any((s, p) not in have for s in seeds for p in parents):
        return None
    passed = sum(all(at[(at["seed"] == s) & (at["parent"] == p)]["walks"].iloc[0] >= RULE["seed passes"]
                     for p in parents) for s in seeds)
    return passed, len(seeds)


def chosen_budget(frame: pd.DataFrame, config: TaskConfig, scale: str = "full") -> tuple[int | None, str]:
    """The rule on the snapshots: (B, why), or (None, why) while undecided or when no budget passes."""
    parents = parents_of(config)
    needed = RULE["seeds needed"] if scale == "full" else 1
    for b in pilot_budgets(scale):
        counted = seeds_passing(frame, b, parents, config.seeds)
        if counted is None:
            return None, f"undecided: not every parent has reached {b:,} steps yet"
        if counted[0] >= needed:
            return b, f"{b:,} steps: the parents walk in at least {RULE['seed passes']:.0%} of their episodes in " \
                      f"{counted[0]} of {counted[1]} seeds (the rule needs {needed})"
    return None, NO_BUDGET


def time_left(config: TaskConfig, scale: str = "full", rate: float | None = None) -> str:
    """The pilot's cost as it goes: the parents' PPO steps left (a unit in flight: from its last
    checkpoint; not started: all of them), and the wall time that takes at ``rate`` steps/s per
    agent, by default the rate the first pilot's finished parents recorded (two units side by side
    on two cores, so the parents' steps left over both units' agents)."""
    if rate is None:
        first = pilot_config(scale)
        finished = jobs.load_results(first, scale, parents_of(first))
        rates = [result.steps_per_second for by_job in finished.values() for result in by_job.values()]
        rate = float(np.mean(rates)) if rates else None
    pending = [j for j in sweep_jobs(config, scale, parents_only=True) if not j.done]
    in_flight = units.checkpointed_steps_left(config, scale)
    left = [in_flight.get(str(j), config.parent_steps) for j in pending]
    if not left:
        return "every parent has finished"
    worst = max(left)  # the agents of a unit step together: the slowest unit sets the wall time
    at = f"; about {worst / rate / 3600:.1f} h at {rate:.0f} steps/s per agent (the first pilot's rate)" if rate else ""
    return f"{len(pending)} parents to finish, {sum(left):,} steps left in all, {worst:,} in the unit furthest behind{at}"


def rule_met(normalize: bool = False) -> bool:
    """The pilot's stop: has the rule chosen a budget at full scale? (asked after each snapshot;
    ``normalize``: the fallback pilot's)"""
    config = pilot_config("full", normalize)
    return chosen_budget(table(config, "full"), config, "full")[0] is not None


def check_rule_file() -> None:
    """The committed rule is this module's ``RULE`` (the pilot runs only by the rule it registered)."""
    if not RULE_FILE.exists():
        raise FileNotFoundError(f"{cache.shown_path(RULE_FILE)} is missing: commit the rule before the pilot runs")
    committed = json.loads(RULE_FILE.read_text())
    if committed["rule"] != RULE:
        raise ValueError(f"{cache.shown_path(RULE_FILE)} differs from renaissance.paper.skill.RULE: a registered "
                         "rule changes only by a dated amendment")


def write_rule_file() -> None:
    if RULE_FILE.exists():
        raise FileExistsError(f"{cache.shown_path(RULE_FILE)} exists: a registered rule changes only by a dated amendment")
    cache.atomic_write_json(RULE_FILE, {"registered": time.strftime("%Y-%m-%d"), "rule": RULE})


def chosen(scale: str = "full") -> tuple[int | None, bool, str]:
    """The pilots' decision: (B, whether it is the fallback's, VecNormalize, and why). The first
    pilot's budget if it chose one; else the fallback's; (None, ..., why) while undecided or when
    neither chose one."""
    first = pilot_config(scale)
    budget, why = chosen_budget(table(first, scale), first, scale)
    if budget is not None or not why.startswith("no budget"):
        return budget, False, f"the first pilot: {why}"
    fallback = pilot_config(scale, normalize=True)
    budget, why = chosen_budget(table(fallback, scale), fallback, scale)
    why = f"the first pilot: {NO_BUDGET}; the fallback (VecNormalize): {why}"
    return budget, True, why + (f"; {STOPPED}" if budget is None and why.endswith(NO_BUDGET) else "")


def per_budget(frame: pd.DataFrame, config: TaskConfig, scale: str = "full") -> pd.DataFrame:
    """One row per budget every parent has reached: the seeds that pass the rule (both parents at
    the rule's share or more), and per parent the seeds where it alone does and its mean walk share."""
    parents = parents_of(config)
    rows = []
    for b in pilot_budgets(scale):
        counted = seeds_passing(frame, b, parents, config.seeds)
        if counted is None:
            break
        at = frame[frame["budget"] == b]
        row = {"budget": b, "seeds passing": f"{counted[0]} of {counted[1]}"}
        for parent in parents:
            own = at[at["parent"] == parent]["walks"]
            row[f"{parent}: seeds at {RULE['seed passes']:.0%}+"] = int((own >= RULE["seed passes"]).sum())
            row[f"{parent}: mean walk share"] = round(float(own.mean()), 2)
        rows.append(row)
    return pd.DataFrame(rows)


def reading(pilots: dict[str, tuple[pd.DataFrame, TaskConfig]], scale: str = "full") -> str:
    """The pilots' outcome in sentences, counted from their tables (``pilots``: label to (table,
    config), in the rule's order: the first pilot, then its fallback)."""
    needed = RULE["seeds needed"] if scale == "full" else 1
    out = []
    for label, (frame, config) in pilots.items():
        summary = per_budget(frame, config, scale)
        if not len(summary):
            out.append(f"{label}: no budget reached by every parent yet.")
            continue
        counts = "; ".join(f"{r['budget']:,}: {r['seeds passing']}" for _, r in summary.iterrows())
        budget, why = chosen_budget(frame, config, scale)
        weakest = min(parents_of(config), key=lambda p: summary[f"{p}: mean walk share"].max())
        best = summary[f"{weakest}: mean walk share"].max()
        out.append(f"{label}: seeds where both parents walk in {RULE['seed passes']:.0%} or more of their episodes, "
                   f"per budget, {counts} (the rule needs {needed}); {why}. The parent that holds it back is "
                   f"{weakest} (its mean walk share at best {best:.2f}).")
    decided = [chosen_budget(f, c, scale) for f, c in pilots.values()]
    if any(b is not None for b, _ in decided):
        return " ".join(out)
    if len(decided) == len(pilots) == 2 and all(w == NO_BUDGET for _, w in decided):
        out.append(f"Neither pilot chose a budget: SB3-default PPO with the paper's 2x64 networks does not learn to "
                   f"walk on both of Walker2d's foot-power variants within {max(pilot_budgets(scale)):,} steps, with "
                   "or without observation normalisation, by the registered rule. The section goes no further: "
                   "no arm is trained, as the rule says.")
    return " ".join(out)


def plot_pilot(axes: Any, frame: pd.DataFrame) -> None:
    """Two panels: per seed and parent, the own-variant walk share and mean return against the budget."""
    for (seed, parent), rows in frame.sort_values("budget").groupby(["seed", "parent"]):
        style = "-" if parent_index(parent) == 0 else "--"
        for ax, key in zip(axes, ("walks", "return")):
            ax.plot(rows["budget"] / 1e6, rows[key], style, marker="o", color=f"C{seed % 10}",
                    label=f"seed {seed}, {parent}")
    axes[0].axhline(RULE["seed passes"], color="grey", lw=0.8, ls=":")
    axes[0].set(xlabel="parent budget (M steps)", ylabel="share of own-variant episodes that walk", ylim=(-0.05, 1.05),
                title="Walk share (dotted: the rule's 70 %)")
    axes[1].set(xlabel="parent budget (M steps)", ylabel="mean own-variant return", title="Return")
    if len(frame):
        for ax in axes:
            ax.set_xticks(sorted(frame["budget"].unique() / 1e6))  # the budgets read, not 0.5 M steps apart
        # beside the panel, not over it: ten lines leave no empty corner
        axes[1].legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
    else:
        for ax in axes:
            ax.text(0.5, 0.5, "no snapshot yet", ha="center", va="center", transform=ax.transAxes)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m renaissance.paper.skill",
                                description="The parents-only budget pilot of 'Parents that have the skill'.")
    p.add_argument("command", choices=("pilot", "status"))
    p.add_argument("--scale", default="full", choices=("smoke", "full"))
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--normalize", action="store_true",
                   help="the rule's fallback: the same pilot with VecNormalize (only once the first chose no budget)")
    args = p.parse_args(argv)
    config = pilot_config(args.scale, args.normalize)
    if args.command == "status":
        frame = table(config, args.scale)
        print(frame.to_string(index=False) if len(frame) else "no snapshot yet")
        print(chosen_budget(frame, config, args.scale)[1])
        print(time_left(config, args.scale))
        return 0
    if args.scale == "full":
        check_rule_file()
    if args.normalize:
        first = pilot_config(args.scale)
        budget, why = chosen_budget(table(first, args.scale), first, args.scale)
        if budget is not None or not why.startswith("no budget"):
            raise SystemExit(f"the fallback pilot runs only when the first chose no budget; the first: {why}")
    log = lambda line: print(line, flush=True)  # noqa: E731
    stop = functools.partial(rule_met, args.normalize) if args.scale == "full" else None
    log(f"{time.strftime('%H:%M:%S')} before: {time_left(config, args.scale)}")
    budgets.train(config, args.scale, pilot_budgets(args.scale), stop=stop, workers=args.workers, log=log)
    frame = table(config, args.scale)
    log(f"{time.strftime('%H:%M:%S')} {chosen_budget(frame, config, args.scale)[1]}")
    return 0


__all__ = ["NO_BUDGET", "RULE", "RULE_FILE", "SMOKE_BUDGETS", "STOPPED", "check_rule_file", "chosen", "chosen_budget", "main", "per_budget", "pilot_budgets",
           "pilot_config", "plot_pilot", "reading", "rule_met", "seeds_passing", "table", "time_left", "write_rule_file"]

if __name__ == "__main__":
    sys.exit(main())
