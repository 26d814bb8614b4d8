"""Joint-motion and reach profiles: cached next to a seed's jobs, keys kept in order; the reach
profile tells a policy that reaches from one that pushes at the action bounds."""
import numpy as np

from renaissance.envs.fetch import TowardGoal
from renaissance.paper import configs, kinematics
from renaissance.rl.taskconfig import kw
from renaissance.sweeps.folder import SweepFolder


def test_seed_motion_is_cached_and_keeps_the_joints_action_order(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    calls = []
    order = ("bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot")  # not alphabetical

    def fake_motion(model, env_id, env_kwargs, episodes, seed, stats=None):
        calls.append(seed)
        return {j: float(i + seed % 7) for i, j in enumerate(order)}

    monkeypatch.setattr(SweepFolder, "model", lambda run, seed, name: (None, None))
    monkeypatch.setattr(kinematics, "joint_motion", fake_motion)
    config = configs.section_config("halfcheetah", "smoke")
    first = kinematics.seed_motion(config, "smoke", 0)
    again = kinematics.seed_motion(config, "smoke", 0)
    assert len(calls) == 7  # two parents and five arms, once: the second call reads the cache
    assert again == first and all(tuple(p) == order for p in again.values())
    assert list(again) == ["parent 1", "parent 2", "new", "fused", "original 1", "original 2", "naive averaging"]


class _Scripted:
    """A stand-in for a PPO model: ``predict`` maps a FetchReach observation to an action."""

    def __init__(self, act):
        self.act = act

    def predict(self, obs, deterministic=True):
        return self.act(obs), None


def test_reach_profile_tells_a_reaching_policy_from_one_pushing_at_the_bounds():
    config = configs.section_config("fetchreach", "smoke")
    new = kw(config.new_kwargs)
    reaching = kinematics.reach_profile(TowardGoal(), config.env_id, new, 3, 7)
    pushing = kinematics.reach_profile(_Scripted(lambda obs: np.array([1.0, -1.0, 1.0, 1.0], np.float32)),
                                       config.env_id, new, 3, 7)
    assert tuple(reaching) == kinematics.REACH_MEASURES
    assert reaching["success"] == 1.0 and reaching["final distance"] < 0.05
    assert reaching["closest distance"] <= reaching["final distance"] + 1e-9
    assert reaching["saturated"] < 0.5  # the gripper action is 0 and the arm slows near the goal
    assert pushing["saturated"] == 1.0 and pushing["success"] == 0.0
    assert pushing["travel"] > 0.3 and pushing["final distance"] > 0.2


def test_seed_reach_is_cached_per_seed(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    calls = []

    def fake_reach(model, env_id, env_kwargs, episodes, seed, stats=None):
        calls.append((seed, episodes))
        return {m: float(i * seed) for i, m in enumerate(kinematics.REACH_MEASURES)}

    monkeypatch.setattr(SweepFolder, "model", lambda run, seed, name: (None, None))
    monkeypatch.setattr(kinematics, "reach_profile", fake_reach)
    config = configs.section_config("fetchreach", "smoke")
    first = kinematics.seed_reach(config, "smoke", 1)
    assert kinematics.seed_reach(config, "smoke", 1) == first and len(calls) == 7
    assert {e for _, e in calls} == {config.eval_episodes}  # every evaluation episode, not two
    assert all(tuple(p) == kinematics.REACH_MEASURES for p in first.values())
    assert kinematics.seed_reach(config, "smoke", 2) != first  # another seed, its own file


def test_the_scripted_controller_reaches_every_domain():
    config = configs.section_config("fetchreach", "smoke")
    profiles = kinematics.scripted_reach(config, episodes=3)
    assert list(profiles) == ["parent 1", "parent 2", "new domain"]
    assert all(p["success"] == 1.0 for p in profiles.values())
