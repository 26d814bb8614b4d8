"""The population trainer is SB3's PPO per agent: losses, clipped gradients, Adam, GAE, zips."""
import copy

import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.buffers import RolloutBuffer
from stable_baselines3.common.logger import configure

from renaissance.rl import episodes
from renaissance.rl.population.sb3 import Rollout
from renaissance.rl.population.trainer import Population
from renaissance.rl.training import PPOConfig, new_ppo

ENV = "renaissance/ReacherQuadrants-v0"


def agent(seed, config, quadrants=(1,), normalize=False):
    return new_ppo(config, episodes.make_vec_env(ENV, {"quadrants": quadrants}, seed, normalize), seed)


def rollout_into_sb3(pop_buffer: RolloutBuffer, k: int, model: PPO) -> None:
    """Give SB3 model ``model`` agent ``k``'s column of the population's rollout."""
    b = model.rollout_buffer
    b.reset()
    for name in ("observations", "actions", "rewards", "returns", "episode_starts", "values", "log_probs",
                 "advantages"):
        getattr(b, name)[:] = getattr(pop_buffer, name)[:, k: k + 1]
    b.full, b.pos = True, b.buffer_size


def setup(config, seeds=(0, 1)):
    models = [agent(s, config, quadrants=(1,) if i == 0 else (2,)) for i, s in enumerate(seeds)]
    twins = [copy.deepcopy(m) for m in models]  # SB3's own PPO, same parameters
    pop = Population(models)
    buffer = RolloutBuffer(config.n_steps, models[0].observation_space, models[0].action_space, device="cpu",
                           gamma=config.gamma, gae_lambda=config.gae_lambda, n_envs=len(models))
    pop._reset()
    pop.collect(buffer, [[] for _ in models])
    for k, twin in enumerate(twins):
        rollout_into_sb3(buffer, k, twin)
        twin.set_logger(configure(folder=None, format_strings=[]))
    return pop, twins, buffer


def assert_float_close(a, b, name, rel=1e-5):
    """Equal to float32 rounding, relative to the tensor's own scale. The batched kernels and SB3's
    round differently, and by how much depends on torch's thread count (one thread: about 2.5e-6
    of the scale on a bias gradient), so the bound leaves room for a sum of a few hundred terms."""
    a, b = a.detach(), b.detach()
    scale = max(1e-12, b.abs().max().item())
    assert (a - b).abs().max().item() <= rel * scale + 1e-9, f"{name}: {(a - b).abs().max().item()} vs scale {scale}"


def sb3_orders(seed):
    """The minibatch orders SB3's buffer draws (one np.random.permutation per epoch) after np.random.seed(seed)."""
    rs = np.random.RandomState(seed)
    return lambda n: rs.permutation(n)


def test_one_minibatch_loss_and_clipped_gradients_equal_sb3_with_clipping_on_for_one_agent_only():
    config = PPOConfig(n_steps=128, batch_size=128, n_epochs=1)
    pop, twins, buffer = setup(config)
    rollout = Rollout.of(buffer)
    # make agent 1's gradient large (its value targets far off) and agent 0's small
    rollout.returns[1] *= 100.0
    buffer.returns[:, 1] *= 100.0
    for k, twin in enumerate(twins):
        rollout_into_sb3(buffer, k, twin)
    # a dry run measures the two gradient norms; the clip threshold goes between them
    dry = copy.deepcopy(pop)
    dry.models[0].max_grad_norm = 1e9
    dry.train_on(rollout, permutation=lambda k, n: np.arange(n))
    low, high = sorted(dry.last_grad_norms.tolist())
    assert high > 10 * low
    threshold = float(np.sqrt(low * high))
    for m in pop.models + twins:
        m.max_grad_norm = threshold

    identity = lambda k, n: np.arange(n)  # noqa: E731  (one minibatch: the order does not matter)
    losses = pop.minibatch_loss(rollout, clip_range=0.2).detach()
    pop.train_on(rollout, permutation=identity)
    norms = pop.last_grad_norms
    assert norms[0] < threshold < norms[1]  # clipping inactive for agent 0, active for agent 1
    for k, twin in enumerate(twins):
        twin.train()
        assert losses[k].item() == pytest.approx(twin.logger.name_to_value["train/loss"], rel=1e-5, abs=1e-6)
        for name, p in twin.policy.named_parameters():
            assert_float_close(pop.params[name].grad[k], p.grad, f"gradient of {name}, agent {k}")
            assert_float_close(pop.params[name][k], p, f"{name} after Adam, agent {k}")


def test_many_minibatches_and_epochs_of_adam_equal_sb3():
    config = PPOConfig(n_steps=256, batch_size=64, n_epochs=3)
    pop, twins, buffer = setup(config, seeds=(3, 4))
    orders = [sb3_orders(10 + k) for k in range(2)]
    pop.train_on(Rollout.of(buffer), permutation=lambda k, n: orders[k](n))
    for k, twin in enumerate(twins):
        np.random.seed(10 + k)
        twin.train()
        for name, p in twin.policy.named_parameters():
            assert_float_close(pop.params[name][k], p, f"{name} after 3 epochs, agent {k}", rel=1e-5)
    start = agent(3, config).policy.state_dict()
    assert max((pop.params[n][0].detach() - start[n]).abs().max().item() for n in pop.names) > 1e-3  # it learned


def test_gae_of_one_buffer_with_k_columns_equals_k_buffers():
    config = PPOConfig(n_steps=64)
    m = agent(0, config)
    rng = np.random.default_rng(0)
    K, n = 3, 64
    data = dict(obs=rng.normal(size=(n, K, 9)).astype(np.float32), act=rng.normal(size=(n, K, 2)).astype(np.float32),
                rew=rng.normal(size=(n, K)).astype(np.float32), start=rng.random((n, K)) < 0.05,
                val=rng.normal(size=(n, K)).astype(np.float32), logp=rng.normal(size=(n, K)).astype(np.float32))
    last_v, last_d = rng.normal(size=K).astype(np.float32), np.array([True, False, False])
    make = lambda envs: RolloutBuffer(n, m.observation_space, m.action_space, device="cpu", n_envs=envs)  # noqa: E731
    big, small = make(K), [make(1) for _ in range(K)]
    for t in range(n):
        big.add(data["obs"][t], data["act"][t], data["rew"][t], data["start"][t], torch.as_tensor(data["val"][t]),
                torch.as_tensor(data["logp"][t]))
        for k, b in enumerate(small):
            b.add(data["obs"][t, k: k + 1], data["act"][t, k: k + 1], data["rew"][t, k: k + 1],
                  data["start"][t, k: k + 1], torch.as_tensor(data["val"][t, k: k + 1]),
                  torch.as_tensor(data["logp"][t, k: k + 1]))
    big.compute_returns_and_advantage(torch.as_tensor(last_v), last_d)
    for k, b in enumerate(small):
        b.compute_returns_and_advantage(torch.as_tensor(last_v[k: k + 1]), last_d[k: k + 1])
        assert np.array_equal(big.advantages[:, k], b.advantages[:, 0])
        assert np.array_equal(big.returns[:, k], b.returns[:, 0])


def test_agents_come_out_as_sb3_zips_that_reload_and_continue(tmp_path):
    config = PPOConfig(n_steps=128, batch_size=64, n_epochs=2)
    models = [agent(s, config) for s in (5, 6)]
    pop = Population(models)
    episodes, seconds = pop.learn(256)
    assert seconds > 0 and len(episodes) == 2
    obs = torch.as_tensor(np.random.default_rng(1).normal(size=(16, 9)).astype(np.float32))
    with torch.no_grad():
        mean, values = pop.forward(obs.unsqueeze(0).expand(2, -1, -1))
    for k, m in enumerate(models):
        assert m.num_timesteps == 256 and m._n_updates == 2 * config.n_epochs
        m.save(tmp_path / f"a{k}.zip")
        loaded = PPO.load(tmp_path / f"a{k}.zip", env=m.get_env(), device="cpu")
        with torch.no_grad():
            torch.testing.assert_close(loaded.policy.get_distribution(obs).distribution.mean, mean[k], rtol=1e-5, atol=1e-6)
            torch.testing.assert_close(loaded.policy.predict_values(obs).flatten(), values[k], rtol=1e-5, atol=1e-6)
        opt = loaded.policy.optimizer
        first = next(iter(loaded.policy.parameters()))
        assert float(opt.state[first]["step"]) == 2 * 2 * (128 // 64)  # 2 rollouts x 2 epochs x 2 minibatches
        torch.testing.assert_close(opt.state[first]["exp_avg"], pop.optimizer.state[pop.params["log_std"]]["exp_avg"][k])
        loaded.learn(128, reset_num_timesteps=False)  # SB3 continues from where the population stopped
        assert loaded.num_timesteps == 384


def test_a_population_can_start_from_a_zip_with_adam_state(tmp_path):
    config = PPOConfig(n_steps=128, batch_size=64, n_epochs=1)
    trained = agent(0, config)
    trained.learn(128)
    trained.save(tmp_path / "t.zip")
    a = PPO.load(tmp_path / "t.zip", env=episodes.make_vec_env(ENV, {"quadrants": (1,)}, 0, False), device="cpu")
    b = PPO.load(tmp_path / "t.zip", env=episodes.make_vec_env(ENV, {"quadrants": (2,)}, 1, False), device="cpu")
    pop = Population([a, b], seeds=[0, 1])
    state = pop.optimizer.state[pop.params["log_std"]]
    torch.testing.assert_close(state["exp_avg"][1], trained.policy.optimizer.state[trained.policy.log_std]["exp_avg"])
    pop.learn(128)


def test_vecnormalize_statistics_stay_per_agent():
    config = PPOConfig(n_steps=128, batch_size=64, n_epochs=1)
    models = [agent(s, config, quadrants=q, normalize=True) for s, q in ((0, (1,)), (1, (3,)))]
    Population(models).learn(256)
    stats = [m.get_vec_normalize_env().obs_rms for m in models]
    assert all(s.count > 256 for s in stats)
    assert abs(stats[0].mean[1] - stats[1].mean[1]) > 0.05  # target y: above the x axis for one, below for the other


def test_population_rejects_mismatched_agents():
    a = agent(0, PPOConfig(n_steps=128))
    with pytest.raises(ValueError, match="agent 1 has n_steps=256 but agent 0 has 128"):
        Population([a, agent(1, PPOConfig(n_steps=256))])
    with pytest.raises(ValueError, match="agent 1: architecture"):
        Population([a, agent(1, PPOConfig(n_steps=128, net_arch=(32, 32)))])
    no_env = copy.deepcopy(a)
    no_env.env = None
    with pytest.raises(ValueError, match="agent 1: needs its own env"):
        Population([a, no_env])
    with pytest.raises(ValueError, match="at least one agent"):
        Population([])


def test_dict_observation_agents_train_export_and_continue(tmp_path):
    """MultiInputPolicy agents (FetchReach's Dict observations), one of them under VecNormalize."""
    config = PPOConfig(n_steps=64, batch_size=32, n_epochs=1)
    fetch = "renaissance/FetchReachRegions-v0"
    models = [new_ppo(config, episodes.make_vec_env(fetch, {}, s, normalize=n), s) for s, n in ((0, False), (1, True))]
    pop = Population(models)
    assert pop.flat_space.shape == (16,)
    trained, _ = pop.learn(128)
    assert [len(e) for e in trained] == [2, 2]  # 50-step episodes
    obs = models[0].get_env().reset()
    flat = torch.as_tensor(np.concatenate([obs[k] for k in ("achieved_goal", "desired_goal", "observation")], 1),
                           dtype=torch.float32)
    with torch.no_grad():
        mean, _ = pop.forward(flat.unsqueeze(0).expand(2, -1, -1))
    models[0].save(tmp_path / "a.zip")
    loaded = PPO.load(tmp_path / "a.zip", device="cpu")
    with torch.no_grad():
        got = loaded.policy.get_distribution({k: torch.as_tensor(v) for k, v in obs.items()}).distribution.mean
    torch.testing.assert_close(got, mean[0], rtol=1e-5, atol=1e-6)
    assert models[1].get_vec_normalize_env().obs_rms["desired_goal"].count > 128
    models[0].learn(64, reset_num_timesteps=False)  # SB3 continues from the population's last (Dict) observation


def test_an_agent_trains_bitwise_the_same_in_any_population_of_two_or_more():
    """What lets sweeps group jobs across seeds: neither the number of agents beside it (two or
    more), nor its position, nor who they are moves an agent's parameters, Adam state or episodes."""
    config = PPOConfig(n_steps=64, batch_size=32, n_epochs=2)

    def train(seeds):
        models = [agent(s, config, quadrants=(1,) if s % 2 else (2,)) for s in seeds]
        episodes, _ = Population(models, seeds=seeds).learn(192)
        k = seeds.index(1)
        m = models[k]
        state = [t for p in m.policy.parameters() for t in (m.policy.optimizer.state[p]["exp_avg"],
                                                            m.policy.optimizer.state[p]["exp_avg_sq"])]
        return [p.detach().clone() for p in m.policy.parameters()] + state, episodes[k]

    reference, reference_episodes = train([1, 2])
    for seeds in ([4, 1], [3, 1, 6], [8, 9, 10, 11, 12, 1, 13]):
        tensors, episodes = train(seeds)
        assert all(torch.equal(a, b) for a, b in zip(tensors, reference)), seeds
        assert episodes == reference_episodes and episodes
    alone, _ = train([1])  # one agent alone runs other kernels: why sweeps give it a ballast twin
    assert not all(torch.equal(a, b) for a, b in zip(alone, reference))
