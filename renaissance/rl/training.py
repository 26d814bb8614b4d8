"""The project's PPO training path: SB3's PPO, bit for bit, with the overheads that change no number removed.

Inside SB3's loop most of an environment step's cost on CPU is Python and small-tensor overhead
(a batch-1 policy forward per step, a minibatch update at tiny sizes), not the simulator. Three
knobs remove part of it and leave every parameter bitwise equal to SB3's defaults at the same
seed (``tests/test_training.py`` proves it; ``python -m renaissance bench`` measures it):

- Adam with ``foreach=True``: the same per-parameter arithmetic, looped in C++ instead of Python;
- ``torch.distributions`` argument validation off: checks only, no arithmetic;
- rollouts' policy forwards under ``torch.inference_mode()`` instead of only ``no_grad``: no
  autograd bookkeeping for tensors that never need it.

``exact_speedups(model)`` applies them for the duration of a ``with`` block and restores
everything after, so a saved model is the same zip SB3 would write. None of them is a config
field, so none enters a cache key: a knob that changes no number changes no result.

What is deliberately *not* here, because it changes the maths: ``fused=True`` Adam (rounding),
more environments per rollout, other batch sizes, ``SubprocVecEnv``.
"""
from __future__ import annotations

import contextlib
import dataclasses
import functools
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import torch
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback

from renaissance.rl.docfields import check_keywords, document_fields


@dataclass(frozen=True)
class PPOConfig:
    """PPO hyperparameters. Defaults are SB3's PPO defaults: the paper gives none beyond PPO and
    2x64 MLPs, and its author's public notebook used SB3's defaults (whose MlpPolicy is 2x64 for
    actor and critic). The RL zoo's tuned PyBullet settings are for 256x256 nets with gSDE, i.e.
    another architecture than the paper's, so we do not use them."""

    learning_rate: float = 3e-4
    """Adam step size"""
    n_steps: int = 2048
    """environment steps per rollout"""
    batch_size: int = 64
    """minibatch size of each gradient step"""
    n_epochs: int = 10
    """passes over each rollout"""
    gamma: float = 0.99
    """discount"""
    gae_lambda: float = 0.95
    """GAE lambda"""
    clip_range: float = 0.2
    """PPO ratio clip"""
    ent_coef: float = 0.0
    """entropy bonus"""
    vf_coef: float = 0.5
    """value-loss weight"""
    max_grad_norm: float = 0.5
    """gradient clipping norm"""
    net_arch: tuple[int, ...] = (64, 64)
    """hidden widths of actor and critic (paper, Table I: 64, 64)"""
    normalize_obs: bool = False
    """train under VecNormalize (observations only). Off: SB3 defaults, as the author's notebook"""

    def __new__(cls, *args: Any, **kwargs: Any) -> "PPOConfig":
        check_keywords(cls, kwargs)  # a typo names its close match, not only "unexpected keyword"
        return super().__new__(cls)

    def __post_init__(self) -> None:
        def bad(name: str, expected: str) -> ValueError:
            got = getattr(self, name)
            return ValueError(f"PPOConfig.{name} must be {expected}, got {got!r} ({type(got).__name__})")

        def number(x: Any) -> bool:
            return isinstance(x, (int, float)) and not isinstance(x, bool)

        for name in ("n_steps", "batch_size", "n_epochs"):
            x = getattr(self, name)
            if not isinstance(x, int) or isinstance(x, bool) or x < 1:
                raise bad(name, "a positive int")
        if self.n_steps < 2:
            raise bad("n_steps", "at least 2 (SB3 normalises advantages over a rollout)")
        for name in ("learning_rate", "clip_range", "max_grad_norm"):
            if not number(getattr(self, name)) or not getattr(self, name) > 0:
                raise bad(name, "a positive number")
        for name in ("gamma", "gae_lambda"):
            if not number(getattr(self, name)) or not 0 <= getattr(self, name) <= 1:
                raise bad(name, "a number in [0, 1]")
        for name in ("ent_coef", "vf_coef"):
            if not number(getattr(self, name)) or getattr(self, name) < 0:
                raise bad(name, "a non-negative number")
        if (not isinstance(self.net_arch, (tuple, list)) or not self.net_arch
                or not all(isinstance(w, int) and not isinstance(w, bool) and w > 0 for w in self.net_arch)):
            raise bad("net_arch", "a sequence of positive layer widths, e.g. (64, 64) (fusion aligns hidden layers: one at least)")
        object.__setattr__(self, "net_arch", tuple(self.net_arch))
        if not isinstance(self.normalize_obs, bool):
            raise bad("normalize_obs", "True or False")

    def kwargs(self) -> dict[str, Any]:
        """Keyword arguments of ``stable_baselines3.PPO`` (everything but the policy and env)."""
        d = dataclasses.asdict(self)
        arch = list(d.pop("net_arch"))
        d.pop("normalize_obs")
        return {**d, "policy_kwargs": {"net_arch": {"pi": arch, "vf": arch}}}


document_fields(PPOConfig)


def new_ppo(config: PPOConfig, env: Any, seed: int | None, policy: str | None = None) -> PPO:
    """A freshly initialised SB3 PPO on ``env`` (CPU, silent): exactly ``PPO(policy, env, seed=seed, ...)``.

    ``policy`` defaults to ``MlpPolicy``, or ``MultiInputPolicy`` for Dict observations (FetchReach):
    the same 2x64 MLPs, reading the Dict's keys concatenated."""
    if policy is None:
        policy = "MultiInputPolicy" if isinstance(env.observation_space, spaces.Dict) else "MlpPolicy"
    return PPO(policy, env, seed=seed, device="cpu", verbose=0, **config.kwargs())


def _in_inference_mode(fn):
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        if torch.is_grad_enabled():  # called with autograd on: not a rollout forward, leave it alone
            return fn(*args, **kwargs)
        with torch.inference_mode():
            return fn(*args, **kwargs)

    return wrapper


#: ``one_thread`` blocks open in this process, and the thread count the last one restores: blocks
#: in several threads at once (a thread-pool sweep) share one setting instead of restoring each
#: other's count mid-job.
_ONE_THREAD = {"depth": 0, "restore": 1}
_ONE_THREAD_LOCK = threading.Lock()

#: SB3 seeds and draws from the process's global generators (torch, numpy, random) when it builds
#: a PPO and, in its own loop, while it trains: jobs in threads of one process take turns here, or
#: one job's seeding would land in another's initialisation.
GLOBAL_RNG_LOCK = threading.RLock()


@contextlib.contextmanager
def one_thread() -> Iterator[None]:
    """torch on one intra-op thread inside the block, the caller's count restored after it (after
    the last block, when several threads are inside at once). Every sweep job trains and
    evaluates on one thread (the executor gives the parallelism), and the thread count picks
    torch's kernels, so replays that must match a job run this way too."""
    with _ONE_THREAD_LOCK:
        if _ONE_THREAD["depth"] == 0:
            _ONE_THREAD["restore"] = torch.get_num_threads()
            torch.set_num_threads(1)
        _ONE_THREAD["depth"] += 1
    try:
        yield
    finally:
        with _ONE_THREAD_LOCK:
            _ONE_THREAD["depth"] -= 1
            if _ONE_THREAD["depth"] == 0:
                torch.set_num_threads(_ONE_THREAD["restore"])


@contextlib.contextmanager
def exact_speedups(model: PPO) -> Iterator[PPO]:
    """Within the block, ``model.learn`` runs faster and computes exactly what it would without.

    Restores the optimiser's settings, the policy's methods and torch's global validation flag
    on exit (also on error), so nothing leaks into a saved model or into other code.
    """
    policy = model.policy
    groups = policy.optimizer.param_groups
    saved_foreach = [g.get("foreach") for g in groups]
    saved_validate = torch.distributions.Distribution._validate_args
    patched = ("forward", "predict_values")
    try:
        for g in groups:
            g["foreach"] = True
        torch.distributions.Distribution.set_default_validate_args(False)
        for name in patched:
            setattr(policy, name, _in_inference_mode(getattr(type(policy), name).__get__(policy)))
        yield model
    finally:
        for g, f in zip(groups, saved_foreach):
            g["foreach"] = f
        torch.distributions.Distribution.set_default_validate_args(saved_validate)
        for name in patched:
            policy.__dict__.pop(name, None)


class EpisodeRecorder(BaseCallback):
    """Records (timestep, return, length) of every finished training episode: free learning curves."""

    def __init__(self) -> None:
        super().__init__()
        self.episodes: list[tuple[int, float, int]] = []

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            if "episode" in info:
                self.episodes.append((int(self.num_timesteps), round(float(info["episode"]["r"]), 4),
                                      int(info["episode"]["l"])))
        return True


def learn(model: PPO, steps: int, reset_num_timesteps: bool = True) -> tuple[list[tuple[int, float, int]], float]:
    """``model.learn(steps)`` on the project's training path.

    Returns every finished training episode as ``(timestep, return, length)`` and the seconds
    spent. Bitwise the same parameters as SB3's own ``learn`` from the same state.
    """
    rec = EpisodeRecorder()
    t0 = time.perf_counter()
    with exact_speedups(model):
        model.learn(steps, callback=rec, reset_num_timesteps=reset_num_timesteps)
    return rec.episodes, time.perf_counter() - t0


__all__ = ["EpisodeRecorder", "PPOConfig", "exact_speedups", "learn", "new_ppo"]

def machine() -> dict[str, Any]:
    """What made a result, as far as its float path goes: the CPU, and the versions of the libraries
    whose kernels compute it (a result replays bitwise only on a machine whose float path is the same)."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), cpu)
    except OSError:
        pass
    versions = {}
    for name in ("torch", "numpy", "stable_baselines3", "pybullet", "mujoco", "gymnasium", "POT"):
        try:
            versions[name] = version(name)
        except PackageNotFoundError:
            pass
    return {"cpu": cpu, "python": platform.python_version(), **versions}
