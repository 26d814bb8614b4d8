"""A population's update: SB3's ``PPO.train()`` maths for K agents at once, on one rollout of
``population_rollout.collect``: per agent its own minibatch order, advantage normalisation, loss
and gradient-norm clipping, then one Adam step for all (Adam is elementwise: K Adams)."""
from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch

from renaissance.rl.population.sb3 import Rollout


def minibatch_loss(pop, batch: Rollout, clip_range: float) -> torch.Tensor:
    """Per-agent PPO loss ``(K,)`` of one minibatch (each tensor ``(K, B, ...)``): SB3's ``train`` maths."""
    ref = pop.models[0]
    mean, values = pop.forward(batch.observations)
    log_prob = pop.policy.log_prob(batch.actions, mean)
    adv = batch.advantages
    if ref.normalize_advantage and adv.shape[1] > 1:
        adv = (adv - adv.mean(dim=1, keepdim=True)) / (adv.std(dim=1, keepdim=True) + 1e-8)
    ratio = torch.exp(log_prob - batch.old_log_prob)
    policy_loss = -torch.min(adv * ratio, adv * torch.clamp(ratio, 1 - clip_range, 1 + clip_range)).mean(dim=1)
    value_loss = ((batch.returns - values) ** 2).mean(dim=1)
    entropy_loss = -pop.policy.entropy(adv.shape[1]).mean(dim=1)
    return policy_loss + ref.ent_coef * entropy_loss + ref.vf_coef * value_loss

def clip_gradients(pop) -> torch.Tensor:
    """Each agent's gradient scaled to norm at most ``max_grad_norm``; the norms before ``(K,)``."""
    return pop.policy.clip_gradients(pop.models[0].max_grad_norm)

def train_on(pop, rollout: Rollout, permutation: Callable[[int, int], np.ndarray] | None = None) -> None:
    """``n_epochs`` passes over ``rollout`` in minibatches: each agent its own order
    (``permutation(k, n)``, default its own generator), loss, clipping; one Adam step for all."""
    ref = pop.models[0]
    n, bs = rollout.observations.shape[1], ref.batch_size
    permutation = permutation or (lambda k, size: pop.order[k].permutation(size))
    clip_range = float(ref.clip_range(1.0))
    rows = torch.arange(pop.K).unsqueeze(1)
    for _ in range(ref.n_epochs):
        order = torch.as_tensor(np.stack([permutation(k, n) for k in range(pop.K)]))
        for start in range(0, n, bs):
            idx = order[:, start: start + bs]
            batch = Rollout(*(getattr(rollout, f)[rows, idx] for f in Rollout.__dataclass_fields__))
            loss = pop.minibatch_loss(batch, clip_range)
            pop.optimizer.zero_grad(set_to_none=False)
            loss.sum().backward()  # agent k's parameters get exactly agent k's gradient
            pop.last_grad_norms = pop.clip_gradients()
            pop.optimizer.step()
    for m in pop.models:
        m._n_updates += ref.n_epochs


__all__ = ["clip_gradients", "minibatch_loss", "train_on"]
