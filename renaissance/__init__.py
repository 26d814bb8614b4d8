"""renaissance: optimal transport policy fusion (Tan, Senanayake, Ramos), reproduced.

Folders by concept, each importing only those below it (``docs/layout.md``; ``tests/test_layers.py``):

- ``fusion/``: MLPs aligned with optimal transport and averaged; the same for SB3 policies.
- ``rl/``: a task's config, SB3's PPO bit for bit, the paper's protocol for any task, the population trainer.
- ``sweeps/``: every job of a task cached on disk, scheduled, checkpointed and resumed.
- ``analysis/``: the verdict rule, claims, summaries, tables and figures of any task.
- ``paper/``: the paper's own wing (its numbers, sections, claims and plans); nothing generic imports it.
- ``envs/`` stands apart: the environment variants, registered with gymnasium.
"""

__version__ = "0.4.0"
