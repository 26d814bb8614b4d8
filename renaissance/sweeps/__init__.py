"""Sweeps: every job of a task cached on disk (``cache``, ``jobs``), cut into units that train
together (``units``), scheduled on an executor (``scheduler``, ``executors``: this process, a local
pool or Dask), checkpointed (``checkpoints``) and resumed; ``folder.SweepFolder`` is one sweep on
disk, ``budgets`` trains parents once with snapshots at several budgets, ``scale`` is the one switch.

May import ``renaissance.rl`` and ``renaissance.fusion``; nothing above (analysis, paper).
"""
