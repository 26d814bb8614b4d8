"""How much each joint moves: the paper's kinematics claims on HalfCheetah, made measurable.

The paper says of HalfCheetah that "the retrained parent agents still exhibit very similar
kinematics to what they learned from their original training domain", while "both the fused agent
and the new agent display the desired kinematics of the new domain, which has less joint
rigidity". It shows renders and gives no number. Here a policy's kinematics is its **joint-motion
profile**: per joint, the standard deviation of the joint's position (pybullet's position scaled
to ``[-1, 1]`` between the joint's limits) over deterministic evaluation episodes. A rigid joint
moves little. Parents are measured on their own variant and the arms after retraining on the new
domain, on the episodes of the protocol's own evaluation (the same seeds).
``summaries.profile_distances`` and ``claims.halfcheetah_kinematics`` compare the profiles.
"""
from __future__ import annotations

from . import cache
from .envs.locomotion import joint_positions
from .protocol import ARMS, PARENTS, TaskConfig, eval_seed_of, kw, make_env, rollout_observations
from .sweep import job_dir, load_job_model

VERSION = 1  # of the procedure; part of the cache file name
EPISODES = 2  # per policy: the first two of its evaluation episodes


def joint_motion(model, env_id: str, env_kwargs: dict, episodes: int, seed: int, stats=None) -> dict[str, float]:
    """``{joint name: std of its scaled position}`` over ``episodes`` deterministic episodes of
    ``model`` (episode ``k`` reset with ``seed + k``), joints in action order."""
    env = make_env(env_id, env_kwargs)
    env.reset(seed=seed)
    names = list(env.unwrapped.power_coefficients())
    env.close()
    positions = joint_positions(rollout_observations(model, env_id, env_kwargs, episodes, seed, stats), len(names))
    return dict(zip(names, positions.std(axis=0).astype(float).tolist()))


def seed_motion(task: TaskConfig, scale: str, seed: int) -> dict[str, dict[str, float]]:
    """Joint-motion profiles of seed ``seed``'s parents (own variant) and arms after retraining
    (new domain): ``{job name: {joint: std}}``, cached next to the seed's jobs."""
    path = job_dir(task, scale, seed, "parent 1").parent / f"kinematics_v{VERSION}.json"
    if path.exists():  # stored as lists: JSON files here sort their keys; jobs and joints keep their order
        stored = cache.read_json(path)
        return {job: dict(zip(stored["joints"], stds)) for job, stds in stored["std"]}
    first = eval_seed_of(seed)
    out = {}
    for i, name in enumerate(PARENTS):
        model, stats = load_job_model(task, scale, seed, name)
        out[name] = joint_motion(model, task.env_id, kw(task.parent_kwargs[i]), EPISODES, first + i, stats)
    for name in ARMS:
        model, stats = load_job_model(task, scale, seed, name)
        out[name] = joint_motion(model, task.env_id, kw(task.new_kwargs), EPISODES, first + 50, stats)
    joints = list(out["parent 1"])
    cache.atomic_write_json(path, {"joints": joints, "std": [[job, [p[j] for j in joints]] for job, p in out.items()]})
    return out


__all__ = ["EPISODES", "joint_motion", "seed_motion"]
