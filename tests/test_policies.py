"""SB3 adapter: exact invariances, normalisation folding, zips and the command line."""
import copy
import zipfile

import numpy as np
import pytest
import torch
from stable_baselines3 import A2C, PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from renaissance.__main__ import main
from renaissance.fusion.observations import ObsStats, fold_normalization, merge_stats, unfold_normalization
from renaissance.fusion.policies import (
    actor_layers,
    actor_transport_maps,
    critic_layers,
    fuse_policies,
    load_ppo_zip,
    set_actor,
    set_critic,
)
from renaissance.rl import episodes

ENV = "renaissance/ReacherQuadrants-v0"


def make_env(quadrants=(1,)):
    return episodes.make_env(ENV, {"quadrants": quadrants})


def ppo(seed, env=None):
    return PPO("MlpPolicy", env or make_env(), seed=seed, n_steps=64, batch_size=32, n_epochs=1, device="cpu")


def randomize(model, seed):
    """Non-trivial parameters everywhere (SB3 zero-inits some biases)."""
    g = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for p in model.policy.parameters():
            p.copy_(torch.randn(p.shape, generator=g) * 0.5)
    return model


def permute_hidden(layers, seed):
    """Same function, hidden neurons shuffled (layers: list of (W, b))."""
    g = torch.Generator().manual_seed(seed)
    out = [(w.clone(), b.clone()) for w, b in layers]
    for k in range(len(out) - 1):
        perm = torch.randperm(out[k][0].shape[0], generator=g)
        out[k] = (out[k][0][perm], out[k][1][perm])
        out[k + 1] = (out[k + 1][0][:, perm], out[k + 1][1])
    return out


def permuted_copy(model, seed=7):
    other = copy.deepcopy(model)
    set_actor(other, permute_hidden(actor_layers(model), seed))
    set_critic(other, permute_hidden(critic_layers(model), seed + 1))
    return other


def outputs(model, obs):
    with torch.no_grad():
        t = torch.as_tensor(obs)
        actions = model.policy.get_distribution(t).distribution.mean
        values = model.policy.predict_values(t)
    return actions, values


OBS = np.random.default_rng(0).normal(size=(32, 9)).astype(np.float32)


def test_ot_fusing_a_policy_with_its_permuted_copy_keeps_actions_and_values():
    model = randomize(ppo(0), 1)
    shuffled = permuted_copy(model)
    a0, v0 = outputs(model, OBS)
    a1, v1 = outputs(shuffled, OBS)
    torch.testing.assert_close(a1, a0)  # the copy is the same policy ...
    assert not torch.equal(actor_layers(shuffled)[0][0], actor_layers(model)[0][0])  # ... with other indices
    fused = fuse_policies([model, shuffled], method="ot")
    assert isinstance(fused, PPO) and fused.get_vec_normalize_env() is None
    a, v = outputs(fused, OBS)
    torch.testing.assert_close(a, a0)
    torch.testing.assert_close(v, v0)
    naive = fuse_policies([model, shuffled], method="average")
    assert (outputs(naive, OBS)[0] - a0).abs().max() > 1e-2


def test_actor_transport_maps_are_the_maps_fusion_undoes():
    from renaissance.fusion.transport import neurons_moved

    parent = randomize(ppo(0), 1)
    twin = permuted_copy(parent)
    [maps] = actor_transport_maps([parent, twin])
    assert neurons_moved(maps) == [int((p != torch.arange(64)).sum()) for p in _perms(7)]
    w = actor_layers(twin)[0][0]
    assert torch.allclose(maps[0].float() @ w, actor_layers(parent)[0][0])  # the map puts twin's neurons back
    assert neurons_moved(actor_transport_maps([parent, parent], align_output=True)[0]) == [0, 0, 0]


def _perms(seed):
    """The hidden permutations ``permute_hidden(..., seed)`` draws."""
    g = torch.Generator().manual_seed(seed)
    return [torch.randperm(64, generator=g) for _ in range(2)]


def test_parents_can_be_given_as_zip_paths(tmp_path):
    model = randomize(ppo(0), 1)
    shuffled = permuted_copy(model)
    model.save(tmp_path / "a.zip")
    shuffled.save(tmp_path / "b")  # SB3 appends ".zip"
    fused = fuse_policies([tmp_path / "a.zip", str(tmp_path / "b")], method="ot")
    torch.testing.assert_close(outputs(fused, OBS)[0], outputs(model, OBS)[0])
    with pytest.raises(ValueError, match="no such PPO zip"):
        fuse_policies([tmp_path / "a.zip", tmp_path / "missing.zip"])


def test_log_std_is_averaged_with_weights():
    a, b = randomize(ppo(0), 1), randomize(ppo(0), 2)
    fused = fuse_policies([a, b], method="average", weights=[0.25, 0.75])
    torch.testing.assert_close(fused.policy.log_std, 0.25 * a.policy.log_std + 0.75 * b.policy.log_std)


def stats(seed, dim=9):
    rng = np.random.default_rng(seed)
    return ObsStats(rng.normal(size=dim), rng.uniform(0.1, 4.0, size=dim), float(rng.integers(100, 1000)))


def test_fold_normalization_is_exact():
    model = randomize(ppo(0), 3)
    layers = actor_layers(model)
    st = stats(0)
    raw = torch.as_tensor(OBS, dtype=torch.float64)
    z = (raw - torch.as_tensor(st.mean)) / torch.as_tensor(st.std)  # |z| < clip_obs here
    w, b = layers[0]
    folded = fold_normalization(layers, st)
    torch.testing.assert_close(raw @ folded[0][0].double().T + folded[0][1].double(),
                               z @ w.double().T + b.double(), rtol=1e-5, atol=1e-5)
    back = unfold_normalization(folded, st)
    torch.testing.assert_close(back[0][0], w)
    torch.testing.assert_close(back[0][1], b)


def as_vecnormalize(st):
    venv = VecNormalize(DummyVecEnv([make_env]), norm_reward=False)
    venv.obs_rms.mean, venv.obs_rms.var, venv.obs_rms.count = st.mean, st.var, st.count
    return venv


def test_fusion_under_different_normalizations_keeps_actions_in_raw_space():
    """Parent B = parent A's function, but read through other statistics and shuffled: the
    fused model, fed observations normalised by the merged statistics, acts exactly as A."""
    a = randomize(ppo(0), 4)
    sa, sb = stats(1), stats(2)
    b = copy.deepcopy(a)
    set_actor(b, permute_hidden(unfold_normalization(fold_normalization(actor_layers(a), sa), sb), 9))
    set_critic(b, permute_hidden(unfold_normalization(fold_normalization(critic_layers(a), sa), sb), 10))
    fused = fuse_policies([a, b], method="ot", normalizers=[as_vecnormalize(sa), as_vecnormalize(sb)],
                          env=make_env((1, 2)))
    venv = fused.get_vec_normalize_env()  # the merged statistics live where SB3 users look for them
    merged = ObsStats.of(venv)
    assert not venv.norm_reward and venv.clip_obs == sa.clip_obs
    expected_merge = merge_stats([sa, sb])
    np.testing.assert_allclose(merged.mean, expected_merge.mean)
    assert merged.count == sa.count + sb.count
    raw = OBS * 0.5
    act_a, val_a = outputs(a, episodes.normalize_obs(raw, sa))
    act_f, val_f = outputs(fused, episodes.normalize_obs(raw, merged))
    torch.testing.assert_close(act_f, act_a, rtol=1e-4, atol=1e-4)
    torch.testing.assert_close(val_f, val_a, rtol=1e-4, atol=1e-4)


def test_fused_zip_loads_and_learns(tmp_path):
    a, b = ppo(0), ppo(1)
    fused = fuse_policies([a, b], method="ot", env=make_env((1, 2)))
    fused.save(tmp_path / "fused.zip")
    loaded = load_ppo_zip(tmp_path / "fused.zip", env=make_env((1, 2)))
    torch.testing.assert_close(actor_layers(loaded)[0][0], actor_layers(fused)[0][0])
    loaded.learn(64)
    assert loaded.num_timesteps == 64


def test_actor_only_variant_fuses_only_actor_weights():
    a, b = randomize(ppo(0), 5), randomize(ppo(1), 6)
    full = fuse_policies([a, b], method="ot")
    only = fuse_policies([a, b], method="ot", actor_only=True, seed=3, bias_in_cost=True)
    for (w, bias), (wf, bf) in zip(actor_layers(only), actor_layers(full)):
        torch.testing.assert_close(w, wf)
        assert not torch.allclose(bias, bf)  # biases stay at their fresh initialisation
    # by default, as the author's notebook, the neurons are matched on their weight matrices alone
    notebook = fuse_policies([a, b], method="ot", actor_only=True, seed=3)
    from renaissance.fusion.transport import fuse

    expected = fuse([actor_layers(a), actor_layers(b)], bias_in_cost=False, activation=torch.tanh)
    for (w, _), (we, _) in zip(actor_layers(notebook), expected):
        torch.testing.assert_close(w, we)
    assert not torch.allclose(critic_layers(only)[0][0], critic_layers(full)[0][0])
    assert torch.equal(only.policy.log_std, torch.zeros(2))  # SB3's fresh log_std


def test_errors_on_mismatched_parents():
    with pytest.raises(ValueError, match="at least two"):
        fuse_policies([ppo(0)])
    import gymnasium as gym

    other = PPO("MlpPolicy", gym.make("Pendulum-v1"), device="cpu")
    with pytest.raises(ValueError, match="different observation spaces"):
        fuse_policies([ppo(0), other])
    narrow = PPO("MlpPolicy", make_env(), policy_kwargs={"net_arch": [32, 32]}, device="cpu")
    with pytest.raises(ValueError, match="different architectures"):
        fuse_policies([ppo(0), narrow], method="average")
    with pytest.raises(ValueError, match="expected a stable-baselines3 PPO"):
        fuse_policies([ppo(0), A2C("MlpPolicy", make_env(), device="cpu")])


def test_cli_fuses_zips_and_never_overwrites(tmp_path, capsys):
    for i in (1, 2):
        randomize(ppo(i), i).save(tmp_path / f"p{i}.zip")
    out = tmp_path / "fused.zip"
    args = [str(tmp_path / "p1.zip"), str(tmp_path / "p2.zip"), "--method", "ot", "--out", str(out)]
    assert main(["fuse", *args]) == 0
    printed = capsys.readouterr().out
    assert "fused 2 PPO parents with method=ot" in printed and "(64, 9) -> (64, 64) -> (2, 64)" in printed
    fused = load_ppo_zip(out)
    expected = fuse_policies([load_ppo_zip(tmp_path / "p1.zip"), load_ppo_zip(tmp_path / "p2.zip")])
    torch.testing.assert_close(actor_layers(fused)[1][0], actor_layers(expected)[1][0])
    before = out.read_bytes()
    assert main(["fuse", *args]) == 2
    assert "exists; pass --force" in capsys.readouterr().err
    assert out.read_bytes() == before


def test_cli_vecnormalize_round_trip(tmp_path, capsys):
    for i in (1, 2):
        randomize(ppo(i), i).save(tmp_path / f"p{i}.zip")
        as_vecnormalize(stats(i)).save(tmp_path / f"v{i}.pkl")
    assert main(["fuse", str(tmp_path / "p1.zip"), str(tmp_path / "p2.zip"), "--out", str(tmp_path / "f.zip"),
                 "--vecnormalize", str(tmp_path / "v1.pkl"), str(tmp_path / "v2.pkl"),
                 "--out-vecnormalize", str(tmp_path / "f.pkl")]) == 0
    merged = VecNormalize.load(str(tmp_path / "f.pkl"), DummyVecEnv([make_env]))
    np.testing.assert_allclose(merged.obs_rms.mean, merge_stats([stats(1), stats(2)]).mean)
    assert "pooled over" in capsys.readouterr().out


def test_cli_rejects_non_models(tmp_path, capsys):
    (tmp_path / "notes.zip").write_text("hello")
    ppo(0).save(tmp_path / "ok.zip")
    A2C("MlpPolicy", make_env(), device="cpu").save(tmp_path / "a2c.zip")
    assert main(["fuse", str(tmp_path / "ok.zip"), str(tmp_path / "notes.zip"), "--out", str(tmp_path / "f.zip")]) == 2
    assert "not an SB3 model zip" in capsys.readouterr().err
    assert main(["fuse", str(tmp_path / "ok.zip"), str(tmp_path / "a2c.zip"), "--out", str(tmp_path / "f.zip")]) == 2
    assert "not a PPO model" in capsys.readouterr().err
    assert not (tmp_path / "f.zip").exists()


def test_fused_model_given_a_vecnormalize_env_updates_it_in_place():
    a, b = randomize(ppo(0), 1), randomize(ppo(1), 2)
    env = VecNormalize(DummyVecEnv([make_env]), norm_reward=False)
    fused = fuse_policies([a, b], normalizers=[stats(1), stats(2)], env=env)
    assert fused.get_vec_normalize_env() is env
    np.testing.assert_allclose(env.obs_rms.mean, merge_stats([stats(1), stats(2)]).mean)
    fused.learn(64)  # ready to learn as returned


def test_api_rejects_non_finite_parents_and_mismatched_statistics():
    a, b = ppo(0), ppo(1)
    with torch.no_grad():
        b.policy.log_std[0] = float("nan")
    with pytest.raises(ValueError, match="^b.zip: parameter log_std contains NaN or infinite values$"):
        fuse_policies([a, b], names=["a.zip", "b.zip"])
    with pytest.raises(ValueError, match=r"parent 2: normalisation statistics have shape \(5,\) but the model observes \(9,\)"):
        fuse_policies([a, ppo(2)], normalizers=[stats(1), stats(2, dim=5)])
    bad = stats(3)
    bad.var[0] = float("inf")
    with pytest.raises(ValueError, match="parent 1: normalisation statistics contain NaN or infinite values"):
        fuse_policies([a, ppo(2)], normalizers=[bad, stats(2)])
    with pytest.raises(ValueError, match="either every parent or none"):
        fuse_policies([a, ppo(2)], normalizers=[stats(1), None])
    with pytest.raises(ValueError, match="parent 2: not a VecNormalize"):
        fuse_policies([a, ppo(2)], normalizers=[stats(1), {"mean": 0}])


# --- the command line on bad input: one line naming the file, exit 2, nothing written -----------

@pytest.fixture
def zips(tmp_path):
    for i in (1, 2):
        randomize(ppo(i), i).save(tmp_path / f"p{i}.zip")
        as_vecnormalize(stats(i)).save(tmp_path / f"v{i}.pkl")
    return tmp_path


def fuse_cli(capsys, *args):
    code = main(["fuse", *map(str, args)])
    err = capsys.readouterr().err
    return code, err


def assert_one_line_error(code, err, *fragments):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    for f in fragments:
        assert f in lines[0], lines[0]
    assert "Traceback" not in err and "weights_only" not in err


def files(d):
    return sorted(p.name for p in d.iterdir())


def corrupt_member(src, dst, member):
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for n in zin.namelist():
            zout.writestr(n, b"\x00garbage" * 10 if n == member else zin.read(n))


def test_cli_corrupt_weights(zips, capsys):
    corrupt_member(zips / "p2.zip", zips / "bad.zip", "policy.pth")
    before = files(zips)
    code, err = fuse_cli(capsys, zips / "p1.zip", zips / "bad.zip", "--out", zips / "f.zip")
    assert_one_line_error(code, err, "bad.zip", "corrupt model weights")
    assert files(zips) == before


def test_cli_corrupt_description(zips, capsys):
    corrupt_member(zips / "p2.zip", zips / "bad.zip", "data")
    code, err = fuse_cli(capsys, zips / "p1.zip", zips / "bad.zip", "--out", zips / "f.zip")
    assert_one_line_error(code, err, "bad.zip", "corrupt model description")


def test_cli_vecnormalize_that_is_not_one(zips, capsys):
    import pickle

    (zips / "dict.pkl").write_bytes(pickle.dumps({"mean": [0.0]}))
    (zips / "junk.pkl").write_bytes(b"not a pickle at all")
    for bad, what in (("dict.pkl", "it holds a dict"), ("junk.pkl", "while unpickling")):
        before = files(zips)
        code, err = fuse_cli(capsys, zips / "p1.zip", zips / "p2.zip", "--out", zips / "f.zip",
                             "--vecnormalize", zips / "v1.pkl", zips / bad, "--out-vecnormalize", zips / "f.pkl")
        assert_one_line_error(code, err, bad, "not a VecNormalize pickle", what)
        assert files(zips) == before


def test_cli_statistics_of_another_size(zips, capsys):
    as_vecnormalize_dim5 = VecNormalize(DummyVecEnv([lambda: __import__("gymnasium").make("Pendulum-v1")]))
    as_vecnormalize_dim5.save(zips / "v5.pkl")
    code, err = fuse_cli(capsys, zips / "p1.zip", zips / "p2.zip", "--out", zips / "f.zip",
                         "--vecnormalize", zips / "v1.pkl", zips / "v5.pkl", "--out-vecnormalize", zips / "f.pkl")
    assert_one_line_error(code, err, "v5.pkl", "p2.zip", "shape (3,) but the model observes (9,)")


def test_cli_nan_log_std(zips, capsys):
    m = load_ppo_zip(zips / "p2.zip")
    with torch.no_grad():
        m.policy.log_std[1] = float("inf")
    m.save(zips / "nan.zip")
    code, err = fuse_cli(capsys, zips / "p1.zip", zips / "nan.zip", "--out", zips / "f.zip")
    assert_one_line_error(code, err, "nan.zip", "log_std contains NaN or infinite values")
    assert not (zips / "f.zip").exists()


def test_cli_out_stem_respects_existing_zip(zips, capsys):
    (zips / "fused.zip").write_bytes(b"keep me")
    code, err = fuse_cli(capsys, zips / "p1.zip", zips / "p2.zip", "--out", zips / "fused")
    assert_one_line_error(code, err, "fused.zip", "exists; pass --force")
    assert (zips / "fused.zip").read_bytes() == b"keep me"
    assert fuse_cli(capsys, zips / "p1.zip", zips / "p2.zip", "--out", zips / "fused", "--force")[0] == 0
    load_ppo_zip(zips / "fused.zip")


def test_cli_missing_output_folders_write_nothing(zips, capsys):
    before = files(zips)
    code, err = fuse_cli(capsys, zips / "p1.zip", zips / "p2.zip", "--out", zips / "f.zip",
                         "--vecnormalize", zips / "v1.pkl", zips / "v2.pkl",
                         "--out-vecnormalize", zips / "missing" / "f.pkl")
    assert_one_line_error(code, err, "missing", "does not exist")
    assert files(zips) == before  # the zip was not written first
    code, err = fuse_cli(capsys, zips / "p1.zip", zips / "p2.zip", "--out", zips / "nowhere" / "f.zip")
    assert_one_line_error(code, err, "nowhere", "--out does not create folders")
    assert files(zips) == before


def test_cli_same_path_twice_and_inputs_as_outputs(zips, capsys):
    code, err = fuse_cli(capsys, zips / "p1.zip", zips / "p2.zip", "--out", zips / "f.zip",
                         "--vecnormalize", zips / "v1.pkl", zips / "v2.pkl", "--out-vecnormalize", zips / "f.zip")
    assert_one_line_error(code, err, "f.zip", "are the same file")
    before = (zips / "p1.zip").read_bytes()
    code, err = fuse_cli(capsys, zips / "p1.zip", zips / "p2.zip", "--out", zips / "p1.zip", "--force")
    assert_one_line_error(code, err, "p1.zip", "would overwrite an input file")
    assert (zips / "p1.zip").read_bytes() == before


def test_cli_writes_both_outputs_without_temporaries(zips, capsys):
    code, _ = fuse_cli(capsys, zips / "p1.zip", zips / "p2.zip", "--out", zips / "f.zip",
                       "--vecnormalize", zips / "v1.pkl", zips / "v2.pkl", "--out-vecnormalize", zips / "f.pkl")
    assert code == 0
    assert not [n for n in files(zips) if n.endswith(".tmp")]
    assert {"f.zip", "f.pkl"} <= set(files(zips))


def test_cli_fuses_parents_of_unequal_widths_into_the_first_ones(tmp_path, capsys):
    narrow = randomize(ppo(0), 1)
    wide = randomize(PPO("MlpPolicy", make_env(), policy_kwargs={"net_arch": [128, 128]}, seed=1, device="cpu"), 2)
    narrow.save(tmp_path / "n.zip")
    wide.save(tmp_path / "w.zip")
    assert main(["fuse", str(tmp_path / "n.zip"), str(tmp_path / "w.zip"), "--out", str(tmp_path / "f.zip")]) == 0
    assert "(64, 9) -> (64, 64) -> (2, 64)" in capsys.readouterr().out
    fused = load_ppo_zip(tmp_path / "f.zip")
    assert [w.shape for w, _ in critic_layers(fused)] == [(64, 9), (64, 64), (1, 64)]
    code = main(["fuse", str(tmp_path / "n.zip"), str(tmp_path / "w.zip"), "--method", "average",
                 "--out", str(tmp_path / "g.zip")])
    assert code == 2 and "different architectures" in capsys.readouterr().err
    deep = PPO("MlpPolicy", make_env(), policy_kwargs={"net_arch": [64, 64, 64]}, device="cpu")
    with pytest.raises(ValueError, match="different architectures"):
        fuse_policies([narrow, deep])


def test_one_shot_options_reach_the_policy_fusion():
    model = randomize(ppo(0), 11)
    shuffled = permuted_copy(model)
    raw = OBS * 0.5
    fused = fuse_policies([model, shuffled], match="activations", inputs=raw, correct=True)
    a0, v0 = outputs(model, raw)
    a, v = outputs(fused, raw)
    torch.testing.assert_close(a, a0, rtol=1e-4, atol=1e-4)
    torch.testing.assert_close(v, v0, rtol=1e-4, atol=1e-4)
    other = randomize(ppo(1), 12)
    assert not torch.allclose(outputs(fuse_policies([model, other], inputs=raw, correct=True), raw)[0],
                              outputs(fuse_policies([model, other]), raw)[0])


# --- Dict observations (MultiInputPolicy, as FetchReach's) --------------------------------------

class DictEnv(__import__("gymnasium").Env):
    """A goal-style Dict observation (keys in FetchReach's order) and a Box action."""

    def __init__(self, sizes=(("achieved_goal", 3), ("desired_goal", 3), ("observation", 4))):
        from gymnasium import spaces as sp

        self.observation_space = sp.Dict({k: sp.Box(-5, 5, (n,)) for k, n in sizes})
        self.action_space = sp.Box(-1, 1, (2,))

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        return self.observation_space.sample(), {}

    def step(self, action):
        return self.observation_space.sample(), 0.0, False, False, {}


def dict_ppo(seed, sizes=None):
    env = DictEnv() if sizes is None else DictEnv(sizes)
    return randomize(PPO("MultiInputPolicy", env, seed=seed, n_steps=64, batch_size=32, device="cpu"), seed + 50)


DICT_OBS = {k: np.random.default_rng(3).normal(size=(16, n)).astype(np.float32)
            for k, n in (("achieved_goal", 3), ("desired_goal", 3), ("observation", 4))}


def dict_outputs(model, obs):
    with torch.no_grad():
        t = {k: torch.as_tensor(v) for k, v in obs.items()}
        return model.policy.get_distribution(t).distribution.mean, model.policy.predict_values(t)


def test_multi_input_policy_permuted_copy_fuses_back():
    model = dict_ppo(0)
    fused = fuse_policies([model, permuted_copy(model)])
    for got, want in zip(dict_outputs(fused, DICT_OBS), dict_outputs(model, DICT_OBS)):
        torch.testing.assert_close(got, want)


def dict_vecnormalize(seed):
    venv = VecNormalize(DummyVecEnv([DictEnv]), norm_reward=False)
    rng = np.random.default_rng(seed)
    for k, rms in venv.obs_rms.items():
        rms.mean, rms.var, rms.count = rng.normal(size=rms.mean.shape), rng.uniform(0.2, 3, size=rms.var.shape), 500.0
    return venv


def test_multi_input_policy_under_per_key_normalisation_keeps_actions_in_raw_space():
    a = dict_ppo(1)
    va, vb = dict_vecnormalize(1), dict_vecnormalize(2)
    sa, sb = ObsStats.of(va), ObsStats.of(vb)
    assert sa.keys == (("achieved_goal", 3), ("desired_goal", 3), ("observation", 4))
    b = copy.deepcopy(a)
    set_actor(b, permute_hidden(unfold_normalization(fold_normalization(actor_layers(a), sa), sb), 3))
    set_critic(b, permute_hidden(unfold_normalization(fold_normalization(critic_layers(a), sa), sb), 4))
    fused = fuse_policies([a, b], normalizers=[va, vb], env=DummyVecEnv([DictEnv]))
    merged = fused.get_vec_normalize_env()
    assert set(merged.obs_rms) == {"achieved_goal", "desired_goal", "observation"}
    stats = ObsStats.of(merged)
    raw = {k: v * 0.5 for k, v in DICT_OBS.items()}
    for got, want in zip(dict_outputs(fused, episodes.normalize_obs(raw, stats)),
                         dict_outputs(a, episodes.normalize_obs(raw, sa))):
        torch.testing.assert_close(got, want, rtol=1e-4, atol=1e-4)


def test_multi_input_parents_must_share_keys_and_shapes():
    with pytest.raises(ValueError, match="different observation spaces"):
        fuse_policies([dict_ppo(0), dict_ppo(1, sizes=(("achieved_goal", 3), ("goal", 3), ("observation", 4)))])
    with pytest.raises(ValueError, match="different observation spaces"):
        fuse_policies([dict_ppo(0), dict_ppo(1, sizes=(("achieved_goal", 3), ("desired_goal", 3), ("observation", 5)))])
    with pytest.raises(ValueError, match="different observation spaces"):
        fuse_policies([dict_ppo(0), ppo(0)])
    with pytest.raises(ValueError, match="normalisation statistics are for observations"):
        fuse_policies([dict_ppo(0), dict_ppo(1)], normalizers=[stats(1, dim=10), stats(2, dim=10)])


def test_cli_fuses_multi_input_zips_with_dict_vecnormalize(tmp_path, capsys):
    for i in (1, 2):
        dict_ppo(i).save(tmp_path / f"p{i}.zip")
        dict_vecnormalize(i).save(tmp_path / f"v{i}.pkl")
    assert main(["fuse", str(tmp_path / "p1.zip"), str(tmp_path / "p2.zip"), "--out", str(tmp_path / "f.zip"),
                 "--vecnormalize", str(tmp_path / "v1.pkl"), str(tmp_path / "v2.pkl"),
                 "--out-vecnormalize", str(tmp_path / "f.pkl")]) == 0
    merged = VecNormalize.load(str(tmp_path / "f.pkl"), DummyVecEnv([DictEnv]))
    expected = merge_stats([ObsStats.of(dict_vecnormalize(1)), ObsStats.of(dict_vecnormalize(2))])
    np.testing.assert_allclose(ObsStats.of(merged).mean, expected.mean)
    assert "(64, 10) -> (64, 64) -> (2, 64)" in capsys.readouterr().out


def test_dict_observations_flatten_as_the_policy_reads_them_and_fuse_one_shot():
    from renaissance.fusion.observations import flatten_obs

    model = dict_ppo(5)
    flat = flatten_obs(DICT_OBS, model.observation_space)
    with torch.no_grad():
        seen = model.policy.extract_features({k: torch.as_tensor(v) for k, v in DICT_OBS.items()},
                                             model.policy.features_extractor)
    np.testing.assert_array_equal(flat, seen.numpy())  # CombinedExtractor's order and sizes
    np.testing.assert_array_equal(flatten_obs({k: v[0] for k, v in DICT_OBS.items()}, model.observation_space), flat[0])
    fused = fuse_policies([model, permuted_copy(model)], match="activations", inputs=flat, correct=True)
    for got, want in zip(dict_outputs(fused, DICT_OBS), dict_outputs(model, DICT_OBS)):
        torch.testing.assert_close(got, want, rtol=1e-4, atol=1e-4)
    with pytest.raises(ValueError, match="expected a Dict observation with keys"):
        flatten_obs({"observation": DICT_OBS["observation"]}, model.observation_space)
