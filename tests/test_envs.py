"""Reacher variants: registered ids, targets in their quadrants, clear errors, headless renders."""
import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import renaissance.envs  # noqa: F401

ID = "renaissance/ReacherQuadrants-v0"


@pytest.mark.parametrize(
    "quadrants, ok",
    [((1,), lambda x, y: (x >= 0) & (y >= 0)), ((2,), lambda x, y: (x <= 0) & (y >= 0)),
     ((1, 2), lambda x, y: y >= 0), ((3, 4), lambda x, y: y <= 0)],
)
def test_targets_stay_in_their_quadrants(quadrants, ok):
    env = gym.make(ID, quadrants=quadrants)
    targets = np.array([env.reset(seed=s)[0][:2] for s in range(300)])
    assert ok(targets[:, 0], targets[:, 1]).all()
    assert (np.abs(targets) <= 0.27 + 1e-6).all()
    if quadrants == (1, 2):  # both quadrants are actually visited
        assert (targets[:, 0] > 0).mean() > 0.3 and (targets[:, 0] < 0).mean() > 0.3
    # the observation's target matches the simulator's target
    env.reset(seed=0)
    obs = env.unwrapped.robot.calc_state()
    np.testing.assert_allclose(obs[:2], env.unwrapped.target_position())


def test_spaces_and_episode_length_match_table_1():
    env = gym.make(ID, quadrants=(1,))
    assert env.observation_space.shape == (9,) and env.action_space.shape == (2,)
    env.reset(seed=0)
    steps, done = 0, False
    while not done:
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        steps, done = steps + 1, term or trunc
    assert steps == 150


def test_same_seed_same_target():
    env = gym.make(ID, quadrants=(1, 2))
    assert np.array_equal(env.reset(seed=5)[0], env.reset(seed=5)[0])


@pytest.mark.parametrize("bad", [(5,), (), (1, 1), (0,)])
def test_invalid_quadrants_raise(bad):
    with pytest.raises(ValueError, match="quadrants must be distinct values among 1, 2, 3, 4"):
        gym.make(ID, quadrants=bad)


def test_headless_render_and_check_env():
    env = gym.make(ID, quadrants=(1,), render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (360, 480, 3) and frame.dtype == np.uint8 and frame.std() > 0
    check_env(gym.make(ID, quadrants=(2,)).unwrapped, skip_render_check=True)


def test_pybullet_prints_nothing_on_import_and_connect():
    """No "pybullet build time" on import, no "argv[0]=" per client: clean notebook outputs."""
    import subprocess
    import sys

    code = ("import gymnasium as gym, renaissance.envs\n"
            "for _ in range(2):\n"
            "    env = gym.make('renaissance/ReacherQuadrants-v0', quadrants=(1,)); env.reset(seed=0); env.close()\n"
            "print('done')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout == "done\n", out.stdout
    assert "pybullet build time" not in out.stderr and "argv" not in out.stderr, out.stderr



def test_envs_made_in_many_threads_at_once_leave_stdout_where_it_was():
    """Connecting silences fd 1 around pybullet's "argv[0]=": threads that connect at once must not
    restore each other's /dev/null (a thread-pool sweep once lost the process's stdout so)."""
    import subprocess
    import sys

    code = ("import gymnasium as gym, renaissance.envs\n"
            "from concurrent.futures import ThreadPoolExecutor\n"
            "def make(i):\n"
            "    for _ in range(20):\n"
            "        gym.make('renaissance/ReacherQuadrants-v0', quadrants=(1,)).reset(seed=i)\n"
            "with ThreadPoolExecutor(8) as ex:\n"
            "    list(ex.map(make, range(8)))\n"
            "print('done')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout == "done\n", out.stdout

def test_target_mark_lands_on_the_rendered_target():
    from renaissance.analysis.render import domain_picture

    for seed in (0, 1, 2):
        pic = domain_picture(ID, {"quadrants": (1, 2)}, resets=1, seed=seed)
        image, (col, row) = pic.images[0].astype(int), pic.marks[0][0]
        red = (image[..., 0] > 180) & (image[..., 1] < 90) & (image[..., 2] < 90)  # the target's rgba 0.9 0.2 0.2
        rows, cols = np.nonzero(red)
        assert len(rows) > 3, "target not visible"
        assert abs(rows.mean() - row) < 3 and abs(cols.mean() - col) < 3


def test_a_collected_copy_of_an_env_leaves_other_envs_connected():
    """gymnasium's env checker and SB3 copies deep-copy envs: the copy must not disconnect anyone."""
    import copy
    import gc

    env = gym.make(ID, quadrants=(1,))
    env.reset(seed=0)
    clone = copy.deepcopy(env)
    env.close()  # frees the client id ...
    other = gym.make(ID, quadrants=(2,), render_mode="rgb_array")
    other.reset(seed=0)  # ... which the next env may get again
    del clone
    gc.collect()
    assert other.render().shape == (360, 480, 3)  # still connected
    other.step(other.action_space.sample())


def test_renders_survive_the_first_env_of_the_session_closing():
    """pybullet's debug camera fails for every client once client 0 is gone; renders must not need it."""
    import subprocess
    import sys

    code = ("import gymnasium as gym, renaissance.envs\n"
            "first = gym.make('renaissance/ReacherQuadrants-v0', quadrants=(1,)); first.reset(seed=0); first.close()\n"
            "for env_id in ('renaissance/ReacherQuadrants-v0', 'renaissance/Walker2DPower-v0'):\n"
            "    env = gym.make(env_id, render_mode='rgb_array'); env.reset(seed=0)\n"
            "    assert env.render().std() > 0\n"
            "print('rendered')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == "rendered", out.stderr[-500:]


def test_the_client_keeps_its_bound_functions_until_it_disconnects():
    import functools

    env = gym.make(ID, quadrants=(1,))
    env.reset(seed=0)
    env.step(env.action_space.sample())
    client = env.unwrapped._p
    kept = {k: v for k, v in vars(client).items() if isinstance(v, functools.partial)}
    assert "stepSimulation" in kept and "getJointStates" in kept
    assert all(f.keywords == {"physicsClientId": client._client} for f in kept.values())
    env.close()
    assert not any(isinstance(v, functools.partial) for v in vars(client).values())


def test_the_reach_radius_is_the_straight_arm_and_many_targets_lie_beyond_it():
    from renaissance.envs.reacher import reach_radius, target_distances

    radius = reach_radius()
    assert radius == pytest.approx(0.21, abs=1e-6)  # two links, 0.1 m and 0.11 m to the fingertip
    d = target_distances((1,), 200, seed=0)
    assert d.shape == (200,) and (d <= 0.27 * np.sqrt(2) + 1e-9).all()
    assert 0.3 < np.mean(d > radius) < 0.7  # a quarter disc of 0.21 in a square of 0.27: about half
