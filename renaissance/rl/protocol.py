"""The paper's RL protocol, task-agnostic: parents, fusion, five retraining arms, evaluation.

One function per step of the paper:

1. ``train_parent``: PPO on one variant of the task (500k steps at full scale); evaluated
   over 10 episodes on its own variant (Table IV) and on the new domain.
2. ``make_arm``: the starting point of one retraining arm on the new domain: a new agent
   from scratch, the OT-fused parents, parent 1, parent 2, or naive averaging.
3. ``retrain_arm``: evaluate that start (the "before retraining" numbers), PPO on the new
   domain for the same budget, recording every training episode's return, then evaluate
   over 10 episodes (Table V).
4. ``curve_on_grid``: a learning curve from the recorded training episodes.

Nothing here touches the filesystem: a step takes its inputs (the task, a seed, the parents'
``Artifact``) and returns its outputs (a JSON-able result and an ``Artifact``), so it can run
in any process on any machine. ``renaissance.sweeps.sweep`` schedules the steps and caches them.
"""
from __future__ import annotations

import io
import json
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO

from renaissance.fusion.observations import ObsStats
from renaissance.fusion.policies import actor_transport_maps, fresh_optimizer, fuse_policies
from renaissance.rl import seeds, training
from renaissance.rl.episodes import (
    evaluate_episodes,
    make_vec_env,
    rollout_observations,
)
from renaissance.rl.taskconfig import (
    FUSION_METHOD,
    INPUT_EPISODES,
    INPUT_SEED,
    NEW,
    ONE_SHOT,
    ONE_SHOT_VARIANTS,
    TaskConfig,
    arms_of,
    is_one_shot,
    kw,
    original_index,
    parent_index,
    parents_of,
)
from renaissance.rl.results import JobResult
from renaissance.rl.training import learn, new_ppo

# ---------------------------------------------------------------------------
# A job's evaluations, the one-shot inputs, learning curves (episodes: renaissance.rl.episodes)
# ---------------------------------------------------------------------------

def _evaluations(model: PPO, task: "TaskConfig", stats: ObsStats | None, **runs: tuple[dict[str, Any], int]) -> dict[str, Any]:
    """``{name: returns}`` of each ``name=(env_kwargs, first seed)``, plus ``name_success`` where
    reported and ``name_behaviour``: per episode, what the body did (``evaluate_episodes``)."""
    out = {}
    for name, (env_kwargs, first) in runs.items():
        body: list[dict[str, Any]] = []
        out[name], success = evaluate_episodes(model, task.env_id, env_kwargs, task.eval_episodes, first, stats, body)
        if success is not None:
            out[f"{name}_success"] = success
        out[f"{name}_behaviour"] = body  # what the body did in each episode (renaissance.analysis.behaviour reads it)
        out[f"{name}_episode_seeds"] = [first + k for k in range(task.eval_episodes)]  # to replay them without the code
    return out


def one_shot_inputs(task: "TaskConfig", parents: list[tuple[PPO, ObsStats | None]]) -> np.ndarray:
    """Observations of the new domain from the parents' own deterministic rollouts (``INPUT_EPISODES``
    each, or as many as the task evaluates if fewer: smoke scale): what the one-shot variants
    match and correct on."""
    new_kwargs = kw(task.new_kwargs)
    episodes = min(INPUT_EPISODES, task.eval_episodes)
    return np.concatenate([rollout_observations(m, task.env_id, new_kwargs, episodes, INPUT_SEED + 100 * i, s)
                           for i, (m, s) in enumerate(parents)])


def curve_on_grid(episodes: list[tuple[int, float, int]], total_steps: int, every: int) -> tuple[list[int], list[float]]:
    """Mean return of training episodes ending in each window ``(g - every, g]``; NaN where none ended."""
    grid = list(range(every, total_steps + 1, every))
    t = np.array([e[0] for e in episodes], dtype=float)
    r = np.array([e[1] for e in episodes], dtype=float)
    means = []
    for g in grid:
        sel = (t > g - every) & (t <= g)
        means.append(float(r[sel].mean()) if sel.any() else float("nan"))
    return grid, means


# ---------------------------------------------------------------------------
# Artifacts: a trained agent as bytes, so that jobs can cross processes and machines
# ---------------------------------------------------------------------------

@dataclass
class Artifact:
    """A trained agent as files: ``model.zip`` (SB3's own format) and, when normalising,
    ``vecnormalize.json`` (the observation statistics). ``files`` maps file name to bytes."""

    files: dict[str, bytes]

    @classmethod
    def of(cls, model: PPO, stats: ObsStats | None) -> "Artifact":
        buf = io.BytesIO()
        model.save(buf)
        files = {"model.zip": buf.getvalue()}
        if stats is not None:
            files["vecnormalize.json"] = (json.dumps(stats.to_json(), indent=1, sort_keys=True) + "\n").encode()
        return cls(files)

    def load(self, env=None) -> tuple[PPO, ObsStats | None]:
        """The PPO (bound to ``env`` if given) and its observation statistics (None without)."""
        model = PPO.load(io.BytesIO(self.files["model.zip"]), env=env, device="cpu")
        stats = None
        if "vecnormalize.json" in self.files:
            stats = ObsStats.from_json(json.loads(self.files["vecnormalize.json"]))
        return model, stats


# ---------------------------------------------------------------------------
# The steps
# ---------------------------------------------------------------------------

def seed_of(seed: int, name: str, init: str = "independent") -> int:
    """The PPO seed of job ``name`` of sweep seed ``seed``: with ``init="independent"`` the parents
    get their own seeds and all arms of a seed share one (common random numbers); with
    ``"shared"`` every job of the seed takes parent 1's, so every network starts from one
    initialisation (``TaskConfig.init``)."""
    if init == "shared":
        return seeds.ppo_seed(seed, 1)
    k = parent_index(name)
    return seeds.ppo_seed(seed, None if k is None else k + 1)


def eval_seed_of(seed: int) -> int:
    """First evaluation-episode seed of sweep seed ``seed`` (``seeds.eval_base``: the scheme is ``renaissance.rl.seeds``)."""
    return seeds.eval_base(seed)


def evaluated_on(task: TaskConfig, seed: int, name: str) -> tuple[dict[str, Any], int, str]:
    """Where job ``name`` of sweep seed ``seed`` is evaluated in its result, as the protocol does
    it: ``(env keyword arguments, first episode seed, result key)``. A parent: its own variant,
    ``seeds.own_variant_episodes``, ``"eval_own"``; an arm: the new domain after retraining,
    ``seeds.new_domain_episodes``, ``"eval_after"``."""
    if name in parents_of(task):
        i = parents_of(task).index(name)
        return kw(task.parent_kwargs[i]), seeds.own_variant_episodes(seed, i), "eval_own"
    return kw(task.new_kwargs), seeds.new_domain_episodes(seed), "eval_after"


def make_arm(task: TaskConfig, seed: int, name: str, parents: list[Artifact] | None) -> tuple[PPO, ObsStats | None]:
    """The starting point of arm ``name`` on the new domain, bound to a new-domain env.

    ``parents``: the parents' artifacts, in order (unused, and may be None, for the "new" arm).
    """
    if name not in arms_of(task):
        raise ValueError(f"unknown arm {name!r}: expected one of {arms_of(task)}")
    ppo_seed, new_kwargs, normalize = seed_of(seed, name, task.init), kw(task.new_kwargs), task.ppo.normalize_obs
    if name == NEW:
        return new_ppo(task.ppo, make_vec_env(task.env_id, new_kwargs, ppo_seed, normalize), ppo_seed), None
    if parents is None or len(parents) != len(task.parent_kwargs):
        raise ValueError(f"arm {name!r} needs the artifacts of all {len(task.parent_kwargs)} parents")
    loaded = [p.load() for p in parents]
    if original_index(name) is not None:
        model, stats = loaded[original_index(name)]
        model.set_env(make_vec_env(task.env_id, new_kwargs, ppo_seed, normalize, stats))
        if task.original_optimizer == "fresh":
            fresh_optimizer(model)  # every arm starts with a fresh Adam, as the fused ones do
        model.set_random_seed(ppo_seed)
        return model, stats
    normalizers = [s for _, s in loaded] if normalize else None
    if is_one_shot(name):
        options = dict(ONE_SHOT_VARIANTS[name[len(ONE_SHOT):]], inputs=one_shot_inputs(task, loaded))
    else:
        options = dict(method=FUSION_METHOD[name])
    alignment = alignment_options(task)
    if not (FUSION_METHOD.get(name) == "ot" or is_one_shot(name)):
        alignment = {"actor_only": alignment["actor_only"]}  # naive averaging aligns nothing
    options.update(alignment)
    # the raw env: fuse_policies wraps it in a VecNormalize holding the parents' merged statistics
    venv = make_vec_env(task.env_id, new_kwargs, ppo_seed, normalize=False)
    fused = fuse_policies([m for m, _ in loaded], env=venv, normalizers=normalizers, seed=ppo_seed, **options)
    return fused, (ObsStats.of(fused.get_vec_normalize_env()) if normalize else None)


def alignment_options(task: TaskConfig) -> dict[str, Any]:
    """``fuse_policies``' alignment options under ``task``'s protocol fields."""
    return dict(align_output=task.align_output, reorder=task.reorder, actor_only=task.fusion_scope == "actor weights")


def fused_arm_maps(task: TaskConfig, parents: list[Artifact]) -> list[list[torch.Tensor]]:
    """The transport maps with which the "fused" arm aligns each later parent's actor onto parent
    1's (``policies.actor_transport_maps``): per later parent, one ``(n, n)`` map per aligned layer."""
    loaded = [p.load() for p in parents]
    normalizers = [s for _, s in loaded] if task.ppo.normalize_obs else None
    return actor_transport_maps([m for m, _ in loaded], normalizers, **alignment_options(task))


@dataclass
class Start:
    """A job's agent, bound to its training env and ready to train for ``steps``; ``finish``
    turns the trained agent, its training episodes and the trainer's record into the job's
    ``(result, artifact)``."""

    model: PPO
    steps: int
    seed: int
    finish: Callable[[list[tuple[int, float, int]], dict[str, Any]], tuple[JobResult, Artifact]]


def start_parent(task: TaskConfig, seed: int, name: str) -> Start:
    """Parent ``name``, fresh, on its variant; its finish evaluates it there and on the new domain."""
    i = parents_of(task).index(name)
    ppo_seed = seed_of(seed, name, task.init)
    env_kwargs = kw(task.parent_kwargs[i])
    venv = make_vec_env(task.env_id, env_kwargs, ppo_seed, task.ppo.normalize_obs)
    model = new_ppo(task.ppo, venv, ppo_seed)

    def finish(episodes, record):
        stats = ObsStats.of(venv) if task.ppo.normalize_obs else None
        grid, curve = curve_on_grid(episodes, task.parent_steps, task.curve_every)
        result = {
            "job": name, "seed": seed, "env_kwargs": env_kwargs, "steps": task.parent_steps, **record,
            **_evaluations(model, task, stats, eval_own=(env_kwargs, seeds.own_variant_episodes(seed, i)),
                           eval_new=(kw(task.new_kwargs), seeds.new_domain_episodes(seed))),
            "episodes": episodes, "grid": grid, "curve": curve,
        }
        return JobResult.from_json(result), Artifact.of(model, stats)

    return Start(model, task.parent_steps, ppo_seed, finish)


def start_arm(task: TaskConfig, seed: int, name: str, parents: list[Artifact] | None) -> Start:
    """Arm ``name``'s start on the new domain, evaluated there already ("before retraining");
    its finish evaluates it again after retraining."""
    new_kwargs = kw(task.new_kwargs)
    model, stats = make_arm(task, seed, name, parents)
    first = seeds.new_domain_episodes(seed)  # the same new-domain episodes for every arm (and the parents)
    before = _evaluations(model, task, stats, eval_before=(new_kwargs, first))

    def finish(episodes, record):
        stats = ObsStats.of(model.get_vec_normalize_env()) if task.ppo.normalize_obs else None
        grid, curve = curve_on_grid(episodes, task.retrain_steps, task.curve_every)
        result = {
            "job": name, "seed": seed, "steps": task.retrain_steps, **record, **before,
            **_evaluations(model, task, stats, eval_after=(new_kwargs, first)),
            "episodes": episodes, "grid": grid, "curve": curve,
        }
        return JobResult.from_json(result), Artifact.of(model, stats)

    return Start(model, task.retrain_steps, seed_of(seed, name, task.init), finish)


def start_job(task: TaskConfig, seed: int, name: str, parents: list[Artifact] | None = None) -> Start:
    """``start_parent`` or ``start_arm`` by ``name``."""
    if name in parents_of(task):
        return start_parent(task, seed, name)
    return start_arm(task, seed, name, parents)


def sb3_record(steps: int, seconds: float) -> dict[str, Any]:
    """What a result records of SB3's loop (``training.learn``) having trained it."""
    return {"trainer": "sb3", "seconds": seconds, "steps_per_second": steps / seconds, "machine": training.machine()}


def train_parent(task: TaskConfig, seed: int, name: str) -> tuple[JobResult, Artifact]:
    """Train parent ``name`` on its variant in SB3's loop; evaluate it on its own variant and on the new domain."""
    s = start_parent(task, seed, name)
    episodes, seconds = learn(s.model, s.steps)
    return s.finish(episodes, sb3_record(s.steps, seconds))


def retrain_arm(task: TaskConfig, seed: int, name: str, parents: list[Artifact] | None) -> tuple[JobResult, Artifact]:
    """Evaluate arm ``name``'s start on the new domain, retrain it there in SB3's loop, evaluate again."""
    s = start_arm(task, seed, name, parents)
    episodes, seconds = learn(s.model, s.steps)
    return s.finish(episodes, sb3_record(s.steps, seconds))


__all__ = [
    "Artifact", "one_shot_inputs", "Start", "curve_on_grid", "eval_seed_of", "evaluated_on", "make_arm", "retrain_arm",
    "seed_of", "start_arm", "start_job", "start_parent", "train_parent"
]
