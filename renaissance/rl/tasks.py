"""Tasks by name: the registry ``task_config`` and the command line read, and the scale switch.

A task is a ``TaskConfig``; ``register_task`` makes one known by its name. The paper's four RL
sections register themselves when ``renaissance.paper`` is imported (``renaissance.paper.configs``)."""
from __future__ import annotations

import dataclasses
from collections.abc import Callable

from renaissance.rl.taskconfig import TaskConfig

#: Smoke scale: the real protocol with tiny budgets (CI, a few minutes for a whole section).
SMOKE = dict(parent_steps=1024, retrain_steps=1024, eval_episodes=1, curve_every=256, seeds=(0,))
SMOKE_PPO = dict(n_steps=512)


#: Every task's config maker, by the name ``task_config`` and the command line take: the paper's
#: four RL sections (once ``renaissance.paper`` is imported), and whatever ``register_task`` adds.
TASKS: dict[str, Callable[[], TaskConfig]] = {}


def register_task(config: TaskConfig, replace: bool = False) -> None:
    """Make ``config`` known by its ``name`` to ``task_config`` (and so to ``for_scale``'s smoke
    budgets and the paper's-protocol switch). Refuses to shadow a known name unless ``replace``.
    From the command line, a config in an importable module runs with ``sweep --config module:attr``."""
    if not isinstance(config, TaskConfig):
        raise ValueError(f"register_task takes a TaskConfig, got {type(config).__name__}")
    if config.name in TASKS and not replace:
        raise ValueError(f"a task named {config.name!r} exists already (replace=True to replace it)")
    TASKS[config.name] = lambda: config


def load_config(spec: str) -> TaskConfig:
    """The ``TaskConfig`` named by ``"module:attribute"`` (an instance, or a class or function
    that makes one), for ``sweep --config``."""
    import importlib

    module_name, _, attribute = spec.partition(":")
    if not module_name or not attribute:
        raise ValueError(f"--config takes module:attribute, got {spec!r}")
    try:
        obj = getattr(importlib.import_module(module_name), attribute)
    except (ImportError, AttributeError) as e:
        raise ValueError(f"--config {spec}: {e}") from None
    config = obj() if callable(obj) and not isinstance(obj, TaskConfig) else obj
    if not isinstance(config, TaskConfig):
        raise ValueError(f"--config {spec}: expected a TaskConfig, got {type(config).__name__}")
    return config


def task_config(name: str | TaskConfig, scale: str = "full", trainer: str | None = None) -> TaskConfig:
    """The config of task ``name`` (a key of ``TASKS``, or a ``TaskConfig`` itself) at ``scale``,
    with ``trainer`` if given. The paper's own protocol is ``renaissance.paper.configs.section_config``."""
    if not isinstance(name, TaskConfig) and name not in TASKS:
        raise ValueError(f"unknown task {name!r}: expected one of {sorted(TASKS)} (or register_task your own; "
                         "the paper's sections register when renaissance.paper is imported)")
    config = for_scale(name if isinstance(name, TaskConfig) else TASKS[name](), scale)
    return dataclasses.replace(config, trainer=trainer) if trainer is not None else config


def for_scale(config: TaskConfig, scale: str) -> TaskConfig:
    """``config`` at ``"full"`` (unchanged) or ``"smoke"`` scale."""
    if scale == "full":
        return config
    if scale == "smoke":
        return dataclasses.replace(config, ppo=dataclasses.replace(config.ppo, **SMOKE_PPO), **SMOKE)
    raise ValueError(f"unknown scale {scale!r}: expected 'smoke' or 'full'")


__all__ = ["SMOKE", "SMOKE_PPO", "TASKS", "for_scale", "load_config", "register_task", "task_config"]
