"""Reinforcement learning: a task as a config, SB3's PPO bit for bit, the paper's protocol for any
task (parents, fusion, retraining arms, evaluation), its results as types (``results``: one
``JobResult`` per ``result.json``), and the population trainer (``population/``:
K agents in lockstep in one process, checked equivalent to SB3's loop).

May import ``renaissance.fusion`` and ``renaissance.envs``; nothing above (sweeps, analysis, paper).
"""
