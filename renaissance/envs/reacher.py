"""Reacher with targets restricted to chosen quadrants (paper: "Generalising over Changes in the Environment").

Built on pybullet-envs-gymnasium's ``ReacherBulletEnv`` (observation 9, action 2, 150
steps): only the target's reset changes. The workspace's target square
``[-0.27, 0.27]^2`` is split into quadrants numbered as usual (1: x>0, y>0; 2: x<0, y>0;
3: x<0, y<0; 4: x>0, y<0). At reset a quadrant is drawn uniformly from ``quadrants`` and
the target uniformly inside it.

Reward: the simulator's own (potential-based progress to the target minus electricity
and stuck-joint costs). The paper's text speaks of 0.1 per timestep at the target, but
its reported returns (about 20 per 150-step episode) match this simulator reward.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ._pybullet import PybulletFixes  # first: silences pybullet's import
from ._batched import BatchedReacher
from pybullet_envs_gymnasium.gym_manipulator_envs import ReacherBulletEnv
from pybullet_envs_gymnasium.robot_manipulators import Reacher

TARGET_RGBA = (0.9, 0.2, 0.2, 1.0)  # the MJCF's own target colour
QUADRANT_SIGNS = {1: (1.0, 1.0), 2: (-1.0, 1.0), 3: (-1.0, -1.0), 4: (1.0, -1.0)}


def check_quadrants(quadrants: Sequence[int]) -> tuple[int, ...]:
    q = tuple(int(x) for x in quadrants) if not isinstance(quadrants, (int, np.integer)) else (int(quadrants),)
    if not q or any(x not in QUADRANT_SIGNS for x in q) or len(set(q)) != len(q):
        raise ValueError(f"quadrants must be distinct values among 1, 2, 3, 4; got {quadrants!r}")
    return q


class QuadrantReacher(Reacher):
    """The pybullet Reacher robot whose target resets inside the given quadrants."""

    def __init__(self, quadrants: Sequence[int]):
        super().__init__()
        self.quadrants = check_quadrants(quadrants)

    def robot_specific_reset(self, bullet_client):
        super().robot_specific_reset(bullet_client)  # joints, parts, and a target we replace
        q = self.quadrants[self.np_random.integers(len(self.quadrants))]
        sx, sy = QUADRANT_SIGNS[q]
        x = sx * self.np_random.uniform(0.0, self.TARG_LIMIT)
        y = sy * self.np_random.uniform(0.0, self.TARG_LIMIT)
        self.jdict["target_x"].reset_current_position(x, 0)
        self.jdict["target_y"].reset_current_position(y, 0)
        # pybullet drops the MJCF's red for the target, which then renders as green as the floor.
        # Visual only: no physics, observation or reward changes.
        target = self.parts["target"]
        bullet_client.changeVisualShape(target.bodies[target.bodyIndex], target.bodyPartIndex,
                                        rgbaColor=TARGET_RGBA)


class BatchedQuadrantReacher(BatchedReacher, QuadrantReacher):
    """``QuadrantReacher`` through batched pybullet calls (bitwise the same; see ``envs._batched``)."""


class ReacherQuadrantsEnv(PybulletFixes, ReacherBulletEnv):
    """``ReacherBulletEnv`` with targets in ``quadrants`` (e.g. ``(1,)``, ``(2,)``, ``(1, 2)``).

    ``fast=False`` steps through the stock per-joint pybullet calls (the same numbers, slower)."""

    def __init__(self, quadrants: Sequence[int] = (1, 2), render_mode: str | None = None, fast: bool = True):
        quadrants = check_quadrants(quadrants)
        super().__init__(render_mode=render_mode)
        self.robot = (BatchedQuadrantReacher if fast else QuadrantReacher)(quadrants)
        self.robot.np_random = self.np_random  # as the base class's seed() links them
        self.quadrants = quadrants
        # rgb_array renders: a close top-down view of the arena instead of the default camera 3 m away
        self._cam_dist, self._cam_yaw, self._cam_pitch = 0.65, 0.0, -89.0
        self._render_width, self._render_height = 480, 360  # the target (a 1 cm sphere) needs the pixels

    def target_position(self) -> tuple[float, float]:
        """The current target's (x, y), as in observation[0:2]."""
        return (self.robot.jdict["target_x"].current_position()[0], self.robot.jdict["target_y"].current_position()[0])

    def render_marks(self) -> np.ndarray:
        """The target's world position ``(1, 3)``, circled in renders (``renaissance.render``)."""
        x, y = self.target_position()  # the joints, not the link's pose: that lags until the next step
        return np.array([[x, y, 0.01]])


def reach_radius() -> float:
    """How far the fingertip gets from the arm's base (metres): both joints at 0, the arm straight,
    read from the simulator (pybullet's reacher.xml: 0.21). Targets beyond it cannot be touched."""
    env = ReacherQuadrantsEnv(quadrants=(1,))
    env.reset(seed=0)
    robot = env.robot
    for joint in ("joint0", "joint1"):
        robot.jdict[joint].reset_current_position(0.0, 0)
    x, y, _ = robot.fingertip.pose().xyz()
    env.close()
    return float(np.hypot(x, y))


def target_distances(quadrants: Sequence[int], resets: int, seed: int = 0) -> np.ndarray:
    """Distances ``(resets,)`` from the arm's base of the targets of ``resets`` resets (seeds
    ``seed``, ``seed + 1``, ...) of the domain with ``quadrants``."""
    env = ReacherQuadrantsEnv(quadrants=quadrants)
    out = []
    for k in range(resets):
        env.reset(seed=seed + k)
        out.append(np.hypot(*env.target_position()))
    env.close()
    return np.asarray(out)
