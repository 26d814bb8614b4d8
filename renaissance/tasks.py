"""One config per RL section of the paper, holding the paper's values; deviations are commented."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .protocol import TaskConfig
from .training import PPOConfig

#: Smoke scale: the real protocol with tiny budgets (CI, a few minutes for a whole section).
SMOKE = dict(parent_steps=2048, retrain_steps=2048, eval_episodes=2, curve_every=512, seeds=(0,))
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


#: Every RL section's config, by the name the command line takes.
TASKS: dict[str, type[TaskConfig]] = {"reacher": ReacherConfig}


def task_config(name: str, scale: str = "full", trainer: str | None = None) -> TaskConfig:
    """The config of section ``name`` (a key of ``TASKS``) at ``scale``, with ``trainer`` if given."""
    if name not in TASKS:
        raise ValueError(f"unknown task {name!r}: expected one of {sorted(TASKS)}")
    config = for_scale(TASKS[name](), scale)
    return dataclasses.replace(config, trainer=trainer) if trainer is not None else config


def for_scale(config: TaskConfig, scale: str) -> TaskConfig:
    """``config`` at ``"full"`` (unchanged) or ``"smoke"`` scale."""
    if scale == "full":
        return config
    if scale == "smoke":
        return dataclasses.replace(config, ppo=dataclasses.replace(config.ppo, **SMOKE_PPO), **SMOKE)
    raise ValueError(f"unknown scale {scale!r}: expected 'smoke' or 'full'")


__all__ = ["PPOConfig", "ReacherConfig", "TASKS", "for_scale", "task_config"]
