"""The population trainer: K independent SB3 PPO agents trained in lockstep in one process
(``trainer``), with their stacked policies (``policy``), SB3's bridge (``sb3``), one rollout
(``rollout``) and one update (``update``) for all K at once.

May import ``renaissance.fusion`` and the ``rl`` modules below it (``training``, ``episodes``, ...).
"""
