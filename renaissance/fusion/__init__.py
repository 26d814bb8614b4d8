"""Fusion: MLPs aligned neuron by neuron with optimal transport, then averaged (the paper's
"Neural Matching and Weights Fusion"), and the same for whole stable-baselines3 policies.

- ``layers``: an MLP as a list of ``(weight, bias)`` pairs, and back into the model's own type.
- ``transport``: ``align`` and ``fuse`` (exact EMD from POT, layer by layer).
- ``observations``: Dict observations flattened; ``VecNormalize`` statistics folded into a first layer.
- ``policies``: ``fuse_policies`` for SB3 PPO agents.

Imports nothing else of the package: this is the bottom of the house. ``align`` and ``fuse``,
the three lines a user needs, are importable from here (``from renaissance.fusion import align, fuse``).
"""
from renaissance.fusion.transport import align, fuse

__all__ = ["align", "fuse"]
