"""Every random seed a sweep derives from a sweep seed, in one place.

A sweep seed ``s`` (0, 1, ...) names everything of one independent repetition of the protocol:

- the PPO seeds of its jobs: parent ``k`` gets ``1000 s + k``, every arm ``1000 s + 100`` (common
  random numbers across arms; ``ppo_seed``), or, under the paper's shared initialisation, every
  job parent 1's;
- its evaluation episodes: episode ``i`` of parent ``k`` (counted from 0) on its own variant resets
  with ``10000 (s + 1) + k + i``, and episode ``i`` on the new domain, of every arm before and after
  retraining and of the parents there, with ``10000 (s + 1) + 50 + i`` (``own_variant_episodes``,
  ``new_domain_episodes``), so that replaying an evaluation replays exactly what a result recorded;
- the MNIST proof of concept's networks: parent ``k`` (from 0) ``1000 s + k``, the new one ``1000 s + 99``.

The strides keep every family apart: 49 parents at most (``MAX_PARENTS``) below the arms' 100,
and 50 episodes a variant below the new domain's.
"""
from __future__ import annotations

JOB_STRIDE = 1000
"""PPO seeds of sweep seed ``s`` lie in ``[1000 s, 1000 (s + 1))``"""
ARM_OFFSET = 100
"""every arm's PPO seed: ``1000 s + 100``, clear of the parents' ``1000 s + k``"""
MAX_PARENTS = 49
"""parent k's PPO seed is ``1000 s + k``, clear of the arms' ``+ 100``; and its own-variant episodes
start at ``+ k``, clear of the new domain's ``+ 50``"""
EVAL_STRIDE = 10_000
"""evaluation-episode seeds of sweep seed ``s`` start at ``10000 (s + 1)``"""
NEW_DOMAIN_OFFSET = 50
"""new-domain episodes start 50 after a sweep seed's first own-variant episode"""
MNIST_NEW_OFFSET = 99
"""the MNIST new network's seed: ``1000 s + 99``"""


def ppo_seed(seed: int, parent: int | None) -> int:
    """The PPO seed of sweep seed ``seed``'s parent ``parent`` (1-based), or of its arms (None)."""
    return JOB_STRIDE * seed + (ARM_OFFSET if parent is None else parent)


def eval_base(seed: int) -> int:
    """The first evaluation-episode seed of sweep seed ``seed``."""
    return EVAL_STRIDE * (seed + 1)


def own_variant_episodes(seed: int, parent_index: int) -> int:
    """The first episode seed of parent ``parent_index`` (0-based) on its own variant."""
    return eval_base(seed) + parent_index


def new_domain_episodes(seed: int) -> int:
    """The first episode seed on the new domain: every arm before and after retraining, the parents there."""
    return eval_base(seed) + NEW_DOMAIN_OFFSET


def mnist_net_seed(seed: int, k: int | None) -> int:
    """The seed of sweep seed ``seed``'s MNIST parent ``k`` (0-based), or of its new network (None)."""
    return JOB_STRIDE * seed + (MNIST_NEW_OFFSET if k is None else k)


__all__ = ["ARM_OFFSET", "EVAL_STRIDE", "JOB_STRIDE", "MAX_PARENTS", "MNIST_NEW_OFFSET", "NEW_DOMAIN_OFFSET",
           "eval_base", "mnist_net_seed", "new_domain_episodes", "own_variant_episodes", "ppo_seed"]
