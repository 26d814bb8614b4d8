"""Task variants as registered gymnasium environments (importing this module registers them).

- ``renaissance/ReacherQuadrants-v0`` (``quadrants=(1,)``, ``(2,)``, ``(1, 2)``, ...): pybullet Reacher,
  targets in the given quadrants, 150 steps.
- ``renaissance/Walker2DPower-v0``, ``renaissance/HalfCheetahPower-v0`` (``power_coefs={joint: c}``):
  pybullet Walker2D / HalfCheetah with chosen joint power coefficients, 1000 steps.
- ``renaissance/FetchReachRegions-v0`` (``include=((h0, h1), (v0, v1)), ...``, ``exclude=...``):
  gymnasium-robotics' FetchReach-v4 with goals in a region of the camera's view, 50 steps.

Each takes ``fast=True`` (the default): the simulator is driven and read through fewer, batched
calls, giving bitwise the stock env's observations, rewards and episode ends
(``tests/test_batched_envs.py``); ``fast=False`` runs the stock calls.
"""
from gymnasium.envs.registration import register, registry

_IDS = {
    "renaissance/ReacherQuadrants-v0": dict(entry_point="renaissance.envs.reacher:ReacherQuadrantsEnv",
                                            max_episode_steps=150, reward_threshold=18.0),
    # max_episode_steps as pybullet-envs-gymnasium's own ids: a HalfCheetah without it never ends
    "renaissance/Walker2DPower-v0": dict(entry_point="renaissance.envs.locomotion:Walker2DPowerEnv",
                                         max_episode_steps=1000, reward_threshold=2500.0),
    "renaissance/HalfCheetahPower-v0": dict(entry_point="renaissance.envs.locomotion:HalfCheetahPowerEnv",
                                            max_episode_steps=1000, reward_threshold=3000.0),
    "renaissance/FetchReachRegions-v0": dict(entry_point="renaissance.envs.fetch:FetchReachRegionsEnv",
                                             max_episode_steps=50),
}
for _id, _spec in _IDS.items():
    if _id not in registry:
        register(id=_id, **_spec)
