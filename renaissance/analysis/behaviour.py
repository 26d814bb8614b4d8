"""What the agents do, beside what they score: per evaluation episode, the robot's behaviour.

Returns rank agents; they do not say whether a Walker2d walks. This module replays each finished
job's recorded evaluation episodes (the same model, env, observation statistics and episode seeds
as ``protocol.evaluated_on``) and records, beside the return, what the body did:

- locomotion (Walker2d, HalfCheetah): the torso's forward distance (metres), the mean forward
  velocity, whether the episode ended early (a fall: the simulator's termination), and a gait
  label (``gait``);
- FetchReach: success at the episode's end and the share of steps within the goal tolerance;
- Reacher: the steps at the target (the steps with a positive reward: 0.1 each).

Jobs evaluated since behaviour was recorded carry it in their results (``eval_after_behaviour``,
... : ``episodes.evaluate_episodes``), exactly the evaluated episodes. Older jobs are replayed on
their recorded episode seeds; a replay is the recorded episode only where the machine's float path
is the recording machine's, so each replayed row keeps the recorded return beside its own and
``drift`` says how far they are (cached beside each seed's jobs, ``behaviour.json``).

**Gait labels**, from the pybullet walkers' reward, fixed before any arm's behaviour was tabulated:
the alive bonus is +1 a step while upright, and the progress term pays about 1 / dt = 60.6 per
metre of forward travel (``dt = 0.0165`` s). So a 1,000-step episode that stands still scores
about 1,000 less the costs, and each metre walked adds about 61. An episode *falls* when the
simulator ends it early; it *walks* when the torso travels at least ``WALKS_METRES`` forward
(5 m in the 16.5 s of a full episode: 0.3 m/s, a third of a slow human pace, and about +300 in
return); otherwise it *stands* (upright, at most shuffling).
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from renaissance.rl.episodes import evaluate_episodes
from renaissance.rl.protocol import evaluated_on
from renaissance.rl.taskconfig import TaskConfig
from renaissance.sweeps.folder import SweepFolder

WALKS_METRES = 5.0
"""an episode walks (or runs) when the torso travels at least this far forward (module docstring)"""
GAITS = ("walks", "stands", "falls")
LOCOMOTION = {"renaissance/Walker2DPower-v0": "walk", "renaissance/HalfCheetahPower-v0": "run"}
"""the locomotion envs (a fact of the env, not of a task's name), and what an episode of each that
travels ``WALKS_METRES`` does, in the tables' words"""
AT_A_TARGET = ("renaissance/ReacherQuadrants-v0",)
"""the envs whose positive-reward steps are steps at a target (Reacher's 0.1 a step there)"""


def verb(task: TaskConfig) -> str:
    """What ``task``'s travelling episodes do: "walk", "run" (``LOCOMOTION``), "walk" for any other env."""
    return LOCOMOTION.get(task.env_id, "walk")


PYBULLET_DT = 0.0165
"""seconds per step of the pybullet walkers (their ``scene.dt``)"""


def gait(distance: float, fell: bool) -> str:
    """The episode's label: "falls" when it ended early, else "walks" (at least ``WALKS_METRES``) or "stands"."""
    return "falls" if fell else "walks" if distance >= WALKS_METRES else "stands"


def label(task: TaskConfig, body: dict[str, Any], ret: float) -> dict[str, Any]:
    """One episode's recorded body (``episodes.evaluate_episodes``' ``behaviour``) as this module
    tables it: its return, and per task the quantities of the module docstring."""
    out: dict[str, Any] = {"return": ret, "steps": body["steps"]}
    if task.env_id in LOCOMOTION:
        fell = bool(body["terminated"])
        out |= {"metres": body["metres"], "velocity": body["metres"] / (body["steps"] * PYBULLET_DT), "fell": fell,
                "gait": gait(body["metres"], fell)}
    elif "success steps" in body:
        out |= {"success within tolerance at the end": None, "share within tolerance": body["success steps"] / body["steps"]}
    elif task.env_id in AT_A_TARGET:
        out |= {"steps at target": body["positive reward steps"]}
    return out


def episodes_of(task: TaskConfig, scale: str, seed: int, name: str) -> list[dict[str, Any]]:
    """Job ``name`` of seed ``seed``'s evaluation episodes with their behaviour: as recorded where the
    sweep recorded it (its jobs since behaviour was recorded), else replayed here on the recorded
    episode seeds, each row then carrying ``"replayed": True`` and its ``"recorded return"`` (a
    machine whose float path differs replays to other returns, and then to other behaviour)."""
    run = SweepFolder(task, scale)
    result = run.result(seed, name)
    variant, first, key = evaluated_on(task, seed, name)
    success, recorded = result.success(key), result.behaviour(key)
    if recorded is not None:
        rows = [label(task, b, r) for b, r in zip(recorded, result.returns(key))]
    else:
        model, stats = run.model(seed, name)
        body: list[dict[str, Any]] = []
        returns, success = evaluate_episodes(model, task.env_id, variant, len(result.returns(key)), first, stats, body)
        rows = [label(task, b, r) | {"replayed": True, "recorded return": want}
                for b, r, want in zip(body, returns, result.returns(key))]
    if success is not None:
        for row, ok in zip(rows, success):
            row["success within tolerance at the end"] = ok
    return rows


def of_jobs(task: TaskConfig, scale: str, names: Sequence[str], seeds: Sequence[int] | None = None
            ) -> dict[int, dict[str, list[dict[str, Any]]]]:
    """``{seed: {job: episodes}}`` for the finished seeds (``episodes_of``); replays are cached in
    ``behaviour.json`` beside each seed's jobs."""
    run = SweepFolder(task, scale)
    return {seed: run.derived_per_job(seed, "behaviour.json", names, lambda n: episodes_of(task, scale, seed, n),
                                      keep=lambda episodes: any(e.get("replayed") for e in episodes))
            for seed in (task.seeds if seeds is None else seeds) if run.done(seed, names)}


def drift(behaviour: dict[int, dict[str, list[dict[str, Any]]]]) -> dict[str, Any]:
    """How far the replayed returns are from the recorded ones: episodes replayed, how many differ,
    the largest difference (0 and none where every episode was recorded with its behaviour)."""
    eps = [e for s in behaviour.values() for n in s for e in s[n] if e.get("replayed")]
    diffs = [abs(e["return"] - e["recorded return"]) for e in eps]
    return {"episodes replayed": len(eps), "episodes whose return differs": int(sum(d > 0 for d in diffs)),
            "largest difference": float(max(diffs, default=0.0)),
            "differences above 100": int(sum(d > 100 for d in diffs))}


def table(behaviour: dict[int, dict[str, list[dict[str, Any]]]]) -> pd.DataFrame:
    """Per job, over every seed's episodes: for locomotion the mean metres and the share of episodes
    that walk, stand and fall (with the seeds where at least one episode walks); for FetchReach the
    success rate and the share of steps within tolerance; for Reacher the mean steps at the target."""
    rows = {}
    names = list(next(iter(behaviour.values()))) if behaviour else []
    for n in names:
        eps = [e for s in behaviour.values() for e in s[n]]
        row: dict[str, Any] = {"episodes": len(eps), "seeds": len(behaviour)}
        if eps and "gait" in eps[0]:
            row |= {"metres (mean)": float(np.mean([e["metres"] for e in eps])),
                    "metres (max)": float(np.max([e["metres"] for e in eps])),
                    **{f"share that {g[:-1] if g.endswith('s') else g}": float(np.mean([e["gait"] == g for e in eps]))
                       for g in GAITS},
                    "seeds with a walking episode": int(sum(any(e["gait"] == "walks" for e in s[n])
                                                            for s in behaviour.values()))}
        elif eps and eps[0].get("success within tolerance at the end") is not None:
            row |= {"success rate": float(np.mean([e["success within tolerance at the end"] for e in eps])),
                    "share of steps within tolerance": float(np.mean([e["share within tolerance"] for e in eps]))}
        elif eps and "steps at target" in eps[0]:
            row |= {"steps at target (mean)": float(np.mean([e["steps at target"] for e in eps]))}
        rows[n] = row
    return pd.DataFrame(rows).T


def columns(behaviour: dict[int, dict[str, list[dict[str, Any]]]], verb: str = "walk") -> pd.DataFrame:
    """Per job, the behaviour columns beside a returns table (Tables IV and V): locomotion the
    mean metres and "k of n" episodes that walk (``verb``); FetchReach the success rate; Reacher
    the mean steps at the target. Counted here from every seed's episodes."""
    out = {}
    for n, row in table(behaviour).iterrows():
        eps = int(row["episodes"])
        if "share that walk" in row and not pd.isna(row["share that walk"]):
            out[n] = {"metres (mean)": f"{row['metres (mean)']:.1f}",
                      f"episodes that {verb}": f"{int(round(row['share that walk'] * eps))} of {eps}"}
        elif "success rate" in row and not pd.isna(row["success rate"]):
            out[n] = {"success": f"{row['success rate']:.0%} of {eps}"}
        elif "steps at target (mean)" in row and not pd.isna(row["steps at target (mean)"]):
            out[n] = {"steps at target (mean)": f"{row['steps at target (mean)']:.1f}"}
    return pd.DataFrame(out).T


def per_seed(behaviour: dict[int, dict[str, list[dict[str, Any]]]], key: str = "walks") -> dict[str, np.ndarray]:
    """Per job, each seed's share of episodes with gait ``key`` (or mean of a numeric ``key``): ``{job: (n_seeds,)}``."""
    names = list(next(iter(behaviour.values()))) if behaviour else []
    if key in GAITS:
        return {n: np.array([np.mean([e["gait"] == key for e in s[n]]) for s in behaviour.values()]) for n in names}
    return {n: np.array([np.mean([e[key] for e in s[n]]) for s in behaviour.values()]) for n in names}


def same_agents(behaviour: dict[int, dict[str, list[dict[str, Any]]]], a: str, b: str) -> bool:
    """Whether jobs ``a`` and ``b`` are the same agents in every seed: their recorded evaluation returns
    are equal episode for episode (the arms share their evaluation episodes, so only identical agents
    agree to the last bit). A share of episodes can be equal without that."""
    def returns(episodes: list[dict[str, Any]]) -> list[float]:
        return [e.get("recorded return", e["return"]) for e in episodes]
    return bool(behaviour) and all(returns(s[a]) == returns(s[b]) for s in behaviour.values())


def reading(behaviour: dict[int, dict[str, list[dict[str, Any]]]], verb: str = "walk") -> str:
    """Per job, in words and counted here: how many of its episodes walk (run), stand and fall, in
    how many seeds at least one walks, and the mean and largest torso travel (Markdown)."""
    lines = []
    for n, row in table(behaviour).iterrows():
        if "share that walk" not in row:
            continue
        eps = int(row["episodes"])
        k = {g: int(round(row[f"share that {g[:-1]}"] * eps)) for g in GAITS}
        lines.append(f"- *{n}*: {k['walks']} of {eps} episodes {verb} ({int(row['seeds with a walking episode'])} of "
                     f"{int(row['seeds'])} seeds have one), {k['stands']} stand, {k['falls']} fall; the torso travels "
                     f"{row['metres (mean)']:.1f} m on average, {row['metres (max)']:.1f} m at most.")
    return "\n".join(lines)


def returns_by_gait(behaviour: dict[int, dict[str, list[dict[str, Any]]]]) -> dict[str, tuple[int, float, float, float]]:
    """Over every job's episodes: per gait, ``(episodes, mean return, lowest, highest)``."""
    eps = [e for s in behaviour.values() for n in s for e in s[n] if "gait" in e]
    out = {}
    for g in GAITS:
        r = [e["return"] for e in eps if e["gait"] == g]
        if r:
            out[g] = (len(r), float(np.mean(r)), float(np.min(r)), float(np.max(r)))
    return out


def against_a_single_run(behaviour: dict[int, dict[str, list[dict[str, Any]]]], paper_return: float,
                         verb: str = "walk") -> str:
    """What a return such as the paper's single run means here, from these episodes (Markdown): the
    returns each gait earns, and which gait's range holds ``paper_return``."""
    by = returns_by_gait(behaviour)
    if not by:
        return ""
    def does(g: str) -> str:  # "walks" in the caller's verb ("runs" for HalfCheetah), the others as they are
        return f"{verb}s" if g == "walks" else g

    parts = [f"an episode that {does(g)} scores {m:.0f} on average ({lo:.0f} to {hi:.0f}, {n} episodes)"
             for g, (n, m, lo, hi) in by.items()]
    holds = [g for g, (_, _, lo, hi) in by.items() if lo <= paper_return <= hi]
    where = ("in no gait's range here" if not holds else
             f"only in the range of the episodes that {does(holds[0])[:-1]}" if len(holds) == 1
             else "in the ranges of the episodes that " + " and ".join(does(g)[:-1] for g in holds))
    return f"Here {'; '.join(parts)}. The paper's single run, at {paper_return:.2f}, lies {where}."


__all__ = ["against_a_single_run", "columns", "returns_by_gait", "reading", "GAITS", "LOCOMOTION", "AT_A_TARGET", "verb", "PYBULLET_DT", "WALKS_METRES", "drift", "episodes_of", "gait", "label", "of_jobs",
           "per_seed", "table"]
