"""An env registered in a user's own module, as a task of one's own would (tests/test_sweep.py)."""
import gymnasium as gym

if "own/Pendulum-v0" not in gym.registry:
    gym.register(id="own/Pendulum-v0", entry_point="gymnasium.envs.classic_control.pendulum:PendulumEnv",
                 max_episode_steps=200)
