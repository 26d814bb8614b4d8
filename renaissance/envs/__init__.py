"""Task variants as registered gymnasium environments (importing this module registers them).

- ``renaissance/ReacherQuadrants-v0`` (``quadrants=(1,)``, ``(2,)``, ``(1, 2)``, ...): pybullet Reacher,
  targets in the given quadrants, 150 steps.
"""
from gymnasium.envs.registration import register, registry

if "renaissance/ReacherQuadrants-v0" not in registry:
    register(
        id="renaissance/ReacherQuadrants-v0",
        entry_point="renaissance.envs.reacher:ReacherQuadrantsEnv",
        max_episode_steps=150,
        reward_threshold=18.0,
    )
