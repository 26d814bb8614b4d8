"""The project's training path is SB3's PPO, bit for bit, and leaves no trace on the model."""
import io
import zipfile

import pytest
import torch

from renaissance.__main__ import main
from renaissance.rl import episodes
from renaissance.rl.training import PPOConfig, exact_speedups, learn, new_ppo

ENV = "renaissance/ReacherQuadrants-v0"
SMALL = PPOConfig(n_steps=256, batch_size=64, n_epochs=3)


def venv(normalize):
    return episodes.make_vec_env(ENV, {"quadrants": (1,)}, seed=3, normalize=normalize)


def zip_members(model):
    buf = io.BytesIO()
    model.save(buf)
    with zipfile.ZipFile(buf) as zf:
        return {n: zf.read(n) for n in zf.namelist()}


@pytest.mark.parametrize("normalize", [False, True], ids=["raw", "vecnormalize"])
def test_project_path_is_bitwise_sb3(normalize):
    plain = new_ppo(SMALL, venv(normalize), seed=11)
    plain.learn(1024)
    ours = new_ppo(SMALL, venv(normalize), seed=11)
    episodes, seconds = learn(ours, 1024)
    assert seconds > 0 and all(t <= 1024 for t, _, _ in episodes)
    for (name, a), b in zip(plain.policy.state_dict().items(), ours.policy.state_dict().values()):
        assert torch.equal(a, b), name
    # the saved zips agree on weights and on Adam's state, i.e. on everything that is maths
    za, zb = zip_members(plain), zip_members(ours)
    assert za["policy.pth"] == zb["policy.pth"]
    assert za["policy.optimizer.pth"] == zb["policy.optimizer.pth"]


def test_exact_speedups_restore_everything_even_on_error():
    model = new_ppo(SMALL, venv(False), seed=0)
    validate = torch.distributions.Distribution._validate_args
    with pytest.raises(RuntimeError, match="boom"):
        with exact_speedups(model):
            assert model.policy.optimizer.param_groups[0]["foreach"] is True
            assert torch.distributions.Distribution._validate_args is False
            assert "forward" in model.policy.__dict__
            raise RuntimeError("boom")
    assert model.policy.optimizer.param_groups[0]["foreach"] is None
    assert torch.distributions.Distribution._validate_args is validate
    assert "forward" not in model.policy.__dict__ and "predict_values" not in model.policy.__dict__
    assert model.policy.optimizer_kwargs == {"eps": 1e-5}  # SB3's PPO eps is untouched


def test_rollout_forwards_run_in_inference_mode_and_training_keeps_autograd():
    model = new_ppo(SMALL, venv(False), seed=0)
    obs = torch.zeros(1, 9)
    with exact_speedups(model):
        with torch.no_grad():
            actions, values, _ = model.policy(obs)
        assert actions.is_inference() and values.is_inference()
        _, log_prob, _ = model.policy.evaluate_actions(obs, torch.zeros(1, 2))
        assert log_prob.requires_grad


def test_bench_command_reports_every_row_and_zero_difference(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "reacher", "--steps", "2048", "--population", "1", "3", "--stock-population", "2",
                 "--separate-population", "3", "--json", str(out)]) == 0
    import json

    report = json.loads(out.read_text())
    assert report["simulator_steps_per_second"] > 0 and report["simulator_in_loop_steps_per_second"] > 0
    assert report["simulator_stock_steps_per_second"] > 0
    # the physics runs inside the simulator row: faster alone, and a share of it
    assert report["physics_steps_per_second"] > report["simulator_steps_per_second"]
    assert 0 < report["physics_share_of_simulator"] < 1
    assert set(report["ppo_steps_per_second"]) == {"sb3_defaults", "project", "population_k1", "population_k3",
                                                   "population_k2_stock_env", "population_k3_separate"}
    assert set(report["lockstep_steps_per_second"]) == {"lockstep_k3"}  # K envs alone (Reacher: one by one)
    assert report["max_abs_param_diff"] == 0.0
    profile = report["population_profile"]["population_k3"]  # where a population step's time goes
    assert set(profile) == {"env", "forward", "update", "other"} and abs(sum(profile.values()) - 1) < 1e-9
    assert min(profile["env"], profile["forward"], profile["update"]) > 0
    printed = capsys.readouterr().out
    assert "PPO: project" in printed and "PPO: population_k3" in printed and "x sim in loop" in printed
    assert "envs alone: lockstep_k3" in printed
    assert "physics alone" in printed and "stock calls" in printed and "of a simulator step" in printed
    assert main(["bench", "reacher", "--steps", "1000"]) == 2
    assert "multiple of the rollout length n_steps=2048" in capsys.readouterr().err
