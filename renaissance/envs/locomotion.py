"""Walker2D and HalfCheetah with chosen joint power coefficients (paper: "Generalising over Changes in
Robot Kinematics").

Built on pybullet-envs-gymnasium's ``Walker2DBulletEnv`` (observation 22, action 6) and
``HalfCheetahBulletEnv`` (observation 26, action 6), 1000 steps (Table I). The torque on joint
``j`` is ``robot.power * j.power_coef * clip(action_j, -1, 1)``; the robots' own
``robot_specific_reset`` sets the stock coefficients on every reset (Walker2D: feet 30, the
other joints 100; HalfCheetah: bthigh 120, bshin 90, bfoot 60, fthigh 140, fshin 60, ffoot 30),
so a variant sets its own right after that, on every reset. Everything else (reward, episode
end, observation) is the simulator's own.

``power_coefs``: ``{joint name: coefficient}`` (or ``(name, coefficient)`` pairs) for the joints
that differ from stock; unnamed joints keep their stock coefficient.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

import numpy as np

from ._pybullet import PybulletFixes  # first: silences pybullet's import
from ._batched import BatchedWalker
from ._lockstep import LockstepWalkerEnv
from pybullet_envs_gymnasium.gym_locomotion_envs import HalfCheetahBulletEnv, Walker2DBulletEnv
from pybullet_envs_gymnasium.robot_locomotors import HalfCheetah, Walker2D

#: each robot's joints, in action order, and their stock power coefficients
WALKER2D_JOINTS = {"thigh_joint": 100.0, "leg_joint": 100.0, "foot_joint": 30.0,
                   "thigh_left_joint": 100.0, "leg_left_joint": 100.0, "foot_left_joint": 30.0}
HALFCHEETAH_JOINTS = {"bthigh": 120.0, "bshin": 90.0, "bfoot": 60.0, "fthigh": 140.0, "fshin": 60.0, "ffoot": 30.0}

PowerCoefs = Mapping[str, float] | Iterable[tuple[str, float]]

#: pybullet's locomotor observations: 8 body entries (height, heading, velocity, roll, pitch), then
#: each joint's (position, speed) in action order, then the feet contacts
BODY_ENTRIES = 8


def joint_positions(observations: np.ndarray, n_joints: int) -> np.ndarray:
    """Each joint's position, scaled to ``[-1, 1]`` between its limits, from raw observations
    ``(T, obs_dim)``: ``(T, n_joints)``, joints in action order."""
    observations = np.atleast_2d(observations)
    if observations.shape[1] < BODY_ENTRIES + 2 * n_joints:
        raise ValueError(f"observations of {observations.shape[1]} entries cannot hold {n_joints} joints")
    return observations[:, BODY_ENTRIES:BODY_ENTRIES + 2 * n_joints:2]


def check_power_coefs(power_coefs: PowerCoefs, joints: Mapping[str, float], robot: str) -> dict[str, float]:
    """``power_coefs`` as a dict, or a ``ValueError`` naming the valid joints."""
    items = power_coefs.items() if isinstance(power_coefs, Mapping) else power_coefs
    try:
        coefs = {str(k): float(v) for k, v in items}
    except (TypeError, ValueError):
        raise ValueError(f"power_coefs must map joint names to numbers, got {power_coefs!r}") from None
    for name, c in coefs.items():
        if name not in joints:
            raise ValueError(f"{robot} has no joint {name!r}; valid joints: {', '.join(joints)}")
        if not math.isfinite(c) or c < 0:
            raise ValueError(f"power coefficient of {name!r} must be finite and non-negative, got {c}")
    return coefs


class _CoefficientsAfterReset:
    """Robot mixin: the stock ``robot_specific_reset``, then this variant's coefficients."""

    power_coefs: dict[str, float]

    def robot_specific_reset(self, bullet_client):
        super().robot_specific_reset(bullet_client)
        for name, c in self.power_coefs.items():
            self.jdict[name].power_coef = c


class Walker2DPower(_CoefficientsAfterReset, Walker2D):
    def __init__(self, power_coefs: dict[str, float]):
        super().__init__()
        self.power_coefs = power_coefs


class HalfCheetahPower(_CoefficientsAfterReset, HalfCheetah):
    def __init__(self, power_coefs: dict[str, float]):
        super().__init__()
        self.power_coefs = power_coefs


class BatchedWalker2DPower(BatchedWalker, Walker2DPower):
    """``Walker2DPower`` through batched pybullet calls (bitwise the same; see ``envs._batched``)."""


class BatchedHalfCheetahPower(BatchedWalker, HalfCheetahPower):
    """``HalfCheetahPower`` through batched pybullet calls (bitwise the same; see ``envs._batched``)."""


class _FollowCamera:
    """Env mixin: renders from the side, 480x320, following the torso (the base render already
    centres on ``robot.body_real_xyz``)."""

    def _follow(self) -> None:
        self._cam_dist, self._cam_yaw, self._cam_pitch = 2.8, 0.0, -10.0
        self._render_width, self._render_height = 480, 320

    def power_coefficients(self) -> dict[str, float]:
        """The coefficient in force for each joint, in action order (after a reset)."""
        return {j.joint_name: j.power_coef for j in self.robot.ordered_joints}


class Walker2DPowerEnv(PybulletFixes, _FollowCamera, LockstepWalkerEnv, Walker2DBulletEnv):
    """``Walker2DBulletEnv`` whose joints have ``power_coefs`` (paper: feet 40/10 and 20/25; new 30/30).

    ``fast=False`` steps through the stock per-joint pybullet calls (the same numbers, slower)."""

    def __init__(self, power_coefs: PowerCoefs = (), render_mode: str | None = None, fast: bool = True):
        coefs = check_power_coefs(power_coefs, WALKER2D_JOINTS, "Walker2D")
        super().__init__(render_mode=render_mode)
        self.robot = (BatchedWalker2DPower if fast else Walker2DPower)(coefs)
        self.robot.np_random = self.np_random  # as the base class's seed() links them
        self._follow()


#: When a HalfCheetah episode ends before its time limit: "never" (pybullet-envs-gymnasium, whose
#: env overrides ``_isDone``), or "pybulletgym" (benelot's pybulletgym, the paper's simulator: its
#: HalfCheetah keeps the walkers' ``done = alive < 0``, so an episode ends once a thigh or shin
#: touches the ground or the pitch passes 1 rad; the reward is the same either way).
HALFCHEETAH_EPISODE_ENDS = ("never", "pybulletgym")


class HalfCheetahPowerEnv(PybulletFixes, _FollowCamera, LockstepWalkerEnv, HalfCheetahBulletEnv):
    """``HalfCheetahBulletEnv`` whose joints have ``power_coefs``.

    ``episode_end``: ``"never"`` (the stock env) or ``"pybulletgym"`` (see ``HALFCHEETAH_EPISODE_ENDS``).
    ``fast=False`` steps through the stock per-joint pybullet calls (the same numbers, slower)."""

    def __init__(self, power_coefs: PowerCoefs = (), render_mode: str | None = None, fast: bool = True,
                 episode_end: str = "never"):
        coefs = check_power_coefs(power_coefs, HALFCHEETAH_JOINTS, "HalfCheetah")
        if episode_end not in HALFCHEETAH_EPISODE_ENDS:
            raise ValueError(f"episode_end must be one of {HALFCHEETAH_EPISODE_ENDS}, got {episode_end!r}")
        self.episode_end = episode_end
        super().__init__(render_mode=render_mode)
        self.robot = (BatchedHalfCheetahPower if fast else HalfCheetahPower)(coefs)
        self.robot.np_random = self.np_random
        self._follow()

    def _isDone(self):
        # the alive bonus of this step (-1 once a thigh or shin touched the ground at the last
        # contact check, or the pitch passes 1 rad), as pybulletgym's walkers end their episodes
        return self.episode_end == "pybulletgym" and self._alive < 0
