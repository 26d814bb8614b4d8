"""The paper's RL protocol, task-agnostic: parents, fusion, five retraining arms, evaluation, caching.

One function per step of the paper:

1. ``train_parent``: PPO on one variant of the task (500k steps at full scale); evaluated
   over 10 episodes on its own variant (Table IV) and on the new domain.
2. ``make_arm``: the starting point of one retraining arm on the new domain: a new agent
   from scratch, the OT-fused parents, parent 1, parent 2, or naive averaging.
3. ``retrain_arm``: evaluate that start (the "before retraining" numbers), PPO on the new
   domain for the same budget, recording every training episode's return, then evaluate
   over 10 episodes (Table V).
4. ``steps_to_threshold``: the first timestep at which a learning curve passes a threshold.

Every job (task, scale, seed, parent or arm) is a pure function of its config. Its result
(``model.zip``, ``vecnormalize.json`` when normalising, ``result.json``) goes to
``data/results/<task>/<scale>/<config key>/seed<k>/<job>/``, written atomically; a job is
finished exactly when its ``result.json`` exists, and finished jobs are skipped, so an
interrupted sweep resumes where it stopped. ``run_sweep`` runs jobs through any
``concurrent.futures.Executor`` (a local process pool over both cores by default).
"""
from __future__ import annotations

import dataclasses
import io
import os
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Executor, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
from tqdm import tqdm

from . import cache
from .policies import ObsStats, fresh_optimizer, fuse_policies, load_ppo_zip

#: Parent-training jobs, and the retraining arms in the paper's order (Table V rows:
#: new agent, fused agent, original agent 1, original agent 2, naive averaging).
PARENTS = ("parent 1", "parent 2")
ARMS = ("new", "fused", "original 1", "original 2", "naive averaging")
ORIGINAL = {"original 1": 0, "original 2": 1}


@dataclass(frozen=True)
class PPOConfig:
    """PPO hyperparameters. Defaults are SB3's PPO defaults: the paper gives none beyond PPO and
    2x64 MLPs, and its author's public notebook used SB3's defaults (whose MlpPolicy is 2x64 for
    actor and critic). The RL zoo's tuned PyBullet settings are for 256x256 nets with gSDE, i.e.
    another architecture than the paper's, so we do not use them."""

    learning_rate: float = 3e-4
    """Adam step size"""
    n_steps: int = 2048
    """environment steps per rollout"""
    batch_size: int = 64
    """minibatch size of each gradient step"""
    n_epochs: int = 10
    """passes over each rollout"""
    gamma: float = 0.99
    """discount"""
    gae_lambda: float = 0.95
    """GAE lambda"""
    clip_range: float = 0.2
    """PPO ratio clip"""
    ent_coef: float = 0.0
    """entropy bonus"""
    vf_coef: float = 0.5
    """value-loss weight"""
    max_grad_norm: float = 0.5
    """gradient clipping norm"""
    net_arch: tuple[int, ...] = (64, 64)
    """hidden widths of actor and critic (paper, Table I: 64, 64)"""
    normalize_obs: bool = False
    """train under VecNormalize (observations only). Off: SB3 defaults, as the author's notebook"""

    def kwargs(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        arch = list(d.pop("net_arch"))
        d.pop("normalize_obs")
        return {**d, "policy_kwargs": {"net_arch": {"pi": arch, "vf": arch}}}


@dataclass(frozen=True)
class TaskConfig:
    """One RL section of the paper: variants, budgets, evaluation, seeds."""

    name: str
    """short task name (results directory)"""
    env_id: str
    """registered gymnasium id (see renaissance.envs)"""
    parent_kwargs: tuple[tuple[tuple[str, Any], ...], tuple[tuple[str, Any], ...]]
    """keyword arguments of the two parents' variants, as sorted (key, value) tuples"""
    new_kwargs: tuple[tuple[str, Any], ...]
    """keyword arguments of the new domain"""
    parent_steps: int = 500_000
    """PPO steps per parent (paper: 500k)"""
    retrain_steps: int = 500_000
    """PPO steps per retraining arm (paper: 500k; FetchReach 200k)"""
    eval_episodes: int = 10
    """deterministic evaluation episodes (paper: 10)"""
    curve_every: int = 10_000
    """learning-curve grid step: mean return of training episodes ending in each window"""
    threshold: float | None = None
    """return threshold of the paper's speed claim, if any"""
    seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    """seeds; each trains its own parents"""
    ppo: PPOConfig = field(default_factory=PPOConfig)
    """PPO hyperparameters"""

    def key(self) -> str:
        """Cache key of the task's jobs: every field but ``seeds``."""
        d = dataclasses.asdict(self)
        d.pop("seeds")
        return cache.config_key(d)


def kw(pairs: tuple[tuple[str, Any], ...]) -> dict[str, Any]:
    return {k: (tuple(v) if isinstance(v, list) else v) for k, v in pairs}


# ---------------------------------------------------------------------------
# Environments and evaluation
# ---------------------------------------------------------------------------

def make_env(env_id: str, env_kwargs: dict[str, Any], render_mode: str | None = None) -> gym.Env:
    import renaissance.envs  # noqa: F401  (registers the variants)

    return gym.make(env_id, render_mode=render_mode, **env_kwargs)


def make_vec_env(env_id: str, env_kwargs: dict[str, Any], seed: int, normalize: bool,
                 stats: ObsStats | None = None) -> DummyVecEnv | VecNormalize:
    """One Monitor-wrapped env in a DummyVecEnv (optionally VecNormalize, started from ``stats``)."""
    venv = DummyVecEnv([lambda: Monitor(make_env(env_id, env_kwargs))])
    venv.seed(seed)
    if normalize:
        venv = VecNormalize(venv, norm_obs=True, norm_reward=False)
        if stats is not None:
            venv.obs_rms.mean, venv.obs_rms.var, venv.obs_rms.count = stats.mean.copy(), stats.var.copy(), stats.count
    return venv


def normalize_obs(obs: np.ndarray, stats: ObsStats | None) -> np.ndarray:
    if stats is None:
        return obs
    return np.clip((obs - stats.mean) / stats.std, -stats.clip_obs, stats.clip_obs).astype(np.float32)


def evaluate(model: PPO, env_id: str, env_kwargs: dict[str, Any], episodes: int, seed: int,
             stats: ObsStats | None = None) -> list[float]:
    """Returns of ``episodes`` deterministic episodes; episode ``k`` is reset with ``seed + k``."""
    env = make_env(env_id, env_kwargs)
    returns = []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        total, done = 0.0, False
        while not done:
            action, _ = model.predict(normalize_obs(obs, stats), deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(action)
            total += float(reward)
            done = terminated or truncated
        returns.append(total)
    env.close()
    return returns


class EpisodeRecorder(BaseCallback):
    """Records (timestep, return, length) of every finished training episode: free curves."""

    def __init__(self) -> None:
        super().__init__()
        self.episodes: list[tuple[int, float, int]] = []

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            if "episode" in info:
                self.episodes.append((int(self.num_timesteps), round(float(info["episode"]["r"]), 4),
                                      int(info["episode"]["l"])))
        return True


def curve_on_grid(episodes: list[tuple[int, float, int]], total_steps: int, every: int) -> tuple[list[int], list[float]]:
    """Mean return of training episodes ending in each window ``(g - every, g]``; NaN where none ended."""
    grid = list(range(every, total_steps + 1, every))
    t = np.array([e[0] for e in episodes], dtype=float)
    r = np.array([e[1] for e in episodes], dtype=float)
    means = []
    for g in grid:
        sel = (t > g - every) & (t <= g)
        means.append(float(r[sel].mean()) if sel.any() else float("nan"))
    return grid, means


def steps_to_threshold(grid: list[int], curve: list[float], threshold: float) -> int | None:
    """First grid timestep whose curve value is >= ``threshold`` (None: never)."""
    for g, v in zip(grid, curve):
        if np.isfinite(v) and v >= threshold:
            return g
    return None


# ---------------------------------------------------------------------------
# Jobs
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Job:
    """One unit of work of one seed: a parent (``PARENTS``) or a retraining arm (``ARMS``)."""

    task: TaskConfig
    scale: str
    seed: int
    name: str

    @property
    def dir(self) -> Path:
        return job_dir(self.task, self.scale, self.seed, self.name)

    @property
    def done(self) -> bool:
        return (self.dir / "result.json").exists()


def job_dir(task: TaskConfig, scale: str, seed: int, name: str) -> Path:
    return cache.results_dir() / task.name / scale / task.key() / f"seed{seed}" / name.replace(" ", "_")


def _save_model(model: PPO, path: Path) -> None:
    buf = io.BytesIO()
    model.save(buf)
    cache.atomic_write_bytes(path, buf.getvalue())


def _stats_json(stats: ObsStats | None) -> dict[str, Any] | None:
    if stats is None:
        return None
    return {"mean": stats.mean.tolist(), "var": stats.var.tolist(), "count": stats.count,
            "epsilon": stats.epsilon, "clip_obs": stats.clip_obs}


def load_job_model(task: TaskConfig, scale: str, seed: int, name: str, env=None) -> tuple[PPO, ObsStats | None]:
    """A finished job's PPO and its observation statistics (None without normalisation)."""
    d = job_dir(task, scale, seed, name)
    model = load_ppo_zip(d / "model.zip", env=env)
    stats = None
    if (d / "vecnormalize.json").exists():
        s = cache.read_json(d / "vecnormalize.json")
        stats = ObsStats(np.array(s["mean"]), np.array(s["var"]), s["count"], s["epsilon"], s["clip_obs"])
    return model, stats


def _learn(model: PPO, steps: int) -> tuple[list[tuple[int, float, int]], float]:
    rec = EpisodeRecorder()
    t0 = time.perf_counter()
    model.learn(steps, callback=rec, reset_num_timesteps=True)
    return rec.episodes, time.perf_counter() - t0


def _seed_of(job_seed: int, name: str) -> int:
    # parents get their own seeds; all arms of a seed share one (common random numbers)
    return 1000 * job_seed + {"parent 1": 1, "parent 2": 2}.get(name, 100)


def train_parent(job: Job) -> dict[str, Any]:
    """Train one parent on its variant; evaluate on its own variant and on the new domain."""
    task, i = job.task, PARENTS.index(job.name)
    seed = _seed_of(job.seed, job.name)
    env_kwargs = kw(task.parent_kwargs[i])
    venv = make_vec_env(task.env_id, env_kwargs, seed, task.ppo.normalize_obs)
    model = PPO("MlpPolicy", venv, seed=seed, device="cpu", verbose=0, **task.ppo.kwargs())
    episodes, seconds = _learn(model, task.parent_steps)
    stats = ObsStats.of(venv) if task.ppo.normalize_obs else None
    grid, curve = curve_on_grid(episodes, task.parent_steps, task.curve_every)
    eval_seed = 10_000 * (job.seed + 1)
    result = {
        "job": job.name, "seed": job.seed, "env_kwargs": env_kwargs, "steps": task.parent_steps,
        "seconds": seconds, "steps_per_second": task.parent_steps / seconds,
        "eval_own": evaluate(model, task.env_id, env_kwargs, task.eval_episodes, eval_seed + i, stats),
        "eval_new": evaluate(model, task.env_id, kw(task.new_kwargs), task.eval_episodes, eval_seed + 50, stats),
        "episodes": episodes, "grid": grid, "curve": curve,
    }
    _save_model(model, job.dir / "model.zip")
    if stats is not None:
        cache.atomic_write_json(job.dir / "vecnormalize.json", _stats_json(stats))
    return result


def make_arm(job: Job, venv_factory: Callable[[ObsStats | None], Any]) -> tuple[PPO, ObsStats | None]:
    """The starting point of one arm on the new domain, bound to ``venv_factory(stats)``'s env."""
    task, seed = job.task, _seed_of(job.seed, job.name)
    if job.name == "new":
        venv = venv_factory(None)
        return PPO("MlpPolicy", venv, seed=seed, device="cpu", verbose=0, **task.ppo.kwargs()), None
    parents = [load_job_model(task, job.scale, job.seed, p) for p in PARENTS]
    if job.name in ORIGINAL:
        model, stats = parents[ORIGINAL[job.name]]
        model.set_env(venv_factory(stats))
        fresh_optimizer(model)  # every arm starts with a fresh Adam, as the fused ones do
        model.set_random_seed(seed)
        return model, stats
    method = {"fused": "ot", "naive averaging": "average"}[job.name]
    normalizers = [s for _, s in parents] if task.ppo.normalize_obs else None
    fused, stats = fuse_policies([m for m, _ in parents], method=method, normalizers=normalizers, seed=seed)
    fused.set_env(venv_factory(stats))
    return fused, stats


def retrain_arm(job: Job) -> dict[str, Any]:
    """Evaluate the arm's start on the new domain, retrain it there, evaluate again."""
    task = job.task
    seed = _seed_of(job.seed, job.name)
    new_kwargs = kw(task.new_kwargs)
    holder: dict[str, Any] = {}

    def venv_factory(stats: ObsStats | None):
        holder["venv"] = make_vec_env(task.env_id, new_kwargs, seed, task.ppo.normalize_obs, stats)
        return holder["venv"]

    model, stats = make_arm(job, venv_factory)
    eval_seed = 10_000 * (job.seed + 1) + 50  # same new-domain episodes for every arm (and parents)
    before = evaluate(model, task.env_id, new_kwargs, task.eval_episodes, eval_seed, stats)
    episodes, seconds = _learn(model, task.retrain_steps)
    stats = ObsStats.of(holder["venv"]) if task.ppo.normalize_obs else None
    grid, curve = curve_on_grid(episodes, task.retrain_steps, task.curve_every)
    result = {
        "job": job.name, "seed": job.seed, "steps": task.retrain_steps, "seconds": seconds,
        "steps_per_second": task.retrain_steps / seconds, "eval_before": before,
        "eval_after": evaluate(model, task.env_id, new_kwargs, task.eval_episodes, eval_seed, stats),
        "episodes": episodes, "grid": grid, "curve": curve,
    }
    _save_model(model, job.dir / "model.zip")
    if stats is not None:
        cache.atomic_write_json(job.dir / "vecnormalize.json", _stats_json(stats))
    return result


def run_job(job: Job) -> dict[str, Any]:
    """Run one job (or read it if finished). Safe to call in a worker process."""
    done = job.dir / "result.json"
    if done.exists():
        return cache.read_json(done)
    torch.set_num_threads(1)  # one core per job; the pool provides the parallelism
    result = train_parent(job) if job.name in PARENTS else retrain_arm(job)
    cache.atomic_write_json(done, result)  # last: its presence marks the job finished
    return result


def _worker_init() -> None:
    torch.set_num_threads(1)
    os.environ.setdefault("OMP_NUM_THREADS", "1")


def sweep_jobs(task: TaskConfig, scale: str) -> list[Job]:
    """All jobs of a task, seed-major: each seed's parents, then its arms."""
    return [Job(task, scale, s, name) for s in task.seeds for name in PARENTS + ARMS]


def run_sweep(task: TaskConfig, scale: str, executor: Executor | None = None, max_workers: int = 2,
              progress: bool = True) -> dict[int, dict[str, dict[str, Any]]]:
    """Run every unfinished job of ``task``; return ``{seed: {job name: result}}``.

    Jobs go to ``executor`` (default: a process pool of ``max_workers``), at most
    ``max_workers`` at a time, lowest seed first; a seed's arms wait for its two parents.
    Interrupt it at any point: finished jobs are on disk and the next call skips them.
    """
    jobs = sweep_jobs(task, scale)
    pending = [j for j in jobs if not j.done]
    own = executor is None and pending
    if own:
        import multiprocessing as mp

        executor = ProcessPoolExecutor(max_workers=max_workers, mp_context=mp.get_context("spawn"),
                                       initializer=_worker_init)
    bar = tqdm(total=len(jobs), initial=len(jobs) - len(pending), desc=f"{task.name} jobs", disable=not progress)
    running: dict[Future, Job] = {}
    try:
        while pending or running:
            ready = [j for j in pending if j.name in PARENTS or all(Job(task, scale, j.seed, p).done for p in PARENTS)]
            for j in ready[: max(0, max_workers - len(running))]:
                running[executor.submit(run_job, j)] = j
                pending.remove(j)
            if not running:
                raise RuntimeError("no job can start: a parent job is missing")  # unreachable by construction
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in finished:
                j = running.pop(fut)
                fut.result()  # re-raise a worker's error here
                bar.update(1)
                bar.set_postfix_str(f"seed {j.seed} {j.name} done")
    finally:
        bar.close()
        if own:
            executor.shutdown(cancel_futures=True)
    return load_results(task, scale)


def load_results(task: TaskConfig, scale: str) -> dict[int, dict[str, dict[str, Any]]]:
    """Finished results: ``{seed: {job name: result}}`` (seeds with every job finished only)."""
    out = {}
    for s in task.seeds:
        jobs = [Job(task, scale, s, n) for n in PARENTS + ARMS]
        if all(j.done for j in jobs):
            out[s] = {j.name: cache.read_json(j.dir / "result.json") for j in jobs}
    return out


# ---------------------------------------------------------------------------
# Summaries over seeds (what the notebooks show)
# ---------------------------------------------------------------------------

def eval_table(results: dict[int, dict[str, dict[str, Any]]], names: tuple[str, ...], key: str) -> dict[str, dict[str, float]]:
    """Per job name: mean and spread of the ``key`` evaluation returns over seeds.

    ``mean``: mean over seeds of each seed's 10-episode mean; ``seed_std``: std (ddof=1)
    of those means across seeds; ``episode_std``: mean over seeds of the within-seed
    10-episode std (the paper's "±" is this, for its single seed).
    """
    out = {}
    for name in names:
        per_seed = [np.asarray(r[name][key], dtype=float) for r in results.values()]
        means = np.array([e.mean() for e in per_seed])
        out[name] = {
            "mean": float(means.mean()),
            "seed_std": float(means.std(ddof=1)) if len(means) > 1 else float("nan"),
            "episode_std": float(np.mean([e.std() for e in per_seed])),
            "n_seeds": len(means),
        }
    return out


def curves_by_arm(results: dict[int, dict[str, dict[str, Any]]], names: tuple[str, ...] = ARMS) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The timestep grid and ``{name: (n_seeds, len(grid))}`` training-episode return curves."""
    first = next(iter(results.values()))
    grid = np.array(first[names[0]]["grid"])
    return grid, {n: np.array([r[n]["curve"] for r in results.values()], dtype=float) for n in names}


def threshold_table(results: dict[int, dict[str, dict[str, Any]]], threshold: float) -> dict[str, list[int | None]]:
    """Per arm, per seed: first grid timestep at which the training curve reaches ``threshold``."""
    return {arm: [steps_to_threshold(r[arm]["grid"], r[arm]["curve"], threshold) for r in results.values()]
            for arm in ARMS}


def render_episode(model: PPO, env_id: str, env_kwargs: dict[str, Any], seed: int, stats: ObsStats | None = None,
                   every: int = 30) -> list[np.ndarray]:
    """RGB frames (headless, pybullet's renderer) every ``every`` steps of one deterministic episode."""
    env = make_env(env_id, env_kwargs, render_mode="rgb_array")
    obs, _ = env.reset(seed=seed)
    frames, t, done = [env.render()], 0, False
    while not done:
        action, _ = model.predict(normalize_obs(obs, stats), deterministic=True)
        obs, _, terminated, truncated, _ = env.step(action)
        t, done = t + 1, terminated or truncated
        if t % every == 0 or done:
            frames.append(env.render())
    env.close()
    return frames


def simulator_steps_per_second(env_id: str, env_kwargs: dict[str, Any], steps: int = 3000, seed: int = 0) -> float:
    """Raw environment throughput with random actions (the ceiling PPO's steps/s is compared with)."""
    env = make_env(env_id, env_kwargs)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    t0 = time.perf_counter()
    for _ in range(steps):
        *_, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate
