"""Walker2D and HalfCheetah power variants: coefficients in force on every reset, and felt by the joint."""
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import renaissance.envs  # noqa: F401
from renaissance.envs.locomotion import HALFCHEETAH_JOINTS, WALKER2D_JOINTS

WALKER, CHEETAH = "renaissance/Walker2DPower-v0", "renaissance/HalfCheetahPower-v0"


@pytest.mark.parametrize("env_id, obs, joints", [(WALKER, 22, WALKER2D_JOINTS), (CHEETAH, 26, HALFCHEETAH_JOINTS)])
def test_spaces_joints_and_stock_coefficients_match_table_1_and_the_simulator(env_id, obs, joints):
    env = gym.make(env_id)
    assert env.observation_space.shape == (obs,) and env.action_space.shape == (6,)
    assert env.spec.max_episode_steps == 1000
    env.reset(seed=0)
    assert env.unwrapped.power_coefficients() == joints  # no power_coefs: the simulator's own
    stock = gym.make({WALKER: "Walker2DBulletEnv-v0", CHEETAH: "HalfCheetahBulletEnv-v0"}[env_id]).unwrapped
    stock.reset(seed=0)
    assert {j.joint_name: j.power_coef for j in stock.robot.ordered_joints} == joints


def test_halfcheetah_episodes_last_1000_steps():
    env = gym.make(CHEETAH)
    env.reset(seed=0)
    env.action_space.seed(0)
    steps, done = 0, False
    while not done:
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        steps, done = steps + 1, term or trunc
    assert steps == 1000 and trunc and not term


@pytest.mark.parametrize("env_id, coefs", [(WALKER, {"foot_joint": 40.0, "foot_left_joint": 10.0}),
                                           (CHEETAH, {"bthigh": 160.0, "ffoot": 45.0})])
def test_coefficients_are_in_force_after_every_reset(env_id, coefs):
    env = gym.make(env_id, power_coefs=coefs)
    for seed in range(3):
        env.reset(seed=seed)
        for _ in range(5):
            env.step(env.action_space.sample())
        got = env.unwrapped.power_coefficients()
        assert all(got[k] == v for k, v in coefs.items()), got


def foot_speed_after_one_push(coef: float, seed: int = 0) -> float:
    env = gym.make(WALKER, power_coefs={"foot_joint": coef})
    env.reset(seed=seed)
    action = np.zeros(6, dtype=np.float32)
    action[2] = 1.0  # push the right foot only
    env.step(action)
    foot = env.unwrapped.robot.jdict["foot_joint"]
    return foot.get_velocity()


def test_a_coefficient_changes_the_torque_the_joint_feels():
    """Same state, same action: the foot's response grows in proportion to its coefficient."""
    base = foot_speed_after_one_push(0.0)
    d30 = foot_speed_after_one_push(30.0) - base
    d60 = foot_speed_after_one_push(60.0) - base
    assert abs(d30) > 1e-3
    assert d60 / d30 == pytest.approx(2.0, rel=0.2)


@pytest.mark.parametrize("env_id, bad, message", [
    (WALKER, {"knee": 10.0}, "Walker2D has no joint 'knee'; valid joints: thigh_joint, leg_joint, foot_joint"),
    (CHEETAH, {"foot": 10.0}, "HalfCheetah has no joint 'foot'; valid joints: bthigh, bshin, bfoot, fthigh"),
    (WALKER, {"foot_joint": -1.0}, "power coefficient of 'foot_joint' must be finite and non-negative, got -1.0"),
    (CHEETAH, {"bfoot": float("nan")}, "power coefficient of 'bfoot' must be finite and non-negative, got nan"),
    (WALKER, {"foot_joint": "strong"}, "power_coefs must map joint names to numbers"),
])
def test_invalid_coefficients_raise_clear_errors(env_id, bad, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        gym.make(env_id, power_coefs=bad)


@pytest.mark.parametrize("env_id", [WALKER, CHEETAH])
def test_headless_render_follows_the_robot_and_check_env(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (320, 480, 3) and frame.dtype == np.uint8 and frame.std() > 0
    check_env(gym.make(env_id).unwrapped, skip_render_check=True)


def test_same_seed_same_start():
    env = gym.make(WALKER, power_coefs={"foot_joint": 20.0})
    assert np.array_equal(env.reset(seed=4)[0], env.reset(seed=4)[0])


@pytest.mark.parametrize("env_id, n", [(WALKER, 6), (CHEETAH, 6)])
def test_joint_positions_read_the_simulators_joints_from_the_observation(env_id, n):
    from renaissance.envs.locomotion import joint_positions

    env = gym.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(20):
        obs, *_ = env.step(env.action_space.sample())
    truth = [j.current_relative_position()[0] for j in env.unwrapped.robot.ordered_joints]
    np.testing.assert_array_equal(joint_positions(obs, n)[0], np.float32(truth))
    with pytest.raises(ValueError, match="cannot hold 10 joints"):
        joint_positions(obs, 10)
