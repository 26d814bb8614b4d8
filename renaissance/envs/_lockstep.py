"""Many walker robots stepped at once: a population's per-robot arithmetic as ``(K, ...)`` arrays.

Each robot of a population lives in its own pybullet client, so the simulator's calls stay one
per robot (``envs._batched`` already makes them as few as a robot allows). What a stock step
does after them, about twenty small numpy operations per robot on arrays of 2-22 numbers
(the joints' scaling, the parts' mean position, heading, the rotated speed, the observation's
assembly and clipping, the electricity cost), costs a microsecond or so each in numpy's call
overhead. ``step_ahead`` does each of them once for all ``K`` robots.

Every operation is elementwise, or a reduction along a row's last axis (numpy runs the same
inner loop per row as it runs on the row alone), or is left per robot where its float order
could depend on the batch (``np.dot`` of the speed, ``np.linalg.norm``'s ``x.dot(x)``,
pybullet's quaternion to Euler angles). So each robot's observation, reward, termination and
state are bitwise those of its own ``step`` (``tests/test_lockstep.py`` compares them byte for
byte over thousands of random-action steps with resets, for every variant family, and a trained
population's parameters and Adam state).

The step results wait on each env (``_ahead``) until the env's ``step`` is called with the same
action, through its wrappers as usual, so ``TimeLimit``, ``Monitor`` and the env checker count
and record it as they would any step.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pybullet

from ._batched import TORQUE_CONTROL, BatchedWalker, BatchedWalkerEnv, _PartPoses


def _eligible(env) -> bool:
    return (isinstance(env, LockstepWalkerEnv) and isinstance(env.robot, BatchedWalker)
            and not env.scene.multiplayer and env.robot._joint_batch() is not None
            and "_ahead" not in env.__dict__)


def _row_means(x: np.ndarray) -> np.ndarray:
    """``envs._batched._mean`` of each row of ``x`` ``(K, n)``: ``add.reduce`` along the row over
    the count as an ``intp``, cast back to the array's type."""
    total = np.add.reduce(x, axis=-1)
    return (total / np.intp(x.shape[-1])).astype(total.dtype, copy=False)


def step_ahead(envs: Sequence, actions: Sequence[np.ndarray]) -> list[bool]:
    """Step each env's simulator by its action and leave its step result waiting for its ``step``.

    ``envs``: unwrapped envs; ``actions``: one action ``(act_dim,)`` per env, the very object the
    env's ``step`` will next receive. Robots of one kind (class and layout) are computed together;
    an env this cannot step ahead (not a batched walker, or multiplayer) is left alone, to step as
    usual. Returns, per env, whether it was stepped ahead."""
    if len(envs) != len(actions):
        raise ValueError(f"{len(envs)} envs but {len(actions)} actions")
    groups: dict[tuple, list[int]] = {}
    for i, env in enumerate(envs):
        if _eligible(env):
            r = env.robot
            groups.setdefault((type(r), len(r.parts), len(r.ordered_joints), len(r.feet)), []).append(i)
    for members in groups.values():
        _step_group([envs[i] for i in members], [actions[i] for i in members])
    ahead = [False] * len(envs)
    for members in groups.values():
        for i in members:
            ahead[i] = True
    return ahead


def _step_group(envs: list, actions: list[np.ndarray]) -> None:
    robots = [e.robot for e in envs]
    # BatchedWalker.apply_action for all robots: the torques power * coefficient * clip(action)
    a = np.array(actions)
    assert np.isfinite(a).all()
    coefs = np.array([[j.power_coef for j in r.ordered_joints] for r in robots])  # (K, joints)
    power = np.array([[r.power] for r in robots])
    forces = (power * coefs * np.clip(a, -1, +1)).tolist()  # exact clip, float64 products in the stock order

    joint_states, positions, orientations, velocities, bodies = [], [], [], [], []
    for env, robot, f in zip(envs, robots, forces):
        joints = robot._joint_batch()
        env._p.setJointMotorControlArray(joints.body, joints.indices, TORQUE_CONTROL, forces=f)
        env.scene.global_step()
        joint_states.append([s[:2] for s in env._p.getJointStates(joints.body, joints.indices)])
        layout = robot._poses
        if not env._layout_checked:  # the parts change only in a reset
            if layout is None or not layout.fits(robot.parts):
                layout = robot._poses = _PartPoses(robot.parts, robot.robot_body)
            env._layout_checked = True
        pos, orn, vel = layout.read(env._p)
        positions.append(pos)
        orientations.append(orn[layout.body])
        velocities.append(vel[layout.body] if vel[layout.body] is not None else robot.robot_body.speed())
        bodies.append(layout.body)

    # calc_state, for all robots: the joints, scaled as current_relative_position scales them
    js = np.array(joint_states)  # (K, joints, 2): position, speed
    limits = np.array([r._joints.limits for r in robots])  # (K, joints, 2)
    lower, upper = limits[..., 0], limits[..., 1]
    j64 = np.empty((len(envs), 2 * js.shape[1]))
    j64[:, 0::2] = 2 * (js[..., 0] - lower) / (upper - lower) - 1.0
    j64[:, 1::2] = 0.1 * js[..., 1]
    j = j64.astype(np.float32)
    at_limit = np.count_nonzero(np.abs(j[:, 0::2]) > 0.99, axis=1)

    xyz = np.array(positions)  # (K, parts, 3)
    mean_x = _row_means(np.ascontiguousarray(xyz[:, :, 0]))
    mean_y = _row_means(np.ascontiguousarray(xyz[:, :, 1]))
    k_range = np.arange(len(envs))
    body_xyz = xyz[k_range, bodies]  # (K, 3), the robot body's own position
    rpy = [pybullet.getEulerFromQuaternion(o) for o in orientations]
    roll, pitch, yaw = (np.array(v) for v in zip(*rpy))
    for r, z in zip(robots, body_xyz[:, 2]):
        if r.initial_z is None:
            r.initial_z = z
    initial_z = np.array([r.initial_z for r in robots])
    to_target_y = np.array([r.walk_target_y for r in robots]) - mean_y
    to_target_x = np.array([r.walk_target_x for r in robots]) - mean_x
    theta = np.arctan2(to_target_y, to_target_x)
    to_target = np.stack([to_target_y, to_target_x], axis=1)
    dist = np.sqrt(np.array([v.dot(v) for v in to_target]))  # np.linalg.norm's x.dot(x), per robot
    angle = theta - yaw
    cos, sin = np.cos(-yaw), np.sin(-yaw)
    rot = np.zeros((len(envs), 3, 3))
    rot[:, 0, 0], rot[:, 0, 1], rot[:, 1, 0], rot[:, 1, 1], rot[:, 2, 2] = cos, -sin, sin, cos, 1
    v = np.array([np.dot(rot[k], np.array(velocities[k])) for k in range(len(envs))])  # (K, 3)
    more = np.stack([body_xyz[:, 2] - initial_z, np.sin(angle), np.cos(angle),
                     0.3 * v[:, 0], 0.3 * v[:, 1], 0.3 * v[:, 2], roll, pitch], axis=1).astype(np.float32)
    feet = np.array([r.feet_contact for r in robots])  # last step's contacts, as calc_state reads them
    states = np.clip(np.concatenate([more, j, feet], axis=1), -5, +5)
    finite = np.isfinite(states).all(axis=1)

    speeds = j[:, 1::2]
    electricity = _row_means(np.abs(a * speeds))
    stall = _row_means(np.square(a))

    for k, (env, robot) in enumerate(zip(envs, robots)):
        robot.joint_speeds = speeds[k]
        robot.joints_at_limit = int(at_limit[k])
        robot.body_xyz = (mean_x[k], mean_y[k], body_xyz[k, 2])
        robot.body_real_xyz = body_xyz[k].copy()
        robot.body_rpy = rpy[k]
        robot.walk_target_theta = theta[k]
        robot.walk_target_dist = dist[k]
        state = states[k].copy()
        # the rest of BatchedWalkerEnv.step, line for line
        env._alive = float(robot.alive_bonus(state[0] + robot.initial_z, robot.body_rpy[1]))
        done = env._isDone()
        if not finite[k]:
            print("~INF~", state)
            done = True
        potential_old = env.potential
        env.potential = robot.calc_potential()
        progress = float(env.potential - potential_old)
        feet_collision_cost = 0.0
        for i, contact_ids in enumerate(env._feet_contacts()):
            robot.feet_contact[i] = 1.0 if env.ground_ids & contact_ids else 0.0
        electricity_cost = env.electricity_cost * float(electricity[k])
        electricity_cost += env.stall_torque_cost * float(stall[k])
        joints_at_limit_cost = float(env.joints_at_limit_cost * robot.joints_at_limit)
        env.rewards = [env._alive, progress, electricity_cost, joints_at_limit_cost, feet_collision_cost]
        env.HUD(state, actions[k], done)
        env.reward += sum(env.rewards)
        env._ahead = (actions[k], (state, sum(env.rewards), bool(done), False, {}))


class LockstepWalkerEnv(BatchedWalkerEnv):
    """``BatchedWalkerEnv`` that a population can step ahead (``step_ahead``, found on the env's
    class, so a trainer needs no import of the envs): its next ``step`` returns the waiting result
    if there is one, and checks it is given the action that result was computed for."""

    step_ahead = staticmethod(step_ahead)
    _layout_checked = False  # whether the robot's part layout was checked since the last reset

    def reset(self, *args, **kwargs):
        self.__dict__.pop("_ahead", None)  # a reset abandons a step computed ahead
        self._layout_checked = False
        return super().reset(*args, **kwargs)

    def step(self, a):
        ahead = self.__dict__.pop("_ahead", None)
        if ahead is None:
            return super().step(a)
        action, result = ahead
        if a is not action and not np.array_equal(a, action):
            raise RuntimeError(f"stepped with {a!r}, but the step computed ahead was for {action!r}")
        return result


__all__ = ["LockstepWalkerEnv", "step_ahead"]
