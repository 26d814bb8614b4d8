"""The population trainer: K independent SB3 PPO agents trained in lockstep in one process.

Inside SB3's one-agent loop most of a CPU step is per-operation overhead (a batch-1 forward, a
64-sample minibatch update), not arithmetic. Agents that share hyperparameters can share that
overhead: here the K agents' parameters are stacked ``(K, ...)``, each rollout step is one
batched forward for the K observations, and each minibatch step is one batched loss, one
backward and one Adam step for all K. Everything that makes an agent an independent PPO run
stays per agent:

- its own env (its own ``DummyVecEnv`` of one ``Monitor``-wrapped env, its own
  ``VecNormalize`` where used, seeded as SB3 seeds it), episodes and rollout;
- its own random streams: action noise from a ``torch.Generator`` and minibatch orders from a
  ``numpy`` generator, both seeded from the agent's seed, so an agent does not depend on which
  or how many agents it trains beside;
- its own GAE (one SB3 ``RolloutBuffer`` with ``n_envs=K``: the K columns never mix; SB3's
  bootstrap of truncated episodes with the value of the terminal observation);
- its own advantage normalisation, losses and gradient-norm clipping per minibatch.

Adam is elementwise, so one Adam over the stacked parameters is K Adams. The maths is SB3's
``PPO.train()`` (``tests/test_population.py`` checks losses, clipped gradients and parameters
after Adam against SB3 per agent, to float rounding); it is not bitwise SB3's end to end,
because batched kernels round differently and the noise does not come from SB3's global
streams. The agents are ordinary SB3 ``PPO`` objects before and after: ``Population(models)``
takes them (fresh, or loaded from zips) and ``learn`` writes back parameters, Adam state,
``num_timesteps`` and the last observations, so each saves as a normal zip that ``PPO.load``
reads and ``.learn()`` continues.

The pieces: ``population_policy.StackedPolicy`` (the stacked parameters, batched maths and the
one Adam), ``population_sb3`` (which models can train together, their envs and rollouts as SB3
keeps them) and, here, the loop: rollouts, updates, checkpoints.

Supported: ``MlpPolicy`` PPO with Box observations, or ``MultiInputPolicy`` over Dicts of flat
Boxes (the keys concatenated as SB3 does), Box actions, no gSDE, no ``target_kl``, no
``clip_range_vf``, one env per agent, identical hyperparameters and architectures.
"""
from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator, Sequence

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer

from renaissance.rl.population import rollout, update
from renaissance.rl.population.policy import StackedPolicy
from renaissance.rl.population.rollout import Episodes
from renaissance.rl.population.sb3 import Rollout, check_models, flat_space, reset_models


@contextlib.contextmanager
def _flush_denormal() -> Iterator[None]:
    # Adam's second moments decay into subnormal floats, which x86 handles ~100x slower; flushing
    # them to zero changes nothing above 1e-38 (float32's smallest normal number).
    before = torch.set_flush_denormal(True)
    try:
        yield
    finally:
        if before:  # True when the CPU supports it; then restore the default (off)
            torch.set_flush_denormal(False)


class Population:
    """K PPO agents (each bound to its own one-env VecEnv) trained in lockstep; see the module docstring.

    ``seeds``: each agent's seed for its action noise and minibatch orders (default: the
    ``seed`` each model was created or seeded with, else its index). ``step_together``: envs
    whose class offers ``step_ahead`` (the walker robots) are stepped ahead together each step,
    their arithmetic as ``(K, ...)`` arrays, bitwise their own steps (``envs._lockstep``).
    """

    def __init__(self, models: Sequence[PPO], seeds: Sequence[int] | None = None, step_together: bool = True):
        models = list(models)
        check_models(models)
        self.models = models
        self.K = len(models)
        ref = models[0]
        self.flat_space = flat_space(ref)
        seeds = list(seeds) if seeds is not None else [m.seed if m.seed is not None else k for k, m in enumerate(models)]
        if len(seeds) != self.K:
            raise ValueError(f"got {len(seeds)} seeds for {self.K} agents")
        self.noise = [torch.Generator().manual_seed(int(s)) for s in seeds]
        self.order = [np.random.default_rng([int(s), 7]) for s in seeds]
        self.policy = StackedPolicy(models)
        self.last_grad_norms: torch.Tensor | None = None  # (K,) before clipping, of the last minibatch
        self.step_together = step_together
        self.seconds = {"env": 0.0, "forward": 0.0, "update": 0.0}
        """wall-clock seconds spent stepping the envs, in the rollout forwards and in the updates (the bench's profile)"""

    # the stacked policy's parts, as the checkpoints and tests reach them
    params = property(lambda self: self.policy.params)
    optimizer = property(lambda self: self.policy.optimizer)
    names = property(lambda self: self.policy.names)

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Action means ``(K, N, act)`` and values ``(K, N)`` of observations ``(K, N, obs)``."""
        return self.policy.forward(obs)

    def values(self, obs: torch.Tensor) -> torch.Tensor:
        return self.policy.values(obs)

    def _reset(self) -> None:
        reset_models(self.models)

    # a rollout (population_rollout) and an update (population_update): SB3's maths, K agents at once
    collect = rollout.collect
    minibatch_loss = update.minibatch_loss
    clip_gradients = update.clip_gradients
    train_on = update.train_on

    # ------------------------------------------------------------------
    # the loop, and the way back to SB3
    # ------------------------------------------------------------------

    def learn(self, total_timesteps: int, reset_num_timesteps: bool = True,
              progress: Callable[[int], None] | None = None, checkpoint=None) -> tuple[list[Episodes], float]:
        """Train every agent for ``total_timesteps`` more steps, as ``model.learn(total_timesteps,
        reset_num_timesteps=...)`` would; ``reset_num_timesteps=False`` continues the last call.

        Returns each agent's finished training episodes ``(timestep, return, length)`` and the
        wall-clock seconds of the whole population. ``progress(steps_done)`` after each rollout.
        ``checkpoint`` (a ``renaissance.sweeps.checkpoints.Checkpoint``): save the whole state every few
        rollouts, and resume from it where it exists (bitwise as if never interrupted).
        """
        ref = self.models[0]
        before = 0.0
        if checkpoint is not None:
            checkpoint.attach(self)
        if checkpoint is not None and checkpoint.exists():
            target, episodes, before = checkpoint.restore(self, checkpoint.load())
        else:
            if reset_num_timesteps or ref._last_obs is None:
                for m in self.models:
                    m.num_timesteps, m._episode_num, m._n_updates = 0, 0, 0
                self._reset()
            target = ref.num_timesteps + total_timesteps
            episodes: list[Episodes] = [[] for _ in range(self.K)]
        buffer = RolloutBuffer(ref.n_steps, self.flat_space, ref.action_space, device="cpu",
                               gamma=ref.gamma, gae_lambda=ref.gae_lambda, n_envs=self.K)
        t0 = time.perf_counter()
        with _flush_denormal():
            while ref.num_timesteps < target:
                self.collect(buffer, episodes)
                for m in self.models:
                    m._update_current_progress_remaining(m.num_timesteps, target)
                t_update = time.perf_counter()
                self.train_on(Rollout.of(buffer))
                self.seconds["update"] += time.perf_counter() - t_update
                if progress is not None:
                    progress(ref.num_timesteps)
                if checkpoint is not None and checkpoint.due() and ref.num_timesteps < target:
                    checkpoint.save(self, target, episodes, before + time.perf_counter() - t0)
        seconds = before + time.perf_counter() - t0
        self.export()
        return episodes, seconds

    def export(self) -> None:
        """Write each agent's parameters and Adam state back into its SB3 model."""
        self.policy.write_back(self.models)


def train_population(models: Sequence[PPO], total_timesteps: int, seeds: Sequence[int] | None = None) -> tuple[list[Episodes], float]:
    """Train ``models`` in lockstep for ``total_timesteps`` each; they come back trained, as SB3 models."""
    return Population(models, seeds).learn(total_timesteps)


__all__ = ["Population", "train_population"]
