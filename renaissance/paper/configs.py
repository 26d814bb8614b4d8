"""The paper's four RL sections as configs: one ``TaskConfig`` subclass each, holding the paper's
values with each deviation commented, and the paper's own protocol as reconstructed (``as_published``).

Importing this module registers the four sections with ``renaissance.rl.tasks`` (``task_config``, the
command line). Generic modules never import it (tests/test_layers.py)."""
from __future__ import annotations

import dataclasses
from collections.abc import Callable, Collection
from dataclasses import dataclass
from typing import Any

from renaissance.paper import numbers
from renaissance.rl import tasks
from renaissance.rl.docfields import document_fields
from renaissance.rl.taskconfig import FUSED, TaskConfig, arms_of, parents_of

#: The trainer of the sections that came after the population trainer's check: it ran the whole
#: Reacher section again and agreed with SB3's loop on every evaluation of every job (5 seeds a
#: side; notebooks/02_reacher.py, tests/test_trainer_agreement.py), several times faster.
#: Reacher itself keeps SB3's loop: its committed results are SB3's.
LATER_SECTIONS_TRAINER = "population"

#: The verdicts' practical margin (``TaskConfig.equivalence_margin``), declared from the paper's numbers
#: alone, before any arm's differences were read against it: two agents whose mean returns differ by
#: less than 5 % of the paper's own fused agent's return (Table V) are equivalent for a robot's
#: purposes. The pre-registration fixes it.
PRACTICAL_SHARE = 0.05


def _practical(title: str) -> float:
    return round(PRACTICAL_SHARE * abs(numbers.RETRAINED[title][FUSED][0]), 2)


#: Smoke scale: the real protocol with tiny budgets (CI, a few minutes for a whole section).
SMOKE = dict(parent_steps=1024, retrain_steps=1024, eval_episodes=1, curve_every=256, seeds=(0,))
SMOKE_PPO = dict(n_steps=512)


@dataclass(frozen=True)
class ReacherConfig(TaskConfig):
    """Reacher, targets in quadrant 1 / quadrant 2 for the parents, quadrants 1 and 2 for the new domain."""

    name: str = "reacher"
    env_id: str = "renaissance/ReacherQuadrants-v0"
    parent_kwargs: tuple = ((("quadrants", (1,)),), (("quadrants", (2,)),))
    new_kwargs: tuple = (("quadrants", (1, 2)),)
    threshold: float | None = 15.0
    """paper: "the fused agent surpasses 15 rewards per episode after 200,000 timesteps" """
    equivalence_margin: float | None = _practical("Reacher")
    """5 % of the paper's fused return (PRACTICAL_SHARE): 0.85, about 9 steps at the target an episode"""


def _coefs(**c: float) -> tuple[tuple[str, float], ...]:
    return tuple(sorted(c.items()))


@dataclass(frozen=True)
class Walker2dConfig(TaskConfig):
    """Walker2d, feet of unequal power for the parents (paper: foot 40 / left foot 10, and
    20 / 25), equal feet for the new domain (30 / 30, the simulator's default)."""

    trainer: str = LATER_SECTIONS_TRAINER
    """the population trainer (see LATER_SECTIONS_TRAINER): the same PPO as SB3's loop, checked on Reacher"""
    name: str = "walker2d"
    env_id: str = "renaissance/Walker2DPower-v0"
    parent_kwargs: tuple = ((("power_coefs", _coefs(foot_joint=40.0, foot_left_joint=10.0)),),
                            (("power_coefs", _coefs(foot_joint=20.0, foot_left_joint=25.0)),))
    new_kwargs: tuple = (("power_coefs", _coefs(foot_joint=30.0, foot_left_joint=30.0)),)
    threshold: float | None = 1000.0
    """the claim's "surpassing 1000 rewards per episode" """
    equivalence_margin: float | None = _practical("Walker2d")
    """5 % of the paper's fused return (PRACTICAL_SHARE): 76.03"""


# The paper gives HalfCheetah no numbers: parent 1 has "greater thigh and shin power, but reduced
# foot power", parent 2 "the opposite", the new domain "neutral power for all joints". Our reading,
# mirroring Walker2d's 40 and 20 around its stock 30: parent 1 scales the stock thighs and shins
# by 4/3 and the feet by 2/3, parent 2 the reverse, and "neutral" is the stock coefficients.
_CHEETAH_STOCK = {"bthigh": 120.0, "bshin": 90.0, "bfoot": 60.0, "fthigh": 140.0, "fshin": 60.0, "ffoot": 30.0}
_LEG, _FOOT = ("bthigh", "bshin", "fthigh", "fshin"), ("bfoot", "ffoot")


def _cheetah(leg: float, foot: float) -> tuple[tuple[str, float], ...]:
    return _coefs(**{j: c * (leg if j in _LEG else foot) for j, c in _CHEETAH_STOCK.items()})


@dataclass(frozen=True)
class HalfCheetahConfig(TaskConfig):
    """HalfCheetah: parent 1 strong thighs and shins with weak feet, parent 2 the reverse, the new
    domain the stock coefficients (the numbers are ours: see the comment above)."""

    trainer: str = LATER_SECTIONS_TRAINER
    """the population trainer (see LATER_SECTIONS_TRAINER): the same PPO as SB3's loop, checked on Reacher"""
    name: str = "halfcheetah"
    env_id: str = "renaissance/HalfCheetahPower-v0"
    parent_kwargs: tuple = ((("power_coefs", _cheetah(4 / 3, 2 / 3)),), (("power_coefs", _cheetah(2 / 3, 4 / 3)),))
    new_kwargs: tuple = (("power_coefs", _cheetah(1.0, 1.0)),)
    equivalence_margin: float | None = _practical("HalfCheetah")
    """5 % of the paper's fused return (PRACTICAL_SHARE): 140.51"""



for _cls in (ReacherConfig, Walker2dConfig, HalfCheetahConfig):
    document_fields(_cls)

#: A milder reading, for a sensitivity run (issue 16). The paper's Table IV puts its parent 2 (weak
#: thighs and shins) at 2013.14 +/- 8.02, 89 % of its parent 1's 2258.43 and near its stock-robot new
#: agent's 2244.47 (Table V): the paper's parent-2 robot ran nearly as well as the stock one. Under our
#: 4/3, 2/3 reading our parent 2 scores about 1006, 41 % of our parent 1. The milder reading halves
#: every change (legs x7/6 and feet x5/6 for parent 1, the reverse for parent 2). It is chosen from
#: that ratio's direction only, the midpoint between ours and the stock robot, not fitted to a number.
MILDER_HALFCHEETAH = ((("power_coefs", _cheetah(7 / 6, 5 / 6)),), (("power_coefs", _cheetah(5 / 6, 7 / 6)),))


def halfcheetah_milder() -> HalfCheetahConfig:
    """HalfCheetah with ``MILDER_HALFCHEETAH``'s parents (the new domain stays stock): a sensitivity
    run of the coefficient reading, under its own cache key beside the section's results.
    ``python -m renaissance sweep --config renaissance.rl.tasks:halfcheetah_milder [--protocol published]``."""
    return dataclasses.replace(HalfCheetahConfig(), parent_kwargs=MILDER_HALFCHEETAH)

# FetchReach regions, in the default camera's view (renaissance.envs.fetch): h to the right, v up,
# both in [-1, 1] over the stock goal cube. The paper gives no coordinates. Parent 1: "bottom left
# of the workspace", the lower-left quadrant. Parent 2: "top right", the upper-right quadrant.
# New domain: "anywhere over the workspace, excluding the corners": the whole view minus its four
# corner squares (|h| > 0.5 and |v| > 0.5), so it overlaps the parents' quadrants except at their corners.
_WHOLE = (((-1.0, 1.0), (-1.0, 1.0)),)
_CORNERS = tuple(((h0, h1), (v0, v1)) for h0, h1 in ((-1.0, -0.5), (0.5, 1.0)) for v0, v1 in ((-1.0, -0.5), (0.5, 1.0)))


@dataclass(frozen=True)
class FetchReachConfig(TaskConfig):
    """FetchReach (MuJoCo, Dict observations, sparse reward): goals bottom left / top right of the
    workspace for the parents, anywhere but the corners for the new domain (regions: see above)."""

    trainer: str = LATER_SECTIONS_TRAINER
    """the population trainer (see LATER_SECTIONS_TRAINER): the same PPO as SB3's loop, checked on Reacher"""
    name: str = "fetchreach"
    env_id: str = "renaissance/FetchReachRegions-v0"
    parent_kwargs: tuple = ((("include", (((-1.0, 0.0), (-1.0, 0.0)),)),),
                            (("include", (((0.0, 1.0), (0.0, 1.0)),)),))
    new_kwargs: tuple = (("exclude", _CORNERS), ("include", _WHOLE))
    retrain_steps: int = 200_000
    """paper: 200k steps per retraining arm on FetchReach"""
    curve_every: int = 5_000
    """the claim is at 25k steps: a 5k grid resolves it"""
    threshold: float | None = -2.5
    """the claim's "surpassing -2.5 rewards per episode" """
    equivalence_margin: float | None = 1.0
    """deviation: PRACTICAL_SHARE of the paper's -5.05 is 0.25, on the paper's dense scale. Under the
    sparse reward a return counts the steps away from the goal, so the margin is one step in 50 an
    episode (2 % of it); the as-published protocol's dense reward takes 0.25 (PUBLISHED_ANALYSIS)"""


document_fields(FetchReachConfig)


# ---------------------------------------------------------------------------
# The paper's own protocol, reconstructed (evidence in each field's docstring, TaskConfig)
# ---------------------------------------------------------------------------

#: Protocol fields as the paper's author ran them (julia-lina-tan/rl-policy-fusion,
#: rl_policy_fusion_new.ipynb, which prints the paper's Reacher numbers of Table V).
PUBLISHED_FIELDS = dict(init="shared", fusion_scope="actor weights", align_output=True, reorder="notebook",
                        original_optimizer="trained")

#: Per section, what else the published numbers point to (env keyword arguments added to every variant):
#: - HalfCheetah: the paper ran benelot's pybulletgym, whose HalfCheetah ends an episode once a thigh
#:   or shin touches the ground or the pitch passes 1 rad (its walkers' ``done = alive < 0``);
#:   pybullet-envs-gymnasium's never does. Its Table IV/V stds (8 to 1313) fit episodes of varied length.
#: - FetchReach: under the sparse reward the text states, every return is an integer, so a
#:   10-episode std is 0 or at least 0.3; the paper's -2.69 +/- 0.19 and -1.48 +/- 0.07 can only come
#:   from the dense reward (minus the distance, summed).
PUBLISHED_ENV_KWARGS: dict[str, tuple[tuple[str, Any], ...]] = {
    "halfcheetah": (("episode_end", "pybulletgym"),),
    "fetchreach": (("reward_type", "dense"),),
}

#: Analysis fields the paper's protocol changes with an env keyword: FetchReach's dense reward is on
#: the paper's scale, where the practical margin is PRACTICAL_SHARE of the paper's fused return.
PUBLISHED_ANALYSIS: dict[str, dict[str, dict[str, Any]]] = {
    "fetchreach": {"reward_type": {"equivalence_margin": _practical("FetchReach")}},
}

PROTOCOLS = ("ours", "published")


def _with_kwargs(pairs: tuple, extra: tuple) -> tuple:
    return tuple(sorted(dict(pairs, **dict(extra)).items()))


def published_differences(name: str) -> tuple[str, ...]:
    """The names of the ways the paper's protocol differs from ours on task ``name``: the fields of
    ``PUBLISHED_FIELDS``, then the section's env keywords of ``PUBLISHED_ENV_KWARGS``."""
    return tuple(PUBLISHED_FIELDS) + tuple(k for k, _ in PUBLISHED_ENV_KWARGS.get(name, ()))


def as_published(config: TaskConfig, only: Collection[str] | None = None) -> TaskConfig:
    """``config`` with the paper's own protocol: ``PUBLISHED_FIELDS``, the section's
    ``PUBLISHED_ENV_KWARGS``, and the population trainer (the same PPO; a new cache key anyway).

    ``only``: take just these differences (names from ``published_differences``) and keep ours for
    the rest, to isolate which one moves a result; each subset runs under its own cache key.

    Reacher also swaps its parents, whatever ``only`` holds: the notebook's first agent reaches into
    x < 0 (our quadrant 2), its second into x > 0 (quadrant 1), and parent 2 is the one aligned onto
    parent 1."""
    known = published_differences(config.name)
    taken = set(known) if only is None else set(only)
    if not taken or taken - set(known):
        raise ValueError(f"{config.name}: the paper's protocol differs from ours in {list(known)}; "
                         f"only (--only) takes one or more of them, got {sorted(only) if only is not None else only}")
    fields = {k: v for k, v in PUBLISHED_FIELDS.items() if k in taken}
    extra = tuple((k, v) for k, v in PUBLISHED_ENV_KWARGS.get(config.name, ()) if k in taken)
    parents = tuple(_with_kwargs(p, extra) for p in config.parent_kwargs)
    if config.name == "reacher":
        parents = parents[::-1]
    for k in taken:
        fields.update(PUBLISHED_ANALYSIS.get(config.name, {}).get(k, {}))
    return dataclasses.replace(config, **fields, trainer="population", parent_kwargs=parents,
                               new_kwargs=_with_kwargs(config.new_kwargs, extra))



#: The paper's jobs, as each of its sections names them: two parents, and five arms in the order of
#: its Table V's rows (new agent, fused agent, original agent 1, original agent 2, naive averaging).
PARENTS = parents_of(ReacherConfig())
ARMS = arms_of(ReacherConfig())

#: The RL sections as the paper titles them (its tables' columns), to the names ``section_config`` takes.
SECTION_TITLES: dict[str, str] = {"Reacher": "reacher", "Walker2d": "walker2d", "HalfCheetah": "halfcheetah",
                                  "FetchReach": "fetchreach"}

#: The section configs by name; registered with ``renaissance.rl.tasks`` below.
CONFIGS: dict[str, Callable[[], TaskConfig]] = {"reacher": ReacherConfig, "walker2d": Walker2dConfig,
                                                "halfcheetah": HalfCheetahConfig, "fetchreach": FetchReachConfig}
for _name, _make in CONFIGS.items():
    tasks.TASKS.setdefault(_name, _make)


def section_config(name: str | TaskConfig, scale: str = "full", trainer: str | None = None,
                protocol: str = "ours", only: Collection[str] | None = None) -> TaskConfig:
    """The config of task ``name`` (a section's name, a registered task, or a ``TaskConfig``) at
    ``scale`` (``tasks.task_config``), under ``protocol`` ("ours", or "published": ``as_published``,
    with ``only`` of its differences if given), with ``trainer`` if given."""
    if protocol not in PROTOCOLS:
        raise ValueError(f"unknown protocol {protocol!r}: expected one of {PROTOCOLS}")
    if only is not None and protocol != "published":
        raise ValueError(f"only (--only) picks differences of the paper's protocol: it needs protocol='published', "
                         f"got {protocol!r}")
    config = tasks.task_config(name)
    if protocol == "published":
        config = as_published(config, only)
    config = tasks.for_scale(config, scale)
    return dataclasses.replace(config, trainer=trainer) if trainer is not None else config


__all__ = ["ARMS", "CONFIGS", "PARENTS", "FetchReachConfig", "HalfCheetahConfig", "LATER_SECTIONS_TRAINER", "MILDER_HALFCHEETAH",
           "PRACTICAL_SHARE", "PROTOCOLS", "PUBLISHED_ANALYSIS", "PUBLISHED_ENV_KWARGS", "PUBLISHED_FIELDS",
           "ReacherConfig", "SECTION_TITLES", "Walker2dConfig", "as_published", "halfcheetah_milder",
           "published_differences", "section_config"]
