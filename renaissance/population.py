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

Supported: ``MlpPolicy`` PPO with Box observations, or ``MultiInputPolicy`` over Dicts of flat
Boxes (the keys concatenated as SB3 does), Box actions, no gSDE, no ``target_kl``, no
``clip_range_vf``, one env per agent, identical hyperparameters and architectures.
"""
from __future__ import annotations

import contextlib
import math
from collections import deque
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np
import torch
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.policies import ActorCriticPolicy, MultiInputActorCriticPolicy
from stable_baselines3.common.torch_layers import CombinedExtractor, FlattenExtractor
from stable_baselines3.common.vec_env import DummyVecEnv
from torch import nn

from .policies import obs_layout

#: hyperparameters every agent of a population must share
SHARED = ("n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "ent_coef", "vf_coef", "max_grad_norm",
          "normalize_advantage")
LOG_SQRT_2PI = math.log(math.sqrt(2 * math.pi))

Episodes = list[tuple[int, float, int]]


@dataclass
class Rollout:
    """One rollout of every agent, agent-major: ``observations (K, n, obs)``, ``actions (K, n, act)``,
    ``old_values``, ``old_log_prob``, ``advantages``, ``returns`` ``(K, n)`` (float32 tensors)."""

    observations: torch.Tensor
    actions: torch.Tensor
    old_values: torch.Tensor
    old_log_prob: torch.Tensor
    advantages: torch.Tensor
    returns: torch.Tensor

    @classmethod
    def of(cls, buffer: RolloutBuffer) -> "Rollout":
        """From an SB3 buffer with ``n_envs=K`` after ``compute_returns_and_advantage``."""
        t = lambda a: torch.as_tensor(np.ascontiguousarray(np.swapaxes(a, 0, 1)), dtype=torch.float32)  # noqa: E731
        return cls(t(buffer.observations), t(buffer.actions), t(buffer.values), t(buffer.log_probs),
                   t(buffer.advantages), t(buffer.returns))


def _check(models: Sequence[PPO]) -> None:
    if len(models) < 1:
        raise ValueError("a population needs at least one agent")
    ref = models[0]
    for k, m in enumerate(models):
        name = f"agent {k}"
        if not isinstance(m, PPO):
            raise ValueError(f"{name}: expected a stable-baselines3 PPO, got {type(m).__name__}")
        extractor = m.policy.features_extractor
        flat = isinstance(extractor, FlattenExtractor) or (
            isinstance(extractor, CombinedExtractor) and all(isinstance(e, nn.Flatten) for e in extractor.extractors.values()))
        if type(m.policy) not in (ActorCriticPolicy, MultiInputActorCriticPolicy) or not flat:
            raise ValueError(f"{name}: only MlpPolicy, or MultiInputPolicy over flat Box keys, is supported, "
                             f"got {type(m.policy).__name__} with {type(extractor).__name__}")
        if not isinstance(m.action_space, spaces.Box):
            raise ValueError(f"{name}: only Box actions are supported")
        if m.get_env() is None or m.get_env().num_envs != 1:
            raise ValueError(f"{name}: needs its own env with exactly one environment (model.set_env)")
        if m.use_sde or m.target_kl is not None or m.clip_range_vf is not None or m.policy.squash_output:
            raise ValueError(f"{name}: gSDE, target_kl, clip_range_vf and squashed actions are not supported")
        if m.policy.optimizer_class is not torch.optim.Adam:
            raise ValueError(f"{name}: only Adam is supported, got {m.policy.optimizer_class.__name__}")
        for attr in SHARED:
            if getattr(m, attr) != getattr(ref, attr):
                raise ValueError(f"{name} has {attr}={getattr(m, attr)} but agent 0 has {getattr(ref, attr)}: "
                                 f"a population shares its hyperparameters")
        if m.policy.optimizer_kwargs != ref.policy.optimizer_kwargs:
            raise ValueError(f"{name}: Adam settings {m.policy.optimizer_kwargs} differ from agent 0's")
        if (obs_layout(m.observation_space) != obs_layout(ref.observation_space)
                or m.observation_space.shape != ref.observation_space.shape or m.action_space.shape != ref.action_space.shape):
            raise ValueError(f"{name}: observation/action shapes differ from agent 0's")
        if m.policy.net_arch != ref.policy.net_arch or m.policy.activation_fn is not ref.policy.activation_fn:
            raise ValueError(f"{name}: architecture {m.policy.net_arch} differs from agent 0's {ref.policy.net_arch}")
        for s in (m.lr_schedule, m.clip_range):
            if s(1.0) != s(0.0) or s(1.0) != (ref.lr_schedule if s is m.lr_schedule else ref.clip_range)(1.0):
                raise ValueError(f"{name}: learning rate and clip range must be constant and shared")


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
        _check(models)
        self.models = models
        self.K = len(models)
        ref = models[0]
        self.act = ref.policy.activation_fn()
        # Dict observations (MultiInputPolicy): the keys concatenated as SB3's CombinedExtractor does
        self.layout = obs_layout(ref.observation_space)
        n_obs = sum(n for _, n in self.layout) if self.layout else int(np.prod(ref.observation_space.shape))
        self.flat_space = spaces.Box(-np.inf, np.inf, (n_obs,), np.float32)
        seeds = list(seeds) if seeds is not None else [m.seed if m.seed is not None else k for k, m in enumerate(models)]
        if len(seeds) != self.K:
            raise ValueError(f"got {len(seeds)} seeds for {self.K} agents")
        self.noise = [torch.Generator().manual_seed(int(s)) for s in seeds]
        self.order = [np.random.default_rng([int(s), 7]) for s in seeds]
        # stacked parameters, named as in SB3's policy; the optimiser sees them in SB3's order
        states = [m.policy.state_dict() for m in models]
        self.names = [n for n, _ in ref.policy.named_parameters()]
        self.params = {n: nn.Parameter(torch.stack([s[n].detach().float() for s in states])) for n in self.names}
        self.pi = self._linears(ref.policy.mlp_extractor.policy_net, "mlp_extractor.policy_net")
        self.vf = self._linears(ref.policy.mlp_extractor.value_net, "mlp_extractor.value_net")
        self.optimizer = torch.optim.Adam([self.params[n] for n in self.names], lr=ref.lr_schedule(1.0),
                                          **{**ref.policy.optimizer_kwargs, "foreach": True})
        self._import_adam_state()
        self.last_grad_norms: torch.Tensor | None = None  # (K,) before clipping, of the last minibatch
        self.step_together = step_together
        self.seconds = {"env": 0.0, "forward": 0.0, "update": 0.0}
        """wall-clock seconds spent stepping the envs, in the rollout forwards and in the updates (the bench's profile)"""

    @staticmethod
    def _linears(seq: nn.Sequential, prefix: str) -> list[str]:
        for m in seq:
            if not isinstance(m, (nn.Linear, nn.Tanh, nn.ReLU, nn.ELU, nn.LeakyReLU, nn.SiLU, nn.GELU, nn.Sigmoid)):
                raise ValueError(f"{prefix}: unsupported module {type(m).__name__}")
        return [f"{prefix}.{i}" for i, m in enumerate(seq) if isinstance(m, nn.Linear)]

    def _import_adam_state(self) -> None:
        """Stack the agents' Adam moments (all fresh, or all at the same step)."""
        opts = [m.policy.optimizer for m in self.models]
        params = [dict(zip(self.names, m.policy.parameters())) for m in self.models]
        has = [bool(o.state) for o in opts]
        if not any(has):
            return
        if not all(has):
            raise ValueError("either every agent or none has Adam state (fresh_optimizer resets one)")
        steps = {float(o.state[p[self.names[0]]]["step"]) for o, p in zip(opts, params)}
        if len(steps) != 1:
            raise ValueError(f"the agents' Adam states are at different steps {sorted(steps)}")
        step = next(iter(steps))
        for n in self.names:
            self.optimizer.state[self.params[n]] = {
                "step": torch.tensor(step),
                "exp_avg": torch.stack([o.state[p[n]]["exp_avg"] for o, p in zip(opts, params)]).clone(),
                "exp_avg_sq": torch.stack([o.state[p[n]]["exp_avg_sq"] for o, p in zip(opts, params)]).clone(),
            }

    # ------------------------------------------------------------------
    # the batched policy
    # ------------------------------------------------------------------

    def _mlp(self, x: torch.Tensor, names: list[str]) -> torch.Tensor:
        for n in names:
            x = self.act(torch.baddbmm(self.params[f"{n}.bias"].unsqueeze(1), x, self.params[f"{n}.weight"].transpose(1, 2)))
        return x

    def _linear(self, x: torch.Tensor, n: str) -> torch.Tensor:
        return torch.baddbmm(self.params[f"{n}.bias"].unsqueeze(1), x, self.params[f"{n}.weight"].transpose(1, 2))

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Action means ``(K, N, act)`` and values ``(K, N)`` of observations ``(K, N, obs)``."""
        mean = self._linear(self._mlp(obs, self.pi), "action_net")
        values = self._linear(self._mlp(obs, self.vf), "value_net").squeeze(-1)
        return mean, values

    def values(self, obs: torch.Tensor) -> torch.Tensor:
        return self._linear(self._mlp(obs, self.vf), "value_net").squeeze(-1)

    def log_prob(self, actions: torch.Tensor, mean: torch.Tensor) -> torch.Tensor:
        """Diagonal Gaussian log density, summed over action dims: ``(K, N)`` (SB3's formula)."""
        std = self.params["log_std"].exp().unsqueeze(1).expand_as(mean)
        return (-((actions - mean) ** 2) / (2 * std ** 2) - std.log() - LOG_SQRT_2PI).sum(-1)

    def entropy(self, n: int) -> torch.Tensor:
        std = self.params["log_std"].exp().unsqueeze(1).expand(self.K, n, -1)
        return (0.5 + 0.5 * math.log(2 * math.pi) + torch.log(std)).sum(-1)

    # ------------------------------------------------------------------
    # rollouts
    # ------------------------------------------------------------------

    def _reset(self) -> None:
        """As SB3's ``_setup_learn`` with ``reset_num_timesteps``: reset each env, fresh episode logs."""
        for m in self.models:
            m.ep_info_buffer = deque(maxlen=m._stats_window_size)
            m.ep_success_buffer = deque(maxlen=m._stats_window_size)
            m._last_obs = m.get_env().reset()
            m._last_episode_starts = np.ones((1,), dtype=bool)

    def _ahead_groups(self, envs: list) -> list[tuple[Callable, list[int]]]:
        """The agents whose envs can be stepped ahead together: ``(step_ahead, agent indices)``
        per env class family (plain one-env ``DummyVecEnv`` only: VecNormalize steps its own way)."""
        if not self.step_together:
            return []
        groups: dict[Callable, list[int]] = {}
        for k, venv in enumerate(envs):
            hook = getattr(type(venv.envs[0].unwrapped), "step_ahead", None) if type(venv) is DummyVecEnv else None
            if hook is not None:
                groups.setdefault(hook, []).append(k)
        return list(groups.items())

    @staticmethod
    def _step(venv, action: np.ndarray) -> tuple[np.ndarray, float, bool, dict]:
        """One step of a one-env VecEnv by ``action`` ``(act_dim,)``: ``(obs, reward, done, info)``
        as SB3's VecEnv gives them."""
        if type(venv) is not DummyVecEnv:  # VecNormalize and others: their own step
            o, r, d, infos = venv.step(action[None])
            return ({k: v[0] for k, v in o.items()} if isinstance(o, dict) else o[0]), r[0], d[0], infos[0]
        # DummyVecEnv.step_wait for one env, without its deep copy of the info dicts
        env = venv.envs[0]
        obs, reward, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        info["TimeLimit.truncated"] = truncated and not terminated
        if done:
            info["terminal_observation"] = obs
            obs, venv.reset_infos[0] = env.reset()
        return obs, reward, done, info

    def _flat(self, obs) -> np.ndarray:
        """One observation (a Box's array, or a Dict's arrays) as the flat ``(obs_dim,)`` float32 vector."""
        if self.layout is None:
            return np.asarray(obs, dtype=np.float32).reshape(-1)
        return np.concatenate([np.asarray(obs[k], dtype=np.float32).reshape(-1) for k, _ in self.layout])

    @staticmethod
    def _batched(obs):
        """One observation in a one-env VecEnv's layout (``model._last_obs``)."""
        return {k: np.asarray(v)[None] for k, v in obs.items()} if isinstance(obs, dict) else np.asarray(obs)[None]

    def collect(self, buffer: RolloutBuffer, episodes: list[Episodes]) -> None:
        """One rollout of ``n_steps`` per agent into ``buffer`` (``n_envs=K``), with GAE."""
        envs = [m.get_env() for m in self.models]
        ref = self.models[0]
        low, high = ref.action_space.low, ref.action_space.high
        act_dim = ref.action_space.shape[0]
        buffer.reset()
        unbatch = lambda o: {k: v[0] for k, v in o.items()} if isinstance(o, dict) else o[0]  # noqa: E731
        raw = [unbatch(m._last_obs) for m in self.models]
        obs = np.stack([self._flat(o) for o in raw])
        starts = np.concatenate([m._last_episode_starts for m in self.models])
        dones = np.zeros(self.K, dtype=bool)
        ahead = self._ahead_groups(envs)
        clock = time.perf_counter
        for _ in range(ref.n_steps):
            t0 = clock()
            with torch.inference_mode():
                mean, values = self.forward(torch.as_tensor(obs).unsqueeze(1))
                mean, values = mean.squeeze(1), values.squeeze(1)
                eps = torch.stack([torch.randn(act_dim, generator=g) for g in self.noise])
                log_std = self.params["log_std"]
                actions = mean + eps * log_std.exp()
                # = log_prob(actions, mean), since (actions - mean) / std = eps (equal to rounding)
                log_probs = (-0.5 * eps ** 2 - log_std - LOG_SQRT_2PI).sum(-1)
            actions_np = actions.numpy()
            t1 = clock()
            self.seconds["forward"] += t1 - t0
            clipped = list(np.clip(actions_np, low, high))  # each agent's row, the very object its env steps by
            for step_ahead, members in ahead:
                step_ahead([envs[k].envs[0].unwrapped for k in members], [clipped[k] for k in members])
            rewards = np.zeros(self.K, dtype=np.float32)
            new_obs = np.empty_like(obs)
            terminal: list[tuple[int, np.ndarray]] = []
            for k, (m, env) in enumerate(zip(self.models, envs)):
                raw[k], rewards[k], dones[k], info = self._step(env, clipped[k])
                new_obs[k] = self._flat(raw[k])
                m.num_timesteps += 1
                if "episode" in info:
                    episodes[k].append((int(m.num_timesteps), round(float(info["episode"]["r"]), 4),
                                        int(info["episode"]["l"])))
                    m.ep_info_buffer.extend([info["episode"]])
                if dones[k] and info.get("terminal_observation") is not None and info.get("TimeLimit.truncated", False):
                    terminal.append((k, info["terminal_observation"]))
            self.seconds["env"] += clock() - t1
            for k, t_obs in terminal:  # SB3's bootstrap of a truncated episode (its issue #633)
                with torch.inference_mode():
                    x = torch.as_tensor(self._flat(t_obs)).view(1, 1, -1).expand(self.K, 1, -1)
                    rewards[k] += ref.gamma * float(self.values(x)[k, 0])
            buffer.add(obs, actions_np, rewards, starts, values, log_probs)
            obs, starts = new_obs, dones.copy()
        with torch.inference_mode():
            last_values = self.values(torch.as_tensor(obs).unsqueeze(1)).squeeze(1)
        buffer.compute_returns_and_advantage(last_values=last_values, dones=dones)
        for k, m in enumerate(self.models):
            m._last_obs, m._last_episode_starts = self._batched(raw[k]), starts[k: k + 1].copy()

    # ------------------------------------------------------------------
    # updates
    # ------------------------------------------------------------------

    def minibatch_loss(self, batch: Rollout, clip_range: float) -> torch.Tensor:
        """Per-agent PPO loss ``(K,)`` of one minibatch (each tensor ``(K, B, ...)``): SB3's ``train`` maths."""
        ref = self.models[0]
        mean, values = self.forward(batch.observations)
        log_prob = self.log_prob(batch.actions, mean)
        adv = batch.advantages
        if ref.normalize_advantage and adv.shape[1] > 1:
            adv = (adv - adv.mean(dim=1, keepdim=True)) / (adv.std(dim=1, keepdim=True) + 1e-8)
        ratio = torch.exp(log_prob - batch.old_log_prob)
        policy_loss = -torch.min(adv * ratio, adv * torch.clamp(ratio, 1 - clip_range, 1 + clip_range)).mean(dim=1)
        value_loss = ((batch.returns - values) ** 2).mean(dim=1)
        entropy_loss = -self.entropy(adv.shape[1]).mean(dim=1)
        return policy_loss + ref.ent_coef * entropy_loss + ref.vf_coef * value_loss

    def clip_gradients(self) -> torch.Tensor:
        """Each agent's gradient scaled to norm at most ``max_grad_norm`` (``clip_grad_norm_`` per
        agent); returns the norms before clipping ``(K,)``."""
        grads = [self.params[n].grad for n in self.names]
        norms = torch.stack([g.reshape(self.K, -1).norm(dim=1) for g in grads], dim=1).norm(dim=1)
        coef = torch.clamp(self.models[0].max_grad_norm / (norms + 1e-6), max=1.0)
        for g in grads:
            g.mul_(coef.view(-1, *([1] * (g.dim() - 1))))
        return norms

    def train_on(self, rollout: Rollout, permutation: Callable[[int, int], np.ndarray] | None = None) -> None:
        """``n_epochs`` passes over ``rollout`` in minibatches: each agent its own order
        (``permutation(k, n)``, default its own generator), loss, clipping; one Adam step for all."""
        ref = self.models[0]
        n, bs = rollout.observations.shape[1], ref.batch_size
        permutation = permutation or (lambda k, size: self.order[k].permutation(size))
        clip_range = float(ref.clip_range(1.0))
        rows = torch.arange(self.K).unsqueeze(1)
        for _ in range(ref.n_epochs):
            order = torch.as_tensor(np.stack([permutation(k, n) for k in range(self.K)]))
            for start in range(0, n, bs):
                idx = order[:, start: start + bs]
                batch = Rollout(*(getattr(rollout, f)[rows, idx] for f in Rollout.__dataclass_fields__))
                loss = self.minibatch_loss(batch, clip_range)
                self.optimizer.zero_grad(set_to_none=False)
                loss.sum().backward()  # agent k's parameters get exactly agent k's gradient
                self.last_grad_norms = self.clip_gradients()
                self.optimizer.step()
        for m in self.models:
            m._n_updates += ref.n_epochs

    # ------------------------------------------------------------------
    # the loop, and the way back to SB3
    # ------------------------------------------------------------------

    def learn(self, total_timesteps: int, reset_num_timesteps: bool = True,
              progress: Callable[[int], None] | None = None, checkpoint=None) -> tuple[list[Episodes], float]:
        """Train every agent for ``total_timesteps`` more steps, as ``model.learn(total_timesteps,
        reset_num_timesteps=...)`` would; ``reset_num_timesteps=False`` continues the last call.

        Returns each agent's finished training episodes ``(timestep, return, length)`` and the
        wall-clock seconds of the whole population. ``progress(steps_done)`` after each rollout.
        ``checkpoint`` (a ``renaissance.checkpoints.Checkpoint``): save the whole state every few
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
        step = None
        first = self.params[self.names[0]]
        if first in self.optimizer.state:
            step = self.optimizer.state[first]["step"]
        for k, m in enumerate(self.models):
            with torch.no_grad():
                for n, p in zip(self.names, m.policy.parameters()):
                    p.copy_(self.params[n][k])
            opt = m.policy.optimizer
            for g in opt.param_groups:
                g["lr"] = self.optimizer.param_groups[0]["lr"]
            opt.state.clear()
            if step is not None:
                for n, p in zip(self.names, m.policy.parameters()):
                    st = self.optimizer.state[self.params[n]]
                    opt.state[p] = {"step": step.clone(), "exp_avg": st["exp_avg"][k].clone(),
                                    "exp_avg_sq": st["exp_avg_sq"][k].clone()}


def train_population(models: Sequence[PPO], total_timesteps: int, seeds: Sequence[int] | None = None) -> tuple[list[Episodes], float]:
    """Train ``models`` in lockstep for ``total_timesteps`` each; they come back trained, as SB3 models."""
    return Population(models, seeds).learn(total_timesteps)


__all__ = ["Population", "Rollout", "train_population"]
