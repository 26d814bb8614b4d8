"""K agents' SB3 policies as one stacked network: parameters ``(K, ...)``, one batched forward, one Adam.

The population trainer's policy half (``renaissance.rl.population.trainer`` is the loop). Each SB3 parameter
``name`` of shape ``s`` becomes one ``nn.Parameter`` of shape ``(K, *s)``; the MLPs run as
``torch.baddbmm`` over the agents, so agent ``k``'s outputs and gradients are exactly its own.
Adam is elementwise, so one Adam over the stacked parameters is K Adams, and the agents' own Adam
moments move in and out of it with their parameters.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import torch
from stable_baselines3 import PPO
from torch import nn

LOG_SQRT_2PI = math.log(math.sqrt(2 * math.pi))

#: the modules an SB3 ``mlp_extractor`` network may hold: linear layers and elementwise activations
SUPPORTED_MODULES = (nn.Linear, nn.Tanh, nn.ReLU, nn.ELU, nn.LeakyReLU, nn.SiLU, nn.GELU, nn.Sigmoid)


def _linears(seq: nn.Sequential, prefix: str) -> list[str]:
    """The names of ``seq``'s linear layers, as SB3's ``state_dict`` spells them under ``prefix``."""
    for m in seq:
        if not isinstance(m, SUPPORTED_MODULES):
            raise ValueError(f"{prefix}: unsupported module {type(m).__name__}")
    return [f"{prefix}.{i}" for i, m in enumerate(seq) if isinstance(m, nn.Linear)]


class StackedPolicy:
    """The policies of ``models`` (checked alike: ``population_sb3.check_models``) stacked.

    ``params``: ``{SB3 parameter name: (K, ...)}``; ``optimizer``: one Adam over them in SB3's
    parameter order, with the models' learning rate and Adam settings and their moments, if any."""

    def __init__(self, models: Sequence[PPO]):
        ref = models[0]
        self.K = len(models)
        self.act = ref.policy.activation_fn()
        states = [m.policy.state_dict() for m in models]
        self.names = [n for n, _ in ref.policy.named_parameters()]
        self.params = {n: nn.Parameter(torch.stack([s[n].detach().float() for s in states])) for n in self.names}
        self.pi = _linears(ref.policy.mlp_extractor.policy_net, "mlp_extractor.policy_net")
        self.vf = _linears(ref.policy.mlp_extractor.value_net, "mlp_extractor.value_net")
        self.optimizer = torch.optim.Adam([self.params[n] for n in self.names], lr=ref.lr_schedule(1.0),
                                          **{**ref.policy.optimizer_kwargs, "foreach": True})
        self._import_adam_state(models)

    def _import_adam_state(self, models: Sequence[PPO]) -> None:
        """Stack the agents' Adam moments (all fresh, or all at the same step)."""
        opts = [m.policy.optimizer for m in models]
        params = [dict(zip(self.names, m.policy.parameters())) for m in models]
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

    def _mlp(self, x: torch.Tensor, names: list[str]) -> torch.Tensor:
        for n in names:
            x = self.act(self._linear(x, n))
        return x

    def _linear(self, x: torch.Tensor, n: str) -> torch.Tensor:
        return torch.baddbmm(self.params[f"{n}.bias"].unsqueeze(1), x, self.params[f"{n}.weight"].transpose(1, 2))

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Action means ``(K, N, act)`` and values ``(K, N)`` of observations ``(K, N, obs)``."""
        mean = self._linear(self._mlp(obs, self.pi), "action_net")
        return mean, self.values(obs)

    def values(self, obs: torch.Tensor) -> torch.Tensor:
        """Values ``(K, N)`` of observations ``(K, N, obs)``."""
        return self._linear(self._mlp(obs, self.vf), "value_net").squeeze(-1)

    def log_prob(self, actions: torch.Tensor, mean: torch.Tensor) -> torch.Tensor:
        """Diagonal Gaussian log density, summed over action dims: ``(K, N)`` (SB3's formula)."""
        std = self.params["log_std"].exp().unsqueeze(1).expand_as(mean)
        return (-((actions - mean) ** 2) / (2 * std ** 2) - std.log() - LOG_SQRT_2PI).sum(-1)

    def entropy(self, n: int) -> torch.Tensor:
        """The Gaussian's entropy ``(K, n)``, ``n`` copies per agent (SB3's ``entropy()`` per sample)."""
        std = self.params["log_std"].exp().unsqueeze(1).expand(self.K, n, -1)
        return (0.5 + 0.5 * math.log(2 * math.pi) + torch.log(std)).sum(-1)

    def clip_gradients(self, max_grad_norm: float) -> torch.Tensor:
        """Each agent's gradient scaled to norm at most ``max_grad_norm`` (``clip_grad_norm_`` per
        agent); returns the norms before clipping ``(K,)``."""
        grads = [self.params[n].grad for n in self.names]
        norms = torch.stack([g.reshape(self.K, -1).norm(dim=1) for g in grads], dim=1).norm(dim=1)
        coef = torch.clamp(max_grad_norm / (norms + 1e-6), max=1.0)
        for g in grads:
            g.mul_(coef.view(-1, *([1] * (g.dim() - 1))))
        return norms

    def write_back(self, models: Sequence[PPO]) -> None:
        """Each agent's parameters, learning rate and Adam state back into its SB3 model."""
        step = None
        first = self.params[self.names[0]]
        if first in self.optimizer.state:
            step = self.optimizer.state[first]["step"]
        for k, m in enumerate(models):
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


__all__ = ["LOG_SQRT_2PI", "StackedPolicy"]
