"""FetchReach with goals in chosen regions of the workspace (paper: "Generalising over Changes in the
Environment", FetchReach).

Built on gymnasium-robotics' ``FetchReach-v4`` (MuJoCo; observation a Dict of ``achieved_goal`` 3,
``desired_goal`` 3 and ``observation`` 10, 16 inputs in all; action 4; 50 steps; sparse reward:
0 at the goal, -1 otherwise). Its goals are the initial gripper position plus a uniform offset in
``[-0.15, 0.15]`` m on each axis. Only the goal's sampling changes here.

Regions are drawn in the default camera's view of the workspace (azimuth 132°, elevation -14°,
the view of every render): ``h`` is the offset along the image's right direction
``(sin 132°, -cos 132°, 0)`` (horizontal, in the floor plane), ``v`` the vertical offset (``z``),
both scaled to ``[-1, 1]`` by the offset cube's extent (``h`` spans ±0.15 (|sin| + |cos|) m,
``v`` ±0.15 m); depth, along the camera's line of sight, stays free. "Left" is ``h < 0``, "bottom"
``v < 0``. A region is a union of boxes ``((h0, h1), (v0, v1))`` (``include``) minus other boxes
(``exclude``); goals are drawn from the stock offset cube with the env's own ``np_random`` until
one falls inside, so seeds reproduce and the goals are uniform over the region.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from . import _mujoco  # noqa: F401  (first: headless rendering and a quiet import)
from gymnasium_robotics.envs.fetch.reach import MujocoFetchReachEnv

CAMERA_AZIMUTH = 132.0  # gymnasium-robotics' default camera for Fetch
RIGHT = np.array([math.sin(math.radians(CAMERA_AZIMUTH)), -math.cos(math.radians(CAMERA_AZIMUTH)), 0.0])
TARGET_RANGE = 0.15
H_EXTENT = TARGET_RANGE * (abs(RIGHT[0]) + abs(RIGHT[1]))
MAX_TRIES = 10_000

Box = tuple[tuple[float, float], tuple[float, float]]
WHOLE: tuple[Box, ...] = (((-1.0, 1.0), (-1.0, 1.0)),)


def check_boxes(boxes: Sequence, what: str) -> tuple[Box, ...]:
    """``boxes`` as a tuple of ``((h0, h1), (v0, v1))`` inside ``[-1, 1]^2`` with ``h0 < h1``, ``v0 < v1``."""
    out = []
    for box in boxes:
        try:
            (h0, h1), (v0, v1) = box
            h0, h1, v0, v1 = float(h0), float(h1), float(v0), float(v1)
        except (TypeError, ValueError):
            raise ValueError(f"{what}: each box must be ((h0, h1), (v0, v1)), got {box!r}") from None
        if not all(math.isfinite(x) and -1 <= x <= 1 for x in (h0, h1, v0, v1)) or h0 >= h1 or v0 >= v1:
            raise ValueError(f"{what}: box {box!r} must satisfy -1 <= h0 < h1 <= 1 and -1 <= v0 < v1 <= 1")
        out.append(((h0, h1), (v0, v1)))
    return tuple(out)


def view_coordinates(offsets: np.ndarray) -> np.ndarray:
    """``(n, 2)`` normalised ``(h, v)`` of goal offsets ``(n, 3)`` from the initial gripper position."""
    offsets = np.atleast_2d(offsets)
    return np.c_[offsets @ RIGHT / H_EXTENT, offsets[:, 2] / TARGET_RANGE]


def in_region(hv: np.ndarray, include: tuple[Box, ...], exclude: tuple[Box, ...]) -> np.ndarray:
    """Which of the ``(n, 2)`` view coordinates lie in the union of ``include`` minus ``exclude``."""
    def inside(boxes):
        m = np.zeros(len(hv), dtype=bool)
        for (h0, h1), (v0, v1) in boxes:
            m |= (hv[:, 0] >= h0) & (hv[:, 0] <= h1) & (hv[:, 1] >= v0) & (hv[:, 1] <= v1)
        return m

    return inside(include) & ~inside(exclude)


class TowardGoal:
    """A scripted reference controller with SB3's ``predict``: each step moves the gripper
    ``gain`` times its offset to the goal (an action box of ±1 is ±5 cm a step), gripper still.
    It shows that a region's goals are reachable within 50 steps."""

    def __init__(self, gain: float = 10.0):
        self.gain = gain

    def predict(self, obs: dict[str, np.ndarray], deterministic: bool = True) -> tuple[np.ndarray, None]:
        step = np.clip(self.gain * (obs["desired_goal"] - obs["achieved_goal"]), -1.0, 1.0)
        return np.r_[step, 0.0].astype(np.float32), None


class FetchReachRegionsEnv(MujocoFetchReachEnv):
    """``FetchReach-v4`` whose goals fall in ``include`` minus ``exclude`` (view coordinates, see the module)."""

    def __init__(self, include: Sequence = WHOLE, exclude: Sequence = (), **kwargs):
        self.include = check_boxes(include, "include")
        self.exclude = check_boxes(exclude, "exclude")
        if not self.include:
            raise ValueError("include: at least one box")
        # the region must hold some of the offset cube: check on a fixed grid, before the simulator loads
        g = np.linspace(-TARGET_RANGE, TARGET_RANGE, 21)
        grid = np.stack(np.meshgrid(g, g, g), -1).reshape(-1, 3)
        if not in_region(view_coordinates(grid), self.include, self.exclude).any():
            raise ValueError(f"the region include={self.include} minus exclude={self.exclude} holds no goal")
        super().__init__(**kwargs)
        self._utils = CachedJointReads.wrap(self._utils, self.model, self._model_names.joint_names)

    def _sample_goal(self):
        for _ in range(MAX_TRIES):
            offset = self.np_random.uniform(-self.target_range, self.target_range, size=3)
            if in_region(view_coordinates(offset), self.include, self.exclude)[0]:
                return (self.initial_gripper_xpos[:3] + offset).copy()
        raise RuntimeError(f"no goal inside the region after {MAX_TRIES} draws")


class CachedJointReads:
    """gymnasium-robotics' ``mujoco_utils`` with a ``robot_get_obs`` that reads precomputed addresses.

    The stock one looks up each of the robot's 15 joints by name, twice, on every step: a quarter
    of a FetchReach step's time. This one returns the same arrays (``qpos``, ``qvel`` of the
    ``robot*`` joints, float64, shape ``(n,)``), bit for bit; every other function is the stock one.
    """

    def __init__(self, utils, qpos_index: np.ndarray, qvel_index: np.ndarray):
        self._utils, self._qpos_index, self._qvel_index = utils, qpos_index, qvel_index

    @classmethod
    def wrap(cls, utils, model, joint_names: Sequence[str]):
        """``utils`` wrapped, or ``utils`` itself when the robot has a joint of more than one
        coordinate or a single joint (the stock function's arrays would then have other shapes)."""
        ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in joint_names if n.startswith("robot")]
        one_dof = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
        if len(ids) < 2 or min(ids) < 0 or any(model.jnt_type[i] not in one_dof for i in ids):
            return utils
        return cls(utils, np.asarray(model.jnt_qposadr[ids]), np.asarray(model.jnt_dofadr[ids]))

    def robot_get_obs(self, model, data, joint_names):
        return data.qpos[self._qpos_index], data.qvel[self._qvel_index]  # fancy indexing: copies

    def __getattr__(self, name: str):
        if name.startswith("_"):  # never recurse before __init__ has run (copy, pickle)
            raise AttributeError(name)
        return getattr(self._utils, name)
