"""FetchReach with goals in chosen regions of the workspace (paper: "Generalising over Changes in the
Environment", FetchReach).

Built on gymnasium-robotics' ``FetchReach-v4`` (MuJoCo; observation a Dict of ``achieved_goal`` 3,
``desired_goal`` 3 and ``observation`` 10, 16 inputs in all; action 4; 50 steps; sparse reward:
0 at the goal, -1 otherwise; ``reward_type="dense"``: minus the distance to the goal, in metres). Its goals are the initial gripper position plus a uniform offset in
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
    """``FetchReach-v4`` whose goals fall in ``include`` minus ``exclude`` (view coordinates, see the module).

    ``fast=False`` keeps gymnasium-robotics' own per-step lookups (the same numbers, slower; see
    ``CachedJointReads``)."""

    def __init__(self, include: Sequence = WHOLE, exclude: Sequence = (), fast: bool = True, **kwargs):
        if kwargs.get("reward_type", "sparse") not in ("sparse", "dense"):  # gymnasium-robotics takes any other as dense
            raise ValueError(f"reward_type must be 'sparse' or 'dense', got {kwargs['reward_type']!r}")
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
        if fast:
            self._utils = CachedJointReads.wrap(self._utils, self.model, self._model_names.joint_names)

    def _sample_goal(self):
        for _ in range(MAX_TRIES):
            offset = self.np_random.uniform(-self.target_range, self.target_range, size=3)
            if in_region(view_coordinates(offset), self.include, self.exclude)[0]:
                return (self.initial_gripper_xpos[:3] + offset).copy()
        raise RuntimeError(f"no goal inside the region after {MAX_TRIES} draws")


class CachedJointReads:
    """gymnasium-robotics' ``mujoco_utils`` with the per-step lookups precomputed, bit for bit.

    The stock functions look up every joint, site and equality constraint by name or by scanning
    the model on every call: a third of a FetchReach step's Python time. Here the addresses are
    computed once per model, for the functions a Fetch step calls:

    - ``robot_get_obs``: ``qpos``, ``qvel`` of the ``robot*`` joints (float64, shape ``(n,)``);
    - ``set_joint_qpos`` of a one-coordinate joint (the blocked gripper's fingers, every step);
    - ``get_site_xpos``, ``get_site_xvelp`` by a cached site id;
    - ``reset_mocap2body_xpos``: the weld constraints' (mocap, body) pairs, found once, and
      ``mocap_set_action`` and ``ctrl_set_action`` with slices for ``np.split`` and the
      actuators' types read once.

    Each returns or writes the same arrays as the stock one; every other function is the stock one.
    """

    def __init__(self, utils, model, qpos_index: np.ndarray, qvel_index: np.ndarray):
        self._utils, self._qpos_index, self._qvel_index = utils, qpos_index, qvel_index
        self._model = model
        self._sites: dict[str, int] = {}
        self._joint_addr: dict[str, int | None] = {}
        self._welds = None
        if model.eq_type is not None and model.eq_obj1id is not None and model.eq_obj2id is not None:
            welds = []
            for eq_type, obj1, obj2 in zip(model.eq_type, model.eq_obj1id, model.eq_obj2id):
                if eq_type != mujoco.mjtEq.mjEQ_WELD:
                    continue
                mocap = model.body_mocapid[obj1]
                body = obj2 if mocap != -1 else obj1
                mocap = mocap if mocap != -1 else model.body_mocapid[obj2]
                assert mocap != -1
                welds.append((int(mocap), int(body)))
            self._welds = welds

    @classmethod
    def wrap(cls, utils, model, joint_names: Sequence[str]):
        """``utils`` wrapped, or ``utils`` itself when the robot has a joint of more than one
        coordinate or a single joint (the stock function's arrays would then have other shapes)."""
        ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in joint_names if n.startswith("robot")]
        one_dof = (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
        if len(ids) < 2 or min(ids) < 0 or any(model.jnt_type[i] not in one_dof for i in ids):
            return utils
        return cls(utils, model, np.asarray(model.jnt_qposadr[ids]), np.asarray(model.jnt_dofadr[ids]))

    def robot_get_obs(self, model, data, joint_names):
        if model is not self._model:
            return self._utils.robot_get_obs(model, data, joint_names)
        return data.qpos[self._qpos_index], data.qvel[self._qvel_index]  # fancy indexing: copies

    def _site(self, model, name: str) -> int:
        site = self._sites.get(name)
        if site is None:
            site = self._sites[name] = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, name)
            assert site != -1, f"Site with name '{name}' is not part of the model!"
        return site

    def get_site_xpos(self, model, data, name):
        if model is not self._model:
            return self._utils.get_site_xpos(model, data, name)
        return data.site_xpos[self._site(model, name)]

    def get_site_xvelp(self, model, data, name):
        if model is not self._model:
            return self._utils.get_site_xvelp(model, data, name)
        jacp = np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, jacp, None, self._site(model, name))
        return jacp @ data.qvel

    def set_joint_qpos(self, model, data, name, value):
        if model is not self._model:
            return self._utils.set_joint_qpos(model, data, name, value)
        if name not in self._joint_addr:
            joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            one_dof = joint != -1 and model.jnt_type[joint] in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)
            self._joint_addr[name] = int(model.jnt_qposadr[joint]) if one_dof else None
        addr = self._joint_addr[name]
        if addr is None:  # free and ball joints, or an unknown name: the stock function (and its errors)
            return self._utils.set_joint_qpos(model, data, name, value)
        data.qpos[addr:addr + 1] = np.array(value)

    def reset_mocap2body_xpos(self, model, data):
        if model is not self._model or self._welds is None:
            return self._utils.reset_mocap2body_xpos(model, data)
        for mocap, body in self._welds:
            data.mocap_pos[mocap][:] = data.xpos[body]
            data.mocap_quat[mocap][:] = data.xquat[body]

    def mocap_set_action(self, model, data, action):
        if model is not self._model or model.nmocap <= 0 or self._welds is None:
            return self._utils.mocap_set_action(model, data, action)
        action = action[: model.nmocap * 7].reshape(model.nmocap, 7)  # np.split's first part
        self.reset_mocap2body_xpos(model, data)
        data.mocap_pos[:] = data.mocap_pos + action[:, :3]
        data.mocap_quat[:] = data.mocap_quat + action[:, 3:]

    def ctrl_set_action(self, model, data, action):
        if model is not self._model:
            return self._utils.ctrl_set_action(model, data, action)
        if model.nmocap > 0:
            action = action[model.nmocap * 7:]  # np.split's second part
        if len(data.ctrl) > 0:
            for i in range(action.shape[0]):
                if model.actuator_biastype[i] == 0:
                    data.ctrl[i] = action[i]
                else:
                    data.ctrl[i] = data.qpos[model.jnt_qposadr[model.actuator_trnid[i, 0]]] + action[i]

    def __getattr__(self, name: str):
        if name.startswith("_"):  # never recurse before __init__ has run (copy, pickle)
            raise AttributeError(name)
        return getattr(self._utils, name)
