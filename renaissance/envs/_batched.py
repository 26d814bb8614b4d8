"""pybullet-envs-gymnasium's robots, reading and driving the simulator through batched calls.

A stock Walker2D step spends about two thirds of its CPU time in Python, not in the physics:
six ``setJointMotorControl2`` calls, six ``getJointState``, seventeen ``getLinkState`` (one per
body part, for the parts' mean position) and three more for the torso's pose, each a round trip
through pybullet's C API. The mixins here ask the same questions in one call per body
(``setJointMotorControlArray``, ``getJointStates``, ``getLinkStates``) and compute everything
else with the stock code's own arithmetic, in the same order, so observations, rewards,
terminations and the state a robot leaves behind are bitwise the stock ones
(``tests/test_batched_envs.py`` compares them byte for byte over thousands of random-action
steps with resets, for every variant family). Nothing a result depends on changes, so no cache
key does either.

Each mixin goes before the stock robot class in the bases (``class R(BatchedWalker, Walker2D)``);
a robot whose joints span several bodies (none of the project's) falls back to the stock calls.
"""
from __future__ import annotations

import numpy as np
import pybullet

TORQUE_CONTROL = pybullet.TORQUE_CONTROL


def _mean(x: np.ndarray) -> np.floating:
    """``x.mean()`` of a 1-D float array, bitwise: numpy's ``_mean`` is ``add.reduce`` divided by
    the count as an ``intp``, cast back to the array's type, here without the wrapper's argument
    handling (a dozen microseconds a call)."""
    total = np.add.reduce(x)
    return total.dtype.type(total / np.intp(x.shape[0]))


class _PartPoses:
    """Where every body part is, in ``parts`` order, with a few calls: one ``getLinkStates`` per
    body for the link parts (with velocities, for the torso's speed) and one
    ``getBasePositionAndOrientation`` per base part. The stock env adds the floor to a robot's
    parts at its first reset, so a layout is rebuilt whenever the parts change."""

    def __init__(self, parts: dict, robot_body) -> None:
        pairs = [(p.bodies[p.bodyIndex], p.bodyPartIndex) for p in parts.values()]
        self.values = list(parts.values())
        self.n = len(pairs)
        self.bases = [(k, body) for k, (body, link) in enumerate(pairs) if link == -1]
        self.links: dict[int, tuple[list[int], list[int]]] = {}
        for k, (body, link) in enumerate(pairs):
            if link != -1:
                ks, links = self.links.setdefault(body, ([], []))
                ks.append(k)
                links.append(link)
        self.body = next(k for k, p in enumerate(self.values) if p is robot_body)

    def fits(self, parts: dict) -> bool:
        return len(parts) == self.n and all(a is b for a, b in zip(parts.values(), self.values))

    def read(self, p) -> tuple[list, list, list]:
        """Positions, orientations (pybullet's tuples) and link linear velocities (None for a base
        part), each in ``parts`` order."""
        pos, orn, vel = [None] * self.n, [None] * self.n, [None] * self.n
        for k, body in self.bases:
            pos[k], orn[k] = p.getBasePositionAndOrientation(body)
        for body, (ks, links) in self.links.items():
            for k, state in zip(ks, p.getLinkStates(body, links, computeLinkVelocity=1)):
                pos[k], orn[k], vel[k] = state[0], state[1], state[6]
        return pos, orn, vel


class _Joints:
    """The robot's ordered joints as one body's index list, or None when they span bodies."""

    def __init__(self, joints: list) -> None:
        self.source, self.n = joints, len(joints)
        bodies = {j.bodies[j.bodyIndex] for j in joints}
        self.body = bodies.pop() if len(bodies) == 1 else None
        self.indices = [j.jointIndex for j in joints]
        self.limits = [(j.lowerLimit, j.upperLimit) for j in joints]

    def relative_positions(self, p) -> list[tuple[float, float]]:
        """Each joint's ``current_relative_position()``: ``(scaled position, 0.1 * speed)``, the stock arithmetic."""
        out = []
        for (pos, vel, _, _), (lower, upper) in zip(p.getJointStates(self.body, self.indices), self.limits):
            out.append((2 * (pos - lower) / (upper - lower) - 1.0, 0.1 * vel))
        return out


class BatchedWalker:
    """``WalkerBase`` (Walker2D, HalfCheetah, ...) with batched ``apply_action`` and ``calc_state``."""

    _joints: _Joints | None = None
    _poses: _PartPoses | None = None

    def _joint_batch(self) -> _Joints | None:
        if self._joints is None or self._joints.source is not self.ordered_joints or self._joints.n != len(self.ordered_joints):
            self._joints = _Joints(self.ordered_joints)
        return self._joints if self._joints.body is not None else None

    def apply_action(self, a):
        joints = self._joint_batch()
        if joints is None:
            return super().apply_action(a)
        assert np.isfinite(a).all()
        # clipping is exact, so the array's clip holds the stock per-element np.clip's values
        clipped = np.clip(np.asarray(a), -1, +1).tolist()
        forces = [self.power * j.power_coef * c for c, j in zip(clipped, self.ordered_joints)]
        self._p.setJointMotorControlArray(joints.body, joints.indices, TORQUE_CONTROL, forces=forces)

    def calc_state(self):
        joints = self._joint_batch()
        if joints is None:
            return super().calc_state()
        j = np.array(joints.relative_positions(self._p), dtype=np.float32).flatten()
        self.joint_speeds = j[1::2]
        self.joints_at_limit = np.count_nonzero(np.abs(j[0::2]) > 0.99)

        layout = self._poses
        if layout is None or not layout.fits(self.parts):
            layout = self._poses = _PartPoses(self.parts, self.robot_body)
        positions, orientations, velocities = layout.read(self._p)
        parts_xyz = np.array(positions).flatten()  # the stock np.array of each part's xyz() array
        body = layout.body
        self.body_xyz = (_mean(parts_xyz[0::3]), _mean(parts_xyz[1::3]), np.array(positions[body])[2])
        self.body_real_xyz = np.array(positions[body])
        self.body_rpy = pybullet.getEulerFromQuaternion(np.array(orientations[body]))
        z = self.body_xyz[2]
        if self.initial_z is None:
            self.initial_z = z
        r, p, yaw = self.body_rpy
        self.walk_target_theta = np.arctan2(self.walk_target_y - self.body_xyz[1], self.walk_target_x - self.body_xyz[0])
        self.walk_target_dist = np.linalg.norm([self.walk_target_y - self.body_xyz[1], self.walk_target_x - self.body_xyz[0]])
        angle_to_target = self.walk_target_theta - yaw

        rot_speed = np.array([[np.cos(-yaw), -np.sin(-yaw), 0], [np.sin(-yaw), np.cos(-yaw), 0], [0, 0, 1]])
        speed = velocities[body] if velocities[body] is not None else self.robot_body.speed()
        vx, vy, vz = np.dot(rot_speed, np.array(speed))
        more = np.array([z - self.initial_z, np.sin(angle_to_target), np.cos(angle_to_target),
                         0.3 * vx, 0.3 * vy, 0.3 * vz, r, p], dtype=np.float32)
        return np.clip(np.concatenate([more, j, self.feet_contact]), -5, +5)


class BatchedReacher:
    """pybullet's ``Reacher`` with batched ``apply_action`` and ``calc_state``."""

    def apply_action(self, a):
        c, e = self.central_joint, self.elbow_joint
        body = c.bodies[c.bodyIndex]
        if e.bodies[e.bodyIndex] != body:
            return super().apply_action(a)
        assert np.isfinite(a).all()
        forces = [0.05 * float(np.clip(a[0], -1, +1)), 0.05 * float(np.clip(a[1], -1, +1))]
        self._p.setJointMotorControlArray(body, [c.jointIndex, e.jointIndex], TORQUE_CONTROL, forces=forces)

    def calc_state(self):
        c, e, tx, ty = self.central_joint, self.elbow_joint, self.jdict["target_x"], self.jdict["target_y"]
        arm, target = c.bodies[c.bodyIndex], tx.bodies[tx.bodyIndex]
        f, t = self.fingertip, self.target
        if (e.bodies[e.bodyIndex] != arm or ty.bodies[ty.bodyIndex] != target or f.bodyPartIndex == -1
                or t.bodyPartIndex == -1):
            return super().calc_state()
        (th, th_dot, _, _), (g, g_dot, _, _) = self._p.getJointStates(arm, [c.jointIndex, e.jointIndex])
        (target_x, _, _, _), (target_y, _, _, _) = self._p.getJointStates(target, [tx.jointIndex, ty.jointIndex])
        theta, self.theta_dot = 2 * (th - c.lowerLimit) / (c.upperLimit - c.lowerLimit) - 1.0, 0.1 * th_dot
        self.gamma, self.gamma_dot = 2 * (g - e.lowerLimit) / (e.upperLimit - e.lowerLimit) - 1.0, 0.1 * g_dot
        fingertip = self._link_position(f)
        target_xyz = self._link_position(t)
        self.to_target_vec = np.array(fingertip) - np.array(target_xyz)
        return np.array([target_x, target_y, self.to_target_vec[0], self.to_target_vec[1], np.cos(theta),
                         np.sin(theta), self.theta_dot, self.gamma, self.gamma_dot])

    def _link_position(self, part) -> np.ndarray:
        """The stock ``part.pose().xyz()`` of a link part, in one call."""
        return np.array(self._p.getLinkState(part.bodies[part.bodyIndex], part.bodyPartIndex)[0])


class BatchedWalkerEnv:
    """``WalkerBaseBulletEnv.step`` with the feet's contacts read in one ``getContactPoints`` per
    robot body (filtered by link here, as pybullet filters a per-link query) and numpy's means
    without their wrapper; otherwise the stock step, line for line. It runs when the robot is a
    ``BatchedWalker``; with a stock robot the stock step runs."""

    def _feet_contacts(self) -> list[set[tuple[int, int]]]:
        feet = self.robot.feet
        contacts: dict[int, list] = {}
        out = []
        for f in feet:
            body = f.bodies[f.bodyIndex]
            if body not in contacts:
                contacts[body] = self._p.getContactPoints(body)
            out.append({(x[2], x[4]) for x in contacts[body] if x[3] == f.bodyPartIndex})
        return out

    def step(self, a):
        if self.scene.multiplayer or not isinstance(self.robot, BatchedWalker):
            return super().step(a)
        self.robot.apply_action(a)
        self.scene.global_step()

        state = self.robot.calc_state()  # also calculates self.joints_at_limit
        # state[0] is body height above ground, body_rpy[1] is pitch
        self._alive = float(self.robot.alive_bonus(state[0] + self.robot.initial_z, self.robot.body_rpy[1]))
        done = self._isDone()
        if not np.isfinite(state).all():
            print("~INF~", state)
            done = True

        potential_old = self.potential
        self.potential = self.robot.calc_potential()
        progress = float(self.potential - potential_old)

        feet_collision_cost = 0.0
        for i, contact_ids in enumerate(self._feet_contacts()):
            self.robot.feet_contact[i] = 1.0 if self.ground_ids & contact_ids else 0.0

        electricity_cost = self.electricity_cost * float(_mean(np.abs(a * self.robot.joint_speeds)))
        electricity_cost += self.stall_torque_cost * float(_mean(np.square(a)))
        joints_at_limit_cost = float(self.joints_at_limit_cost * self.robot.joints_at_limit)

        self.rewards = [self._alive, progress, electricity_cost, joints_at_limit_cost, feet_collision_cost]
        self.HUD(state, a, done)
        self.reward += sum(self.rewards)
        return state, sum(self.rewards), bool(done), False, {}
