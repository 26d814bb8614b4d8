# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.7
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Your own experiment: two pendulums of different mass, fused, retrained on a third
#
# A template. It declares a variant family (gymnasium's Pendulum with the pole's mass as a
# parameter), trains a parent on each of two masses, fuses them, and runs the paper's five arms
# on a third mass: the new agent, the fused agent, each retrained parent and naive averaging.
# Then the standard tables, curves, claims and renders. To make it yours, copy it and change the
# two cells under "The variant family" and "The task"; every other cell works for any task.
#
# Everything runs from this notebook: a config and an env defined here cannot reach worker
# processes, so the sweep trains in this process, one unit at a time (it says so). A task in an
# importable module runs on both cores instead, and from a shell: `python -m renaissance sweep
# --config mymodule:config`. Results go under `data/runs/` (`$RENAISSANCE_RUNS`), apart from the
# paper's committed results, with a `config.json` beside them; `python -m renaissance runs` lists
# them. An interrupted sweep resumes where it stopped.

# %% tags=["parameters"]
import os

SCALE = os.environ.get("RENAISSANCE_SCALE", "full")  # "smoke" (CI, a minute) or "full" (minutes here)
# 0: only show the seeds already finished on disk, never start training
TRAIN_MISSING = os.environ.get("RENAISSANCE_TRAIN_MISSING", "1") != "0"

# %%
import gymnasium as gym
import matplotlib.pyplot as plt
from gymnasium.envs.classic_control.pendulum import PendulumEnv
from IPython.display import Markdown, display

from renaissance.analysis import claim, claim_tables, section
from renaissance.analysis.plots import show_renders
from renaissance.analysis.report import architecture_table, config_table
from renaissance.rl import tasks
from renaissance.rl.taskconfig import TaskConfig
from renaissance.rl.training import PPOConfig

# %% [markdown]
# ## The variant family
# An env whose constructor takes the variant's parameters as keyword arguments, registered under
# an id of your own.


# %%
class MassPendulum(PendulumEnv):
    """Gymnasium's Pendulum-v1 with a pole of mass ``mass`` (stock: 1.0)."""

    def __init__(self, mass: float = 1.0, render_mode: str | None = None):
        super().__init__(render_mode=render_mode)
        self.m = mass


gym.register("my/MassPendulum-v0", entry_point=MassPendulum, max_episode_steps=200)

# %% [markdown]
# ## The task
# The parents' variants and the new domain, the budgets, the seeds. Each field of `TaskConfig` has
# a one-line docstring (`help(TaskConfig)`); `PPOConfig` holds SB3's PPO defaults. More than two
# parents: give more `parent_kwargs`, and each gets its own "original k" arm. `threshold` is the
# return your own claims are held to.

# %%
config = TaskConfig(
    name="pendulum-mass",
    env_id="my/MassPendulum-v0",
    parent_kwargs=({"mass": 0.5}, {"mass": 1.5}),
    new_kwargs={"mass": 1.0},
    parent_steps=100_000,
    retrain_steps=50_000,
    curve_every=2_000,
    threshold=-600.0,
    trainer="population",  # a seed's jobs in lockstep: several times faster than SB3's loop, the same PPO
    ppo=PPOConfig(),
)
config = tasks.for_scale(config, SCALE)
display(architecture_table(config))
config_table(config)

# %% [markdown]
# ## Run the five arms

# %%
results = section.train_or_read(config, SCALE, train_missing=TRAIN_MISSING)

# %% [markdown]
# ## The parents on their own variant (the paper's Table IV)
# Mean over seeds of each seed's evaluation mean, the mean within-seed episode std, and the std
# across seeds.

# %%
section.parents_table(config, results)

# %% [markdown]
# ## Every start on the new domain, before retraining

# %%
section.before_table(config, results)

# %% [markdown]
# ## Retraining curves

# %%
section.plot_curves(config, results)
plt.show()

# %% [markdown]
# ## After retraining (the paper's Table V)

# %%
section.after_table(config, results)

# %% [markdown]
# ## Claims
# The claims any task can be held to, scored by the project's one verdict rule
# (`renaissance.analysis.verdicts`: paired tests over seeds with Holm's correction, or the share of seeds
# with an exact binomial test). At smoke scale there are too few seeds to decide anything.

# %%
scored = claim.for_task(config, results)
display(claim_tables.table(scored))
Markdown(claim_tables.summary(scored))

# %% [markdown]
# ## The fused agent after retraining
# The episode whose return is the median of the fused agent's evaluation episodes, in the seed
# with the median mean (one of each mode when they split), replayed as the evaluation played it.

# %%
show_renders(config, SCALE, results, every=4, clip=None, strip=6, ncols=6)
