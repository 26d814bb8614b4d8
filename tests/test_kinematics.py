"""Joint-motion profiles: cached next to a seed's jobs, joints kept in action order."""
from renaissance import kinematics, tasks


def test_seed_motion_is_cached_and_keeps_the_joints_action_order(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    calls = []
    order = ("bthigh", "bshin", "bfoot", "fthigh", "fshin", "ffoot")  # not alphabetical

    def fake_motion(model, env_id, env_kwargs, episodes, seed, stats=None):
        calls.append(seed)
        return {j: float(i + seed % 7) for i, j in enumerate(order)}

    monkeypatch.setattr(kinematics, "load_job_model", lambda task, scale, seed, name: (None, None))
    monkeypatch.setattr(kinematics, "joint_motion", fake_motion)
    config = tasks.task_config("halfcheetah", "smoke")
    first = kinematics.seed_motion(config, "smoke", 0)
    again = kinematics.seed_motion(config, "smoke", 0)
    assert len(calls) == 7  # two parents and five arms, once: the second call reads the cache
    assert again == first and all(tuple(p) == order for p in again.values())
    assert list(again) == ["parent 1", "parent 2", "new", "fused", "original 1", "original 2", "naive averaging"]
