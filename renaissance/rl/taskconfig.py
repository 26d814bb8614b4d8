"""A task, as one frozen config: ``TaskConfig`` (every field documented, checked when made), its
jobs' names (``parents_of``, ``arms_of``) and the protocol's named choices. The cache key of a
task's jobs is ``TaskConfig.key``: every field that trains and nothing else."""
from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from renaissance.rl.docfields import check_keywords, document_fields
from renaissance.rl.seeds import MAX_PARENTS
from renaissance.rl.training import PPOConfig

#: The arms every task has, by name. A job's name is a string because it names the results'
#: folders and JSON keys (the boundary); code names these three by these constants, and the
#: parents' and originals' names by ``parent_job`` and ``original_job``.
NEW = "new"
"""the new agent, trained from scratch on the new domain"""
FUSED = "fused"
"""the Renaissance agent: the parents fused by optimal transport, then retrained"""
NAIVE = "naive averaging"
"""the parents' weights averaged without alignment, then retrained"""
FUSION_METHOD = {FUSED: "ot", NAIVE: "average"}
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
    return tuple(parent_job(k) for k in range(len(task.parent_kwargs)))


def parent_job(k: int) -> str:
    """Parent ``k``'s job name (``k`` from 0): ``"parent k+1"``."""
    return f"parent {k + 1}"


def original_job(k: int) -> str:
    """The arm that retrains parent ``k`` (from 0): ``"original k+1"``."""
    return f"original {k + 1}"


def arms_of(task: "TaskConfig") -> tuple[str, ...]:
    """The arms in the paper's order (new, fused, an "original k" per parent, naive averaging),
    then the task's extra arms. With two parents: new, fused, original 1, original 2, naive averaging."""
    originals = tuple(original_job(k) for k in range(len(task.parent_kwargs)))
    return (NEW, FUSED, *originals, NAIVE) + tuple(task.extra_arms)


def parent_index(name: str) -> int | None:
    """Which parent ``"parent k"`` is (``k - 1``); None for any other job. Job names are strings
    because they name the results' folders and keys; they are built (``parents_of``, ``arms_of``)
    and read back (``parent_index``, ``original_index``, ``is_one_shot``) here and nowhere else."""
    head, _, k = name.rpartition(" ")
    return int(k) - 1 if head == "parent" and k.isdigit() and int(k) >= 1 else None


def is_one_shot(name: str) -> bool:
    """Is job ``name`` a one-shot arm (``"one-shot: <variant>"``, an ``extra_arms`` entry)?"""
    return name.startswith(ONE_SHOT)


def original_index(name: str) -> int | None:
    """Which parent arm ``"original k"`` retrains (``k - 1``); None for any other arm."""
    head, _, k = name.rpartition(" ")
    return int(k) - 1 if head == "original" and k.isdigit() and int(k) >= 1 else None


def config_key(fields: Mapping[str, Any]) -> str:
    """A short stable hash of a config's training fields (a JSON-able dict, ``dataclasses.asdict``'s):
    the first 12 hex digits of the SHA-256 of its sorted JSON. A value JSON cannot write is an error,
    never a silent ``str()`` (which would tie the key to a repr)."""
    blob = json.dumps(fields, sort_keys=True).encode()
    return hashlib.sha256(blob).hexdigest()[:12]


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
    """"sb3": SB3's loop, one agent per process (bitwise SB3); "population": ``renaissance.rl.population.trainer``,
    a seed's parents and a seed's arms each trained in lockstep (the same PPO, not bitwise)"""
    extra_arms: tuple[str, ...] = ()
    """arms beyond the paper's five, run beside them from the same parents: ``"one-shot: <variant>"``
    starts from a ``ONE_SHOT_VARIANTS`` fusion (beyond the paper; see renaissance.paper.oneshot)"""

    # How the paper's author ran it (julia-lina-tan/rl-policy-fusion, rl_policy_fusion_new.ipynb,
    # whose printed numbers are the paper's Reacher column of Table V). The defaults are ours and
    # stay out of the cache key; ``renaissance.paper.configs.as_published`` sets every field to the notebook's value.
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

    def __new__(cls, *args: Any, **kwargs: Any) -> "TaskConfig":
        check_keywords(cls, kwargs)  # a typo names its close match, not only "unexpected keyword"
        return super().__new__(cls)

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
            if not is_one_shot(arm) or arm[len(ONE_SHOT):] not in ONE_SHOT_VARIANTS:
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
        return config_key(d)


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
    from renaissance.rl.training import PPOConfig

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


__all__ = [
    "FUSED", "NAIVE", "NEW", "original_job", "parent_job", "FUSION_METHOD", "INPUT_EPISODES", "INPUT_SEED", "ONE_SHOT", "ONE_SHOT_VARIANTS", "PROTOCOL_CHOICES",
    "PROTOCOL_DEFAULTS", "TRAINERS", "TaskConfig", "arms_of", "is_one_shot", "kw", "original_index", "parent_index",
    "parents_of"
]
