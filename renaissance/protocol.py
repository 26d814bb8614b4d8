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
in any process on any machine. ``renaissance.sweep`` schedules the steps and caches them.
"""
from __future__ import annotations

import dataclasses
import io
import json
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO

from . import cache
from .docfields import document_fields
from .episodes import (Step, evaluate, evaluate_episodes, make_env, make_vec_env,  # noqa: F401  (re-exported)
                       normalize_obs, play_episode, rollout_observations)
from .policies import ObsStats, actor_transport_maps, fresh_optimizer, fuse_policies
from .training import PPOConfig, learn, new_ppo

#: Parent-training jobs, and the retraining arms in the paper's order (Table V rows:
#: new agent, fused agent, original agent 1, original agent 2, naive averaging).
PARENTS = ("parent 1", "parent 2")
ARMS = ("new", "fused", "original 1", "original 2", "naive averaging")
MAX_PARENTS = 49
"""parent k's PPO seed is ``1000 * seed + k``, clear of the arms' ``+ 100`` (``seed_of``)"""
FUSION_METHOD = {"fused": "ot", "naive averaging": "average"}
TRAINERS = ("sb3", "population")

#: One-shot fusion variants (beyond the paper): name -> options of ``policies.fuse_policies``.
ONE_SHOT_VARIANTS: dict[str, dict[str, Any]] = {
    "weights-OT (paper)": dict(method="ot", match="weights", correct=False),
    "weights-OT + correction": dict(method="ot", match="weights", correct=True),
    "activations-OT": dict(method="ot", match="activations", correct=False),
    "activations-OT + correction": dict(method="ot", match="activations", correct=True),
    "naive averaging": dict(method="average", match="weights", correct=False),
    "naive averaging + correction": dict(method="average", match="weights", correct=True),
}
ONE_SHOT = "one-shot: "
INPUT_SEED = 90_000  # the one-shot inputs' rollouts start here, far from every evaluation seed
INPUT_EPISODES = 10


#: The protocol fields (``TaskConfig``'s last five), their choices and their defaults (ours).
PROTOCOL_CHOICES: dict[str, tuple] = {"init": ("independent", "shared"), "fusion_scope": ("policy", "actor weights"),
                                      "align_output": (False, True), "reorder": ("map", "notebook"),
                                      "original_optimizer": ("fresh", "trained")}
PROTOCOL_DEFAULTS: dict[str, Any] = {name: choices[0] for name, choices in PROTOCOL_CHOICES.items()}


def parents_of(task: "TaskConfig") -> tuple[str, ...]:
    """``"parent 1"`` ... ``"parent N"``, one per variant of ``task.parent_kwargs`` (the paper: two)."""
    return tuple(f"parent {k + 1}" for k in range(len(task.parent_kwargs)))


def arms_of(task: "TaskConfig") -> tuple[str, ...]:
    """The arms in the paper's order (new, fused, an "original k" per parent, naive averaging),
    then the task's extra arms. With two parents: ``ARMS`` and the extras."""
    originals = tuple(f"original {k + 1}" for k in range(len(task.parent_kwargs)))
    return ("new", "fused", *originals, "naive averaging") + tuple(task.extra_arms)


def original_index(name: str) -> int | None:
    """Which parent arm ``"original k"`` retrains (``k - 1``); None for any other arm."""
    head, _, k = name.rpartition(" ")
    return int(k) - 1 if head == "original" and k.isdigit() and int(k) >= 1 else None


@dataclass(frozen=True)
class TaskConfig:
    """One RL section of the paper: variants, budgets, evaluation, seeds."""

    name: str
    """short task name (results directory)"""
    env_id: str
    """registered gymnasium id (see renaissance.envs)"""
    parent_kwargs: tuple[tuple[tuple[str, Any], ...], ...]
    """keyword arguments of the parents' variants (the paper: two; any number from two up), each
    a dict or sorted (key, value) tuples; parent k trains on the k-th, and "original k" retrains it"""
    new_kwargs: tuple[tuple[str, Any], ...]
    """keyword arguments of the new domain"""
    parent_steps: int = 500_000
    """PPO steps per parent (paper: 500k)"""
    retrain_steps: int = 500_000
    """PPO steps per retraining arm (paper: 500k; FetchReach 200k)"""
    eval_episodes: int = 10
    """deterministic evaluation episodes (paper: 10)"""
    curve_every: int = 10_000
    """learning-curve grid step: mean return of training episodes ending in each window"""
    threshold: float | None = None
    """return threshold of the paper's speed claim, if any"""
    equivalence_margin: float | None = None
    """analysis only, never in the cache key: the practical margin of the verdicts' equivalence test
    (two arms whose mean returns differ by less are equivalent for a robot's purposes); None: no test"""
    seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    """seeds; each trains its own parents"""
    ppo: PPOConfig = field(default_factory=PPOConfig)
    """PPO hyperparameters"""
    trainer: str = "sb3"
    """"sb3": SB3's loop, one agent per process (bitwise SB3); "population": ``renaissance.population``,
    a seed's parents and a seed's arms each trained in lockstep (the same PPO, not bitwise)"""
    extra_arms: tuple[str, ...] = ()
    """arms beyond the paper's five, run beside them from the same parents: ``"one-shot: <variant>"``
    starts from a ``ONE_SHOT_VARIANTS`` fusion (beyond the paper; see renaissance.oneshot)"""

    # How the paper's author ran it (julia-lina-tan/rl-policy-fusion, rl_policy_fusion_new.ipynb,
    # whose printed numbers are the paper's Reacher column of Table V). The defaults are ours and
    # stay out of the cache key; ``tasks.as_published`` sets every field to the notebook's value.
    init: str = "independent"
    """"independent": each parent and the arms start from their own seeds (ours); "shared": every
    network of a seed starts from one initialisation and one PPO seed (the notebook creates both
    parents, the new agent and the fused agent as ``PPO('MlpPolicy', env, seed=1)``)"""
    fusion_scope: str = "policy"
    """"policy": the fused agent is the fused actor, critic and log_std (ours); "actor weights": only
    the actor's weight matrices, matched on the weights alone, go into a freshly initialised PPO,
    whose biases, log_std and critic stay at their initialisation (the notebook's replace_policy)"""
    align_output: bool = False
    """also match and permute the output layer, so actions may swap (Algorithm 1 loops to i = N;
    the notebook's ``align_nodes(..., stop_layer_k=3)`` aligns the action layer)"""
    reorder: str = "map"
    """"map": each layer's incoming weights are re-ordered by the previous layer's map (Algorithm 1's
    text); "notebook": by its inverse, as the notebook's ``alignment_idx`` bookkeeping does, which
    is not function preserving (``fusion.align_layers``)"""
    original_optimizer: str = "fresh"
    """"fresh": the retrained originals start with a new Adam, as the fused arms do (ours);
    "trained": they keep their parent training's Adam state (the notebook calls
    ``model_one.learn`` again on the same model)"""

    def __post_init__(self) -> None:
        _check_fields(self)
        # keyword arguments given as dicts (or lists) become the sorted tuples a cache key needs
        object.__setattr__(self, "parent_kwargs", tuple(_freeze(p) for p in self.parent_kwargs))
        object.__setattr__(self, "new_kwargs", _freeze(self.new_kwargs))
        if not 2 <= len(self.parent_kwargs) <= MAX_PARENTS:
            raise ValueError(f"parent_kwargs must hold the keyword arguments of 2 to {MAX_PARENTS} parents' variants, "
                             f"got {len(self.parent_kwargs)}")
        for where, pairs in (*zip(parents_of(self), self.parent_kwargs), ("new domain", self.new_kwargs)):
            if not all(isinstance(p, tuple) and len(p) == 2 and isinstance(p[0], str) for p in pairs):
                raise ValueError(f"{where}: keyword arguments must be a dict or (name, value) pairs, got {pairs!r}")
        if self.trainer not in TRAINERS:
            raise ValueError(f"unknown trainer {self.trainer!r}: expected one of {TRAINERS}")
        for name, allowed in PROTOCOL_CHOICES.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"unknown {name} {getattr(self, name)!r}: expected one of {allowed}")
        for arm in self.extra_arms:
            if not arm.startswith(ONE_SHOT) or arm[len(ONE_SHOT):] not in ONE_SHOT_VARIANTS:
                raise ValueError(f"unknown extra arm {arm!r}: expected {ONE_SHOT!r} and one of {list(ONE_SHOT_VARIANTS)}")

    def domains(self) -> dict[str, dict[str, Any]]:
        """``{"parent 1": kwargs, "parent 2": kwargs, ..., "new domain": kwargs}``: each variant's env keyword arguments."""
        return {**{p: kw(k) for p, k in zip(parents_of(self), self.parent_kwargs)}, "new domain": kw(self.new_kwargs)}

    def key(self) -> str:
        """Cache key of the task's jobs: every field that trains, so not ``seeds`` nor the analysis's
        ``threshold`` and ``equivalence_margin`` (changing a number the claims read retrains nothing).

        ``trainer`` enters only when it is not "sb3": SB3's loop made the results committed
        before the field existed, and their key must not move. ``extra_arms`` never enters: an
        added arm changes no other job's numbers, so it sits beside them, from the same parents."""
        d = dataclasses.asdict(self)
        d.pop("seeds")
        d.pop("extra_arms")
        d.pop("equivalence_margin")  # the analysis's, not the training's
        d.pop("threshold")  # the claims', not the training's (tools/migrate_cache_keys.py moved the folders once)
        if d["trainer"] == "sb3":
            d.pop("trainer")
        for name, default in PROTOCOL_DEFAULTS.items():  # ours: as before the fields existed
            if d[name] == default:
                d.pop(name)
        return cache.config_key(d)


def _is_int(x: Any) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, (bool, np.bool_))


def _check_fields(task: "TaskConfig") -> None:
    """Every field's type and range, before anything is computed: one ``ValueError`` naming the
    field, what it expects and what it got."""
    def bad(field_name: str, expected: str, got: Any) -> ValueError:
        return ValueError(f"TaskConfig.{field_name} must be {expected}, got {got!r} ({type(got).__name__})")

    for name in ("name", "env_id"):
        if not isinstance(getattr(task, name), str) or not getattr(task, name):
            raise bad(name, "a non-empty string", getattr(task, name))
    for name in ("parent_steps", "retrain_steps", "eval_episodes", "curve_every"):
        if not _is_int(getattr(task, name)) or getattr(task, name) < 1:
            raise bad(name, "a positive int (e.g. 500_000)", getattr(task, name))
    if task.threshold is not None and not (_is_number(task.threshold) and np.isfinite(task.threshold)):
        raise bad("threshold", "None or a finite number (e.g. -900.0)", task.threshold)
    if task.equivalence_margin is not None and not (_is_number(task.equivalence_margin) and task.equivalence_margin > 0):
        raise bad("equivalence_margin", "None or a positive number", task.equivalence_margin)
    seeds = task.seeds
    if (not isinstance(seeds, (tuple, list)) or not seeds or not all(_is_int(x) and x >= 0 for x in seeds)
            or len(set(seeds)) != len(seeds)):
        raise bad("seeds", "a non-empty sequence of distinct non-negative ints (e.g. (0, 1, 2))", seeds)
    object.__setattr__(task, "seeds", tuple(int(x) for x in seeds))
    if not isinstance(task.parent_kwargs, (tuple, list)):
        raise bad("parent_kwargs", "a sequence of each parent's keyword arguments (dicts)", task.parent_kwargs)
    for k, p in enumerate(task.parent_kwargs, start=1):
        if not isinstance(p, (dict, tuple, list)):
            raise ValueError(f"TaskConfig.parent_kwargs: parent {k}'s keyword arguments must be a dict (e.g. "
                             f"{{'mass': {p!r}}}), got {p!r} ({type(p).__name__})")
    if not isinstance(task.new_kwargs, (dict, tuple, list)):
        raise bad("new_kwargs", "a dict of the new domain's keyword arguments", task.new_kwargs)
    from .training import PPOConfig

    if not isinstance(task.ppo, PPOConfig):
        raise bad("ppo", "a PPOConfig", task.ppo)
    if not isinstance(task.extra_arms, (tuple, list)):
        raise bad("extra_arms", "a sequence of arm names", task.extra_arms)
    object.__setattr__(task, "extra_arms", tuple(task.extra_arms))


document_fields(TaskConfig)


def _freeze(value: Any) -> Any:
    """Dicts as sorted ``(key, value)`` tuples and lists as tuples, all the way down; tuples
    keep their order (the committed configs' keys depend on it)."""
    if isinstance(value, dict):
        return tuple(sorted((str(k), _freeze(v)) for k, v in value.items()))
    if isinstance(value, (list, tuple)):
        return tuple(_freeze(v) for v in value)
    return value


def kw(pairs: tuple[tuple[str, Any], ...]) -> dict[str, Any]:
    """A config's ``(key, value)`` pairs as keyword arguments (lists back to tuples)."""
    return {k: (tuple(v) if isinstance(v, list) else v) for k, v in pairs}


# ---------------------------------------------------------------------------
# A job's evaluations, the one-shot inputs, learning curves (episodes: renaissance.episodes)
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
        out[f"{name}_behaviour"] = body  # what the body did in each episode (renaissance.behaviour reads it)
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
        return 1000 * seed + 1
    head, _, k = name.rpartition(" ")
    return 1000 * seed + (int(k) if head == "parent" and k.isdigit() else 100)


def eval_seed_of(seed: int) -> int:
    """First evaluation-episode seed of sweep seed ``seed``: a job's evaluation episode ``i`` resets
    with seed ``eval_seed_of(seed) + i`` on its own variant, ``+ 50 + i`` on the new domain (every
    arm's before and after retraining, and the parents' there), so rerunning an evaluation
    replays exactly the episodes a result recorded."""
    return 10_000 * (seed + 1)


def evaluated_on(task: TaskConfig, seed: int, name: str) -> tuple[dict[str, Any], int, str]:
    """Where job ``name`` of sweep seed ``seed`` is evaluated in its result, as the protocol does
    it: ``(env keyword arguments, first episode seed, result key)``. A parent: its own variant,
    ``eval_seed_of(seed) + i``, ``"eval_own"``; an arm: the new domain after retraining,
    ``eval_seed_of(seed) + 50``, ``"eval_after"``."""
    if name in parents_of(task):
        i = parents_of(task).index(name)
        return kw(task.parent_kwargs[i]), eval_seed_of(seed) + i, "eval_own"
    return kw(task.new_kwargs), eval_seed_of(seed) + 50, "eval_after"


def make_arm(task: TaskConfig, seed: int, name: str, parents: list[Artifact] | None) -> tuple[PPO, ObsStats | None]:
    """The starting point of arm ``name`` on the new domain, bound to a new-domain env.

    ``parents``: the parents' artifacts, in order (unused, and may be None, for the "new" arm).
    """
    if name not in arms_of(task):
        raise ValueError(f"unknown arm {name!r}: expected one of {arms_of(task)}")
    ppo_seed, new_kwargs, normalize = seed_of(seed, name, task.init), kw(task.new_kwargs), task.ppo.normalize_obs
    if name == "new":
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
    if name.startswith(ONE_SHOT):
        options = dict(ONE_SHOT_VARIANTS[name[len(ONE_SHOT):]], inputs=one_shot_inputs(task, loaded))
    else:
        options = dict(method=FUSION_METHOD[name])
    alignment = alignment_options(task)
    if not (FUSION_METHOD.get(name) == "ot" or name.startswith(ONE_SHOT)):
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
    finish: Callable[[list[tuple[int, float, int]], dict[str, Any]], tuple[dict[str, Any], Artifact]]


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
        first = eval_seed_of(seed)
        result = {
            "job": name, "seed": seed, "env_kwargs": env_kwargs, "steps": task.parent_steps, **record,
            **_evaluations(model, task, stats, eval_own=(env_kwargs, first + i), eval_new=(kw(task.new_kwargs), first + 50)),
            "episodes": episodes, "grid": grid, "curve": curve,
        }
        return result, Artifact.of(model, stats)

    return Start(model, task.parent_steps, ppo_seed, finish)


def start_arm(task: TaskConfig, seed: int, name: str, parents: list[Artifact] | None) -> Start:
    """Arm ``name``'s start on the new domain, evaluated there already ("before retraining");
    its finish evaluates it again after retraining."""
    new_kwargs = kw(task.new_kwargs)
    model, stats = make_arm(task, seed, name, parents)
    first = eval_seed_of(seed) + 50  # same new-domain episodes for every arm (and parents)
    before = _evaluations(model, task, stats, eval_before=(new_kwargs, first))

    def finish(episodes, record):
        stats = ObsStats.of(model.get_vec_normalize_env()) if task.ppo.normalize_obs else None
        grid, curve = curve_on_grid(episodes, task.retrain_steps, task.curve_every)
        result = {
            "job": name, "seed": seed, "steps": task.retrain_steps, **record, **before,
            **_evaluations(model, task, stats, eval_after=(new_kwargs, first)),
            "episodes": episodes, "grid": grid, "curve": curve,
        }
        return result, Artifact.of(model, stats)

    return Start(model, task.retrain_steps, seed_of(seed, name, task.init), finish)


def start_job(task: TaskConfig, seed: int, name: str, parents: list[Artifact] | None = None) -> Start:
    """``start_parent`` or ``start_arm`` by ``name``."""
    if name in parents_of(task):
        return start_parent(task, seed, name)
    return start_arm(task, seed, name, parents)


def sb3_record(steps: int, seconds: float) -> dict[str, Any]:
    """What a result records of SB3's loop (``training.learn``) having trained it."""
    return {"trainer": "sb3", "seconds": seconds, "steps_per_second": steps / seconds, "machine": cache.machine()}


def train_parent(task: TaskConfig, seed: int, name: str) -> tuple[dict[str, Any], Artifact]:
    """Train parent ``name`` on its variant in SB3's loop; evaluate it on its own variant and on the new domain."""
    s = start_parent(task, seed, name)
    episodes, seconds = learn(s.model, s.steps)
    return s.finish(episodes, sb3_record(s.steps, seconds))


def retrain_arm(task: TaskConfig, seed: int, name: str, parents: list[Artifact] | None) -> tuple[dict[str, Any], Artifact]:
    """Evaluate arm ``name``'s start on the new domain, retrain it there in SB3's loop, evaluate again."""
    s = start_arm(task, seed, name, parents)
    episodes, seconds = learn(s.model, s.steps)
    return s.finish(episodes, sb3_record(s.steps, seconds))


__all__ = [
    "ARMS", "Artifact", "ONE_SHOT", "ONE_SHOT_VARIANTS", "PARENTS", "arms_of", "one_shot_inputs", "rollout_observations", "PPOConfig", "Start", "TaskConfig", "curve_on_grid", "eval_seed_of", "evaluated_on", "original_index", "parents_of", "evaluate", "evaluate_episodes", "kw", "make_arm",
    "make_env", "make_vec_env", "normalize_obs", "play_episode", "retrain_arm", "Step", "seed_of", "start_arm", "start_job", "start_parent",
    "train_parent",
]
