"""Each section's config holds the paper's values; the scale switch and the task names work."""
import pytest

from renaissance.envs.locomotion import HALFCHEETAH_JOINTS
from renaissance.paper import configs
from renaissance.rl import tasks
from renaissance.rl.taskconfig import kw


def coefs(kwargs):
    return dict(kw(kwargs)["power_coefs"])


def test_walker2d_config_is_the_papers():
    c = configs.Walker2dConfig()
    assert coefs(c.parent_kwargs[0]) == {"foot_joint": 40.0, "foot_left_joint": 10.0}
    assert coefs(c.parent_kwargs[1]) == {"foot_joint": 20.0, "foot_left_joint": 25.0}
    assert coefs(c.new_kwargs) == {"foot_joint": 30.0, "foot_left_joint": 30.0}
    assert (c.parent_steps, c.retrain_steps, c.eval_episodes, c.threshold) == (500_000, 500_000, 10, 1000.0)


def test_halfcheetah_config_follows_the_papers_words():
    c = configs.HalfCheetahConfig()
    p1, p2, new = coefs(c.parent_kwargs[0]), coefs(c.parent_kwargs[1]), coefs(c.new_kwargs)
    assert new == HALFCHEETAH_JOINTS  # "neutral power for all joints": the simulator's own
    for joint, stock in HALFCHEETAH_JOINTS.items():
        leg = "thigh" in joint or "shin" in joint
        assert (p1[joint] > stock) == leg and (p2[joint] < stock) == leg  # greater legs, reduced feet; the opposite
        assert p1[joint] == pytest.approx(stock * (4 / 3 if leg else 2 / 3))
    assert (c.parent_steps, c.retrain_steps, c.eval_episodes) == (500_000, 500_000, 10)



def test_the_milder_halfcheetah_reading_halves_every_change_under_its_own_key():
    mild, ours = configs.halfcheetah_milder(), configs.HalfCheetahConfig()
    for parent, (up, down) in zip(mild.parent_kwargs, ((7 / 6, 5 / 6), (5 / 6, 7 / 6))):
        for joint, value in coefs(parent).items():
            leg = "thigh" in joint or "shin" in joint
            assert value == pytest.approx(HALFCHEETAH_JOINTS[joint] * (up if leg else down))
    assert mild.new_kwargs == ours.new_kwargs and mild.name == ours.name == "halfcheetah"
    assert len({mild.key(), ours.key(), configs.section_config(mild, protocol="published").key()}) == 3
    published = configs.section_config(mild, protocol="published")  # the paper's episode end joins the milder parents
    assert all(dict(kw(p))["episode_end"] == "pybulletgym" for p in published.parent_kwargs)
    assert tasks.load_config("renaissance.paper.configs:halfcheetah_milder").key() == mild.key()

def test_task_names_and_errors():
    assert set(tasks.TASKS) >= {"reacher", "walker2d", "halfcheetah"}
    assert configs.section_config("walker2d", "smoke", trainer="population").trainer == "population"
    assert configs.section_config("walker2d", "smoke").parent_steps == tasks.SMOKE["parent_steps"]
    with pytest.raises(ValueError, match="unknown task 'hopper': expected one of"):
        configs.section_config("hopper")


def test_the_reacher_cache_key_never_moves():
    """The committed Reacher results live under this key: a change here orphans them (it moved once,
    when ``threshold`` left the key: tools/migrate_cache_keys.py)."""
    assert configs.ReacherConfig().key() == "a95dba6177df"


def test_sections_after_the_reacher_check_use_the_population_trainer():
    assert configs.ReacherConfig().trainer == "sb3"  # its committed results are SB3's loop
    for name in ("walker2d", "halfcheetah", "fetchreach"):
        assert configs.section_config(name).trainer == configs.LATER_SECTIONS_TRAINER == "population"


def test_a_task_of_ones_own_registers_and_runs_from_the_command_line(tmp_path, monkeypatch, capsys):
    import dataclasses
    import sys

    from renaissance.__main__ import main
    from renaissance.rl.training import PPOConfig

    (tmp_path / "my_tasks.py").write_text(
        "import dataclasses\nfrom renaissance.paper import configs\nfrom renaissance.rl.training import PPOConfig\n"
        "MINE = dataclasses.replace(configs.ReacherConfig(), name='my-reacher', parent_steps=128, retrain_steps=128,\n"
        "    eval_episodes=1, curve_every=64, seeds=(0,), ppo=PPOConfig(n_steps=64, batch_size=32, n_epochs=1))\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path / "data"))
    assert main(["sweep", "--config", "my_tasks:MINE", "--scale", "smoke"]) == 0
    out = capsys.readouterr().out
    assert "my-reacher (smoke): 1/1 seeds complete, in " in out and str(tmp_path / "data") in out
    assert main(["sweep", "--config", "my_tasks:NOPE"]) == 2
    assert "--config my_tasks:NOPE" in capsys.readouterr().err
    assert main(["sweep", "reacher", "--config", "my_tasks:MINE"]) == 2
    mine = dataclasses.replace(configs.ReacherConfig(), name="mine-registered", ppo=PPOConfig(n_steps=64))
    tasks.register_task(mine)
    try:
        assert configs.section_config("mine-registered", "smoke").parent_steps == tasks.SMOKE["parent_steps"]
        with pytest.raises(ValueError, match="exists already"):
            tasks.register_task(mine)
    finally:
        del tasks.TASKS["mine-registered"]
    del sys.modules["my_tasks"]


def test_help_shows_every_fields_docstring():
    from renaissance.rl.taskconfig import TaskConfig
    from renaissance.rl.training import PPOConfig

    for cls in (TaskConfig, PPOConfig, configs.ReacherConfig, configs.FetchReachConfig):
        doc = cls.__doc__
        assert "Fields:" in doc
    assert "parent_steps = 500000\n        PPO steps per parent (paper: 500k)" in TaskConfig.__doc__
    assert "equivalence_margin" in configs.FetchReachConfig.__doc__ and "one step in 50" in configs.FetchReachConfig.__doc__
    assert "n_steps = 2048\n        environment steps per rollout" in PPOConfig.__doc__
