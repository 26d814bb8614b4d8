"""The paper's own protocol: each field does what it says, and the defaults keep today's results."""
from __future__ import annotations

import dataclasses
from concurrent.futures import ThreadPoolExecutor

import gymnasium as gym
import numpy as np
import ot
import pytest
import torch

import renaissance.envs  # noqa: F401
from renaissance.analysis import section
from renaissance.fusion.transport import align_layers, fuse
from renaissance.paper import configs
from renaissance.paper.configs import ARMS, PARENTS
from renaissance.rl import protocol, tasks
from renaissance.rl.protocol import Artifact
from renaissance.rl.training import PPOConfig
from renaissance.sweeps import jobs, sweep, units

#: The cache keys of the committed results (data/results/<task>/full/<key>): the protocol fields'
#: defaults must leave them where they are.
COMMITTED_KEYS = {"reacher": "a95dba6177df", "walker2d": "596cc2660668", "halfcheetah": "00e67b0fa883",
                  "fetchreach": "3d6674c2ee71"}

TINY = dataclasses.replace(
    configs.ReacherConfig(), parent_steps=128, retrain_steps=128, eval_episodes=1, curve_every=64, seeds=(0,),
    ppo=PPOConfig(n_steps=64, batch_size=32, n_epochs=1),
)


def params(model) -> dict[str, torch.Tensor]:
    return {k: v.detach().clone() for k, v in model.policy.state_dict().items()}


def test_the_defaults_keep_the_committed_cache_keys():
    for name, key in COMMITTED_KEYS.items():
        assert configs.section_config(name, "full").key() == key
    population = dataclasses.replace(configs.section_config("reacher", "full"), trainer="population")
    assert population.key() == "694e339d2cb9"
    for field, value in configs.PUBLISHED_FIELDS.items():  # each field, alone, moves the key
        assert dataclasses.replace(configs.ReacherConfig(), **{field: value}).key() != COMMITTED_KEYS["reacher"]


def test_as_published_sets_every_field_and_the_sections_env_keywords():
    for name in tasks.TASKS:
        c = configs.section_config(name, "full", protocol="published")
        assert all(getattr(c, f) == v for f, v in configs.PUBLISHED_FIELDS.items()) and c.trainer == "population"
    cheetah = configs.section_config("halfcheetah", "full", protocol="published")
    assert all(dict(k)["episode_end"] == "pybulletgym" for k in cheetah.parent_kwargs + (cheetah.new_kwargs,))
    fetch = configs.section_config("fetchreach", "full", protocol="published")
    assert all(dict(k)["reward_type"] == "dense" for k in fetch.parent_kwargs + (fetch.new_kwargs,))
    reacher = configs.section_config("reacher", "full", protocol="published")
    assert [dict(k)["quadrants"] for k in reacher.parent_kwargs] == [(2,), (1,)]  # the notebook's first is x < 0
    with pytest.raises(ValueError, match="unknown protocol 'paper'"):
        configs.section_config("reacher", protocol="paper")
    with pytest.raises(ValueError, match="unknown init 'same'"):
        dataclasses.replace(TINY, init="same")


PUBLISHED_KEYS = {"reacher": "ae7e6d0f08fe", "walker2d": "0d2730d8b279", "halfcheetah": "09cb7fede42f",
                  "fetchreach": "74638b39ea4d"}


def test_each_difference_alone_runs_under_its_own_key_and_all_of_them_keep_the_committed_one():
    for name, key in PUBLISHED_KEYS.items():
        every = configs.published_differences(name)
        assert configs.section_config(name, "full", protocol="published").key() == key
        assert configs.section_config(name, "full", protocol="published", only=every).key() == key
        alone = {d: configs.section_config(name, "full", protocol="published", only=[d]) for d in every}
        assert len({c.key() for c in alone.values()} | {key, COMMITTED_KEYS[name]}) == len(every) + 2
    cheetah = configs.section_config("halfcheetah", "full", protocol="published", only=["episode_end"])
    ours = configs.section_config("halfcheetah", "full")
    assert all(getattr(cheetah, f) == getattr(ours, f) for f in configs.PUBLISHED_FIELDS)  # ours, all five
    assert [dict(k)["episode_end"] for k in cheetah.parent_kwargs] == ["pybulletgym"] * 2
    assert [dict(k)["power_coefs"] for k in cheetah.parent_kwargs] == [dict(k)["power_coefs"] for k in ours.parent_kwargs]
    init = configs.section_config("halfcheetah", "full", protocol="published", only=["init"])
    assert init.init == "shared" and init.align_output is False and "episode_end" not in dict(init.new_kwargs)
    with pytest.raises(ValueError, match=r"differs from ours in \['init', .*'reward_type'\]; only \(--only\) takes one "
                                         r"or more of them, got \['episode_end'\]"):
        configs.section_config("fetchreach", protocol="published", only=["episode_end"])
    with pytest.raises(ValueError, match="got \\[\\]"):
        configs.section_config("fetchreach", protocol="published", only=[])
    with pytest.raises(ValueError, match="it needs protocol='published', got 'ours'"):
        configs.section_config("fetchreach", only=["init"])
    from renaissance.__main__ import main

    assert main(["sweep", "fetchreach", "--only", "init", "--scale", "smoke"]) == 2  # the command line says so too


def parents_of(task) -> list[Artifact]:
    """Two untrained parents (their starting points), as artifacts."""
    return [Artifact.of(protocol.start_parent(task, 0, p).model, None) for p in PARENTS]


def test_a_shared_initialisation_gives_every_network_of_a_seed_equal_initial_parameters():
    shared = dataclasses.replace(TINY, init="shared", fusion_scope="actor weights")
    starts = [params(protocol.start_parent(shared, 0, p).model) for p in PARENTS]
    new = params(protocol.make_arm(shared, 0, "new", None)[0])
    fused = params(protocol.make_arm(shared, 0, "fused", parents_of(shared))[0])
    for k in starts[0]:
        assert torch.equal(starts[0][k], starts[1][k]) and torch.equal(starts[0][k], new[k]), k
        assert torch.equal(fused[k], new[k]), k  # equal parents fuse to themselves
    independent = [params(protocol.start_parent(TINY, 0, p).model) for p in PARENTS]
    assert not torch.equal(independent[0]["action_net.weight"], independent[1]["action_net.weight"])


def test_actor_weights_fusion_leaves_biases_log_std_and_critic_at_their_initialisation():
    task = dataclasses.replace(TINY, fusion_scope="actor weights")
    parents = parents_of(task)
    fused = params(protocol.make_arm(task, 0, "fused", parents)[0])
    fresh = params(protocol.make_arm(task, 0, "new", None)[0])  # the arms' seed: the fresh PPO's init
    for k in fused:
        actor_matrix = k.endswith("weight") and ("policy_net" in k or k.startswith("action_net"))
        assert torch.equal(fused[k], fresh[k]) is not actor_matrix, k


def _permuted_twin(layers, hidden_perms, output_perm):
    """``layers`` with each hidden layer's neurons permuted and the output rows permuted."""
    out, prev = [], None
    for k, (w, b) in enumerate(layers):
        if prev is not None:
            w = w[:, prev]
        perm = hidden_perms[k] if k < len(hidden_perms) else output_perm
        out.append((w[perm], b[perm]))
        prev = perm
    return out


def _forward(layers, x):
    for w, b in layers[:-1]:
        x = torch.tanh(x @ w.T + b)
    w, b = layers[-1]
    return x @ w.T + b


def test_output_alignment_lets_actions_swap_and_is_off_by_default():
    g = torch.Generator().manual_seed(0)
    a = [(torch.randn(8, 3, generator=g, dtype=torch.float64), torch.randn(8, generator=g, dtype=torch.float64)),
         (torch.randn(2, 8, generator=g, dtype=torch.float64), torch.randn(2, generator=g, dtype=torch.float64))]
    b = _permuted_twin(a, [torch.randperm(8, generator=g)], torch.tensor([1, 0]))  # a with its actions swapped
    with_output = fuse([a, b], align_output=True, activation=torch.tanh)
    without = fuse([a, b], activation=torch.tanh)
    x = torch.randn(5, 3, generator=g, dtype=torch.float64)
    assert torch.allclose(_forward(with_output, x), _forward(a, x))  # rows matched back: a itself
    assert not torch.allclose(_forward(without, x), _forward(a, x))  # actions kept their meaning
    _, maps = align_layers(b, a, align_output=True)
    assert len(maps) == 2 and torch.equal(maps[1], torch.tensor([[0.0, 1.0], [1.0, 0.0]], dtype=torch.float64))


def _notebook_align(nets: list[list[np.ndarray]]) -> list[np.ndarray]:
    """The author's ``align_nodes`` (rl_policy_fusion_new.ipynb) on weight matrices, written out
    as it computes: EMD on the matrices, the source mapped onto the target's order, and the next
    layer's columns re-indexed by where each source neuron went."""
    target, source = [w.copy() for w in nets[0]], [w.copy() for w in nets[1]]
    index = None
    for i in range(len(source)):
        xs = source[i]
        if index is not None:
            xs = xs[:, index]
        plan = ot.emd(np.full(len(xs), 1 / len(xs)), np.full(len(target[i]), 1 / len(target[i])), ot.dist(xs, target[i]))
        aligned = (plan.T @ xs) / plan.sum(0)[:, None]  # EMDTransport.inverse_transform(Xt)
        index = [int(np.argwhere(aligned == xs[w])[0][0]) for w in range(len(xs))]
        source[i] = aligned
    return source


def test_notebook_reorder_is_the_authors_index_bookkeeping_and_not_function_preserving():
    rng = np.random.default_rng(1)
    a = [rng.normal(size=(16, 5)), rng.normal(size=(16, 16)), rng.normal(size=(2, 16))]
    b = [rng.normal(size=(16, 5)), rng.normal(size=(16, 16)), rng.normal(size=(2, 16))]
    t = lambda ws: [(torch.tensor(w), None) for w in ws]  # noqa: E731
    ours, _ = align_layers(t(b), t(a), align_output=True, bias_in_cost=False, reorder="notebook")
    for (w, _), ref in zip(ours, _notebook_align([a, b])):
        assert np.allclose(w.numpy(), ref)
    x = torch.tensor(rng.normal(size=(4, 5)))
    f = lambda layers: torch.tanh(torch.tanh(x @ layers[0][0].T) @ layers[1][0].T)  # noqa: E731
    mapped, _ = align_layers(t(b), t(a))
    assert torch.allclose(f(mapped).sort(1).values, f(t(b)).sort(1).values)  # a re-indexing of b
    assert not torch.allclose(f(ours).sort(1).values, f(t(b)).sort(1).values)  # not b any more
    with pytest.raises(ValueError, match="reorder='notebook' needs exact EMD"):
        align_layers(t(b), t(a), solver="sinkhorn", reorder="notebook")


def test_retrained_originals_keep_their_trained_adam_state_only_when_asked(results_root):
    task = dataclasses.replace(TINY, original_optimizer="trained", trainer="population")
    with ThreadPoolExecutor(1) as ex:
        sweep.run_sweep(dataclasses.replace(task, trainer="sb3"), "test", executor=ex, max_workers=1, progress=False)
    parents = [jobs.read_artifact(jobs.Job(dataclasses.replace(task, trainer="sb3"), "test", 0, p)) for p in PARENTS]
    kept = protocol.make_arm(task, 0, "original 1", parents)[0]
    trained = parents[0].load()[0]
    state = lambda m: [s["exp_avg"] for s in m.policy.optimizer.state.values()]  # noqa: E731
    assert state(kept) and all(torch.equal(x, y) for x, y in zip(state(kept), state(trained)))
    assert not protocol.make_arm(TINY, 0, "original 1", parents)[0].policy.optimizer.state
    planned = units.sweep_units(dataclasses.replace(task, seeds=(0, 1)), "test", workers=2)
    trained_units = [u for u in planned if any(j.name.startswith("original") for j in u)]
    assert all({j.name for j in u} <= {"original 1", "original 2"} for u in trained_units)


@pytest.fixture
def results_root(tmp_path, monkeypatch):
    monkeypatch.setenv("RENAISSANCE_DATA", str(tmp_path))
    return tmp_path


def test_the_published_protocol_runs_end_to_end_on_the_population_trainer(results_root):
    task = configs.as_published(dataclasses.replace(TINY, seeds=(0, 1)))
    with ThreadPoolExecutor(2) as ex:
        results = sweep.run_sweep(task, "test", executor=ex, max_workers=2, progress=False)
    assert sorted(results) == [0, 1] and set(results[0]) == set(PARENTS + ARMS)
    for seed in (0, 1):  # the originals, with their parents' Adam state, trained among themselves
        assert all(" original " in u for u in results[seed]["original 1"].unit)
        assert not any(" original " in u for u in results[seed]["fused"].unit)
        assert len(results[seed]["parent 1"].unit) == 2
    table = section.alignment_table(task, "test")
    assert list(table.index) == [0, 1] and list(table.columns[:3]) == ["hidden 1 (of 64)", "hidden 2 (of 64)",
                                                                       "actions (of 2)"]
    # a shared initialisation and seed: where the alignment moves nothing, fused trains bitwise as naive averaging
    assert table["identity"].any() and (table["identity"] == table["trains as naive averaging"]).all()
    assert (table.loc[table["identity"], ["fused - naive, before", "fused - naive, after"]] == 0).all().all()
    ours = dataclasses.replace(TINY, trainer="population")
    with ThreadPoolExecutor(1) as ex:
        sweep.run_sweep(ours, "test", executor=ex, max_workers=1, progress=False)
    summary = section.alignment_summary({"published": task, "ours": ours}, "test")
    assert summary.loc["ours", "identity at every layer"] == "0 of 1 seeds"  # independent inits: OT moves neurons


def test_halfcheetah_pybulletgym_episode_end_fires_on_a_pinned_thigh_contact():
    for end, expected in (("pybulletgym", True), ("never", False)):
        env = gym.make("renaissance/HalfCheetahPower-v0", episode_end=end)
        env.reset(seed=0)
        env.unwrapped.robot.feet_contact[2] = 1.0  # the front thigh on the ground at the last check
        _, reward, terminated, _, _ = env.step(np.zeros(6, dtype=np.float32))
        assert terminated is expected
        assert reward < 0  # the alive bonus is -1 either way: only the episode's end differs
    with pytest.raises(ValueError, match="episode_end must be one of"):
        gym.make("renaissance/HalfCheetahPower-v0", episode_end="sometimes")


def test_fetchreach_dense_reward_is_minus_the_distance_to_the_goal():
    env = gym.make("renaissance/FetchReachRegions-v0", reward_type="dense")
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        obs, reward, *_ = env.step(rng.uniform(-1, 1, 4))
        assert reward == pytest.approx(-np.linalg.norm(obs["achieved_goal"] - obs["desired_goal"]), abs=1e-12)
        assert reward < 0 and reward != -1.0
    with pytest.raises(ValueError, match="reward_type must be 'sparse' or 'dense'"):
        gym.make("renaissance/FetchReachRegions-v0", reward_type="shaped")


def test_mnist_published_fields_train_as_the_authors_notebook_and_keep_our_key():
    from torch import nn

    from renaissance.paper import mnist, mnist_data

    ours = mnist.MnistConfig.at_scale("full")
    assert ours.key() == "0bc059b94989"  # the committed MNIST results
    published = mnist.as_published(ours)
    assert published.key() != ours.key()
    assert isinstance(mnist.make_mlp(activation="sigmoid")[1], nn.Sigmoid)
    data = {"x_train": np.full((40, 28, 28), 200, np.uint8), "y_train": np.repeat(np.arange(10), 4).astype(np.uint8),
            "x_test": np.zeros((10, 28, 28), np.uint8), "y_test": np.arange(10).astype(np.uint8)}
    raw = mnist_data.make_task(data, (0,), 2.0, 0.25, seed=0, pixels="raw", drop_digits=(1,))
    assert float(raw.x_train.max()) == 200.0  # raw pixels
    assert len(raw.y_train) + len(raw.y_val) == 12  # 4 zeros and 8 of the 32 others (the 1s removed first)
    unit = mnist_data.make_task(data, (0,), 2.0, 0.25, seed=0)
    assert float(unit.x_train.max()) == pytest.approx(200 / 255)
    with pytest.raises(ValueError, match="optimizer must be one of"):
        mnist.MnistConfig(optimizer="rmsprop")
    # the notebook's fusion: output layer aligned, weights alone, biases at Keras' zeros
    a, b = mnist.make_mlp(seed=0, activation="sigmoid"), mnist.make_mlp(seed=1, activation="sigmoid")
    fused = mnist.fuse_parents(published, [a, b], "ot")
    assert all(torch.equal(m.bias, torch.zeros_like(m.bias)) for m in fused if isinstance(m, nn.Linear))
    assert not torch.equal(mnist.fuse_parents(ours, [a, b], "ot")[0].bias, torch.zeros(32))
