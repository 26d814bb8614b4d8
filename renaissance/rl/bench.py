"""``python -m renaissance bench TASK``: what PPO costs per environment step, against its ceiling.

Rows measured interleaved in one process on one core (so a change in the machine's load
touches them all alike), on the task's new-domain environment:

- ``physics``: the physics engine's own calls within the ``simulator`` row (pybullet's
  ``stepSimulation``; MuJoCo's ``mj_step`` and the step callback's ``mj_forward``), as a rate:
  the floor no Python-side work can pass;
- ``simulator``: the environment alone, random actions (``fast=True``, the default);
- ``simulator_stock``: the same with the stock per-joint calls (``fast=False``: the same numbers);
- ``simulator_in_loop``: the environment in SB3's vectorised wrapper with one batch-1 policy
  forward per step (what rollouts cannot avoid);
- ``sb3_defaults``: plain ``stable_baselines3.PPO`` with its defaults (``PPOConfig``), ``learn``;
- ``project``: the same PPO on the project's training path (``training.learn``);
- ``population_k<K>``: K agents trained in lockstep by ``renaissance.rl.population.trainer`` (the same PPO,
  not bitwise), as agent-steps per second: all K agents' steps over the population's time;
  ``population_k<K>_stock_env`` the same with the stock simulator calls, and
  ``population_k<K>_separate`` with each agent's env stepped on its own (``step_together=False``,
  the units before ``envs._lockstep``);
- ``lockstep_k<K>``: K envs alone, random actions, stepped ahead together (``step_ahead``) where
  the env offers it (the walker robots), as env-steps per second over all K.

The two PPO rows train from the same seed, one rollout at a time in turn; each keeps its own
copy of the global random streams (torch, numpy, python), swapped in around its turn, so that
interleaving changes nothing. ``max_abs_param_diff`` is the largest absolute difference
between their parameters at the end: 0.0 means the project's path computed exactly SB3's.
"""
from __future__ import annotations

import json
import os
import platform
import random
import time
from pathlib import Path
from typing import Any

import numpy as np
import stable_baselines3
import torch
from stable_baselines3.common.utils import obs_as_tensor

from renaissance.rl.episodes import make_env, make_vec_env
from renaissance.rl.population.trainer import Population
from renaissance.rl.taskconfig import TaskConfig, kw
from renaissance.rl.training import exact_speedups, new_ppo, one_thread


class _Streams:
    """A private copy of the global random streams, swapped in with ``with``."""

    def __init__(self) -> None:
        self.state = (torch.get_rng_state(), np.random.get_state(), random.getstate())

    def __enter__(self) -> None:
        self.saved = (torch.get_rng_state(), np.random.get_state(), random.getstate())
        torch.set_rng_state(self.state[0])
        np.random.set_state(self.state[1])
        random.setstate(self.state[2])

    def __exit__(self, *exc: Any) -> None:
        self.state = (torch.get_rng_state(), np.random.get_state(), random.getstate())
        torch.set_rng_state(self.saved[0])
        np.random.set_state(self.saved[1])
        random.setstate(self.saved[2])


def _ppo_arm(task: TaskConfig, seed: int, fast: bool = True):
    """A fresh PPO on the new domain from ``seed``, and its own random streams after seeding."""
    saved = _Streams()  # whatever the caller had, restored below
    env_kwargs = {**kw(task.new_kwargs), **({} if fast else {"fast": False})}
    with saved:
        model = new_ppo(task.ppo, make_vec_env(task.env_id, env_kwargs, seed, task.ppo.normalize_obs), seed)
        streams = _Streams()
    return model, streams


class _PhysicsClock:
    """Seconds spent in an env's physics calls, by wrapping them on the instance."""

    def __init__(self, env) -> None:
        self.seconds = 0.0
        u = env.unwrapped
        if hasattr(u, "scene") and hasattr(u.scene, "global_step"):  # pybullet-envs-gymnasium
            self._wrap(u.scene, "global_step")
        elif hasattr(u, "_mujoco_step"):  # gymnasium-robotics
            self._wrap(u, "_mujoco_step")
            self._wrap(u, "_step_callback")  # the blocked gripper's mj_forward
        else:
            raise ValueError(f"no known physics call to time in {type(u).__name__}")

    def _wrap(self, obj, name: str) -> None:
        inner = getattr(obj, name)

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                self.seconds += time.perf_counter() - t0

        setattr(obj, name, timed)


def run_bench(task: TaskConfig, steps: int = 16_384, seed: int = 0,
              populations: tuple[int, ...] = (1, 5, 10, 25), stock_populations: tuple[int, ...] = (5,),
              separate_populations: tuple[int, ...] = (25,)) -> dict[str, Any]:
    """Steps per second of the rows (module docstring) over ``steps`` steps each (per agent).
    ``stock_populations``: population rows whose agents' envs run the stock calls (``fast=False``),
    the sweeps' units before the faster envs, for a before-and-after ratio in one run;
    ``separate_populations``: rows whose agents' envs step one by one, not together."""
    n = task.ppo.n_steps
    if steps < n or steps % n:
        raise ValueError(f"--steps must be a positive multiple of the rollout length n_steps={n}, got {steps}")
    with one_thread():  # one core, as a sweep's job runs; the caller's thread count comes back after
        return _run_bench(task, steps, seed, populations, stock_populations, separate_populations)


class _Lockstep:
    """K envs of the new domain stepped with random actions, ahead together where they can be."""

    def __init__(self, task: TaskConfig, K: int, seed: int) -> None:
        self.envs = [make_env(task.env_id, kw(task.new_kwargs)) for _ in range(K)]
        for k, e in enumerate(self.envs):
            e.reset(seed=seed + k)
            e.action_space.seed(seed + k)
        self.ahead = getattr(type(self.envs[0].unwrapped), "step_ahead", None)

    def run(self, n: int) -> float:
        t0 = time.perf_counter()
        for _ in range(n):
            actions = [e.action_space.sample() for e in self.envs]
            if self.ahead is not None:
                self.ahead([e.unwrapped for e in self.envs], actions)
            for e, a in zip(self.envs, actions):
                *_, terminated, truncated, _ = e.step(a)
                if terminated or truncated:
                    e.reset()
        return time.perf_counter() - t0


def _run_bench(task: TaskConfig, steps: int, seed: int, populations: tuple[int, ...],
               stock_populations: tuple[int, ...], separate_populations: tuple[int, ...]) -> dict[str, Any]:
    n = task.ppo.n_steps
    load_before = os.getloadavg()[0]
    env_kwargs = kw(task.new_kwargs)

    sim = make_env(task.env_id, env_kwargs)
    sim.reset(seed=seed)
    sim.action_space.seed(seed)
    physics = _PhysicsClock(sim)
    stock = make_env(task.env_id, {**env_kwargs, "fast": False})
    stock.reset(seed=seed)
    stock.action_space.seed(seed)
    loop_model = new_ppo(task.ppo, make_vec_env(task.env_id, env_kwargs, seed, task.ppo.normalize_obs), seed)
    loop_env = loop_model.get_env()
    loop_obs = loop_env.reset()
    sb3, sb3_streams = _ppo_arm(task, seed)
    ours, our_streams = _ppo_arm(task, seed)
    pops = {}
    kinds = ([(K, True, True, "") for K in populations] + [(K, False, True, "_stock_env") for K in stock_populations]
             + [(K, True, False, "_separate") for K in separate_populations])
    for K, fast, together, suffix in kinds:
        if K < 1:
            raise ValueError(f"--population sizes must be at least 1, got {K}")
        with _Streams():  # the population draws from its own generators; keep the globals untouched
            agents = [_ppo_arm(task, seed + k, fast)[0] for k in range(K)]
        pops[f"population_k{K}{suffix}"] = Population(agents, seeds=[seed + k for k in range(K)], step_together=together)
    locksteps = {f"lockstep_k{K}": _Lockstep(task, K, seed) for K in populations if K > 1}

    seconds = dict.fromkeys(("simulator", "simulator_stock", "simulator_in_loop", "sb3_defaults", "project", *pops,
                             *locksteps), 0.0)
    for r in range(steps // n):
        for name, env in (("simulator", sim), ("simulator_stock", stock)):
            t0 = time.perf_counter()
            for _ in range(n):
                *_, terminated, truncated, _ = env.step(env.action_space.sample())
                if terminated or truncated:
                    env.reset()
            seconds[name] += time.perf_counter() - t0

        t0 = time.perf_counter()
        for _ in range(n):
            with torch.no_grad():
                actions, _, _ = loop_model.policy(obs_as_tensor(loop_obs, "cpu"))
            actions = np.clip(actions.numpy(), loop_env.action_space.low, loop_env.action_space.high)
            loop_obs, *_ = loop_env.step(actions)
        seconds["simulator_in_loop"] += time.perf_counter() - t0

        with sb3_streams:
            t0 = time.perf_counter()
            sb3.learn(n, reset_num_timesteps=False)
            seconds["sb3_defaults"] += time.perf_counter() - t0
        with our_streams, exact_speedups(ours):
            t0 = time.perf_counter()
            ours.learn(n, reset_num_timesteps=False)
            seconds["project"] += time.perf_counter() - t0
        for name, pop in pops.items():
            seconds[name] += pop.learn(n, reset_num_timesteps=(r == 0))[1]
        for name, lockstep in locksteps.items():
            seconds[name] += lockstep.run(n)

    profiles = {}
    for name, pop in pops.items():  # where one population step's time goes
        total = seconds[name]
        parts = {k: v for k, v in pop.seconds.items()}
        profiles[name] = {**{k: v / total for k, v in parts.items()}, "other": 1 - sum(parts.values()) / total}
    diff = max((a - b).abs().max().item() for a, b in zip(sb3.policy.state_dict().values(),
                                                           ours.policy.state_dict().values()))
    rate = {k: steps / s for k, s in seconds.items()}
    for name, pop in pops.items():
        rate[name] *= pop.K  # agent-steps per second: all K agents' steps
    for name, lockstep in locksteps.items():
        rate[name] *= len(lockstep.envs)
    return {
        "task": task.name, "env_id": task.env_id, "env_kwargs": env_kwargs, "steps": steps,
        "physics_steps_per_second": steps / physics.seconds,
        "physics_share_of_simulator": physics.seconds / seconds["simulator"],
        "simulator_steps_per_second": rate["simulator"],
        "simulator_stock_steps_per_second": rate["simulator_stock"],
        "simulator_in_loop_steps_per_second": rate["simulator_in_loop"],
        "ppo_steps_per_second": {"sb3_defaults": rate["sb3_defaults"], "project": rate["project"],
                                 **{name: rate[name] for name in pops}},
        "lockstep_steps_per_second": {name: rate[name] for name in locksteps},
        "steps_ahead_together": getattr(type(sim.unwrapped), "step_ahead", None) is not None,
        "max_abs_param_diff": diff,
        "population_profile": profiles,
        "machine": {"python": platform.python_version(), "torch": torch.__version__,
                    "stable_baselines3": stable_baselines3.__version__, "cpus": os.cpu_count(),
                    "load_average_before": load_before, "load_average_after": os.getloadavg()[0]},
    }


def format_bench(report: dict[str, Any]) -> str:
    """The report as a small table: steps/s, and each row against SB3's defaults and the simulator."""
    sim = report["simulator_steps_per_second"]
    sb3 = report["ppo_steps_per_second"]["sb3_defaults"]
    rows = [("physics alone (in the simulator)", report["physics_steps_per_second"]),
            ("simulator (random actions)", sim),
            ("simulator, stock calls", report["simulator_stock_steps_per_second"]),
            ("simulator + policy forward", report["simulator_in_loop_steps_per_second"])]
    rows += [(f"envs alone: {k}", v) for k, v in report.get("lockstep_steps_per_second", {}).items()]
    rows += [(f"PPO: {k}", v) for k, v in report["ppo_steps_per_second"].items()]
    in_loop = report["simulator_in_loop_steps_per_second"]
    lines = [f"{report['task']} ({report['env_id']}), {report['steps']:,} steps a row, one core",
             f"{'row':32s} {'steps/s':>9s} {'x sb3':>7s} {'x simulator':>12s} {'x sim in loop':>14s}"]
    lines += [f"{name:32s} {v:9.0f} {v / sb3:7.2f} {v / sim:12.2f} {v / in_loop:14.2f}" for name, v in rows]
    for name, parts in report.get("population_profile", {}).items():
        lines.append(f"{name}: " + ", ".join(f"{k} {v:.0%}" for k, v in parts.items()) + " of its time")
    m = report["machine"]
    lines.append(f"physics is {report['physics_share_of_simulator']:.0%} of a simulator step; "
                 f"max |param(sb3_defaults) - param(project)| = {report['max_abs_param_diff']:.3g}")
    lines.append(f"load average {m['load_average_before']:.2f} before, {m['load_average_after']:.2f} after "
                 f"({m['cpus']} cpus): a busy machine slows every row")
    return "\n".join(lines)


def write_report(report: dict[str, Any], path: str | Path) -> None:
    Path(path).write_text(json.dumps(report, indent=1, sort_keys=True) + "\n")


__all__ = ["format_bench", "run_bench", "write_report"]
