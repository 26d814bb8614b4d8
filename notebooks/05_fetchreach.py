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
# # FetchReach: fusing policies trained on goals in different regions
#
# Paper section "Generalising over Changes in the Environment", FetchReach: a 7-DoF arm moves its
# gripper to a goal (gymnasium-robotics' `FetchReach-v4`, MuJoCo, Dict observations, sparse
# reward: 0 at the goal, -1 otherwise, 50 steps). Parent 1 trains with goals at the "bottom left of
# the workspace", parent 2 at the "top right", and the new domain has goals "anywhere over the
# workspace, excluding the corners". The paper gives no coordinates. **Our regions** are in
# `configs.FetchReachConfig`. "Left/right" and "top/bottom" are read off the default camera's view:
# `h` is the offset along the image's right direction and `v` the height, both scaled to [-1, 1]
# over the stock goal cube, with depth left free. Parent 1 gets the lower-left quadrant, parent 2
# the upper-right one, and the new domain the whole view minus its four corner squares.
#
# The paper ran one seed. We run several, each training its own parents. A number below is a mean
# over seeds, and its spread is given each time.

# %% tags=["parameters"]
import os

SCALE = os.environ.get("RENAISSANCE_SCALE", "full")  # "smoke" (CI, minutes) or "full" (the paper)
# 0: only show the seeds already finished on disk, never start training (hours at full scale)
TRAIN_MISSING = os.environ.get("RENAISSANCE_TRAIN_MISSING", "1") != "0"

# %%
import pandas as pd
from IPython.display import Markdown, display

from renaissance.analysis import claim_tables, report, section, summaries
from renaissance.paper import answer, claims, fetchreach, kinematics, notebook, published, sections
from renaissance.rl.taskconfig import parents_of

record = sections.section("fetchreach")
config, published_config = record.config(SCALE), record.config(SCALE, "published")
report.config_table(config)

# %% [markdown]
# ## Setup
#
# - **Environment**: `renaissance/FetchReachRegions-v0`, gymnasium-robotics' `FetchReach-v4` with
#   only the goal's sampling changed. Goals come from the stock offset cube with the env's own
#   random generator until one falls in the region, so seeds reproduce. **Reward**: the env's own
#   sparse reward, as the paper's text states. The paper's means (about -2 to -8 per 50 steps) fit
#   either reward, but its stds (0.07, 0.19) fit only the dense one: "The paper's own protocol"
#   below takes the dense reward, and the paper's Table V margins are tested only there.
# - **PPO**: SB3's defaults (`PPOConfig`), actor and critic 2x64 with tanh, no observation
#   normalisation. 500k steps per parent and 200k per arm (the paper), `MultiInputPolicy` (the same
#   2x64 MLPs, reading the Dict's keys concatenated: Table I's 16 inputs). The trainer is shown in
#   the config above (`trainer`). "population" is `renaissance.rl.population.trainer`: the same PPO per
#   agent, which the Reacher notebook checked against SB3's loop over the whole section.
# - **Fusion**: as for Reacher. Actor and critic are aligned separately, `log_std` is averaged,
#   and every arm starts with a fresh Adam.
#
# Table I's FetchReach column against our networks:

# %%
report.architecture_table(config, record.architecture)

# %% [markdown]
# The three domains: 300 sampled goals each in the view coordinates (green: the region's boxes,
# red: the boxes taken out of it), and the workspace as the camera sees it.

# %%
fetchreach.domains_figure(config)

# %% [markdown]
# ## Run the protocol
# At full scale this reads the committed results under `data/results/fetchreach/full/` and trains
# only what is missing (`python -m renaissance sweep fetchreach` runs the same sweep from a shell,
# resumable; `RENAISSANCE_TRAIN_MISSING=0` shows the finished seeds only). At smoke scale it runs
# the whole protocol with tiny budgets.

# %%
results = section.train_or_read(config, SCALE, train_missing=TRAIN_MISSING)

# %% [markdown]
# ## Table IV: the parents on their own variant
# Mean episode reward over 10 deterministic evaluation episodes. The paper's "±" is the std over
# its 10 episodes (one seed). Ours gives the mean over seeds of the 10-episode mean, the mean
# within-seed episode std, and the std of the 10-episode means across seeds.

# %%
section.parents_table(config, results, record.paper_parents, scale=SCALE)

# %% [markdown]
# ## Before retraining: every starting point on the new domain

# %%
section.before_table(config, results, digits=2)

# %% [markdown]
# ## Fig. 14: retraining curves (the paper's "Retraining curves for FetchReach environment")
# Mean return of the training episodes that end in each window of the timestep grid, so
# exploration noise is included. Lines are means over seeds, and the bands are
# 95 % t intervals (mean ± t(0.975, n - 1) standard errors across the n seeds, 2.78 at 5 seeds), clipped to the seeds' own range.

# %% [markdown]
# The seeds split in two: where a parent never reaches its own goals, the arms built on it start
# from a policy that reaches for nothing. So the curves are drawn apart first, for the seeds in
# which both parents reach their own goals (at least half their evaluation episodes successful,
# `summaries.by_parents_reaching` on the reach profiles of "Where the gripper goes" below) and for
# the others; pooled, below them, the bands span the two modes.

# %%
reach = fetchreach.reach(config, SCALE, results)
groups = summaries.by_parents_reaching(results, reach, parents_of(config))
fetchreach.split_curves(config, groups)

# %%
fetchreach.pooled_curves(config, results)

# %% [markdown]
# ## Table V (FetchReach column): after retraining

# %%
section.after_table(config, results, record.paper_arms, scale=SCALE)

# %% [markdown]
# Success rates (the env's `is_success` at an episode's end), beside the returns: the share of the
# 10 evaluation episodes that end at the goal, as means over seeds.

# %%
pd.DataFrame(summaries.success_table(results)).T.round(2)

# %% [markdown]
# ## Where the gripper goes
# The sparse reward only says whether an episode ended within 5 cm of the goal. The reach profile
# (`kinematics.seed_reach`, cached per seed) says where each policy took the gripper instead, over
# the same 10 evaluation episodes: the final and the closest distance to the goal, how far the
# gripper ended from where it started, and the share of action components at the bounds of the
# action box. Parents are on their own region and the arms after retraining on the new domain.
# Means over seeds; `seeds reaching` counts the seeds with at least half the episodes successful.

# %%
fetchreach.reach_tables(reach)

# %% [markdown]
# Are the goals reachable? The same profile of a scripted controller (`envs.fetch.TowardGoal`:
# each step moves the gripper toward the goal, no learning) on each domain's first evaluation
# episodes.

# %%
pd.DataFrame(kinematics.scripted_reach(config)).T.round(3)

# %% [markdown]
# A parent that never reaches its own goals hands the fusion a policy that reaches for nothing.
# Table V again, split by seed: the seeds in which both parents reach their own goals (at least
# half of the evaluation episodes successful) and the others.

# %%
fetchreach.means_by_group(groups)

# %% [markdown]
# First grid timestep at which each arm's training curve reaches -2.5, per seed (the grid is 5k
# steps; `None`: not within the budget).

# %%
section.steps_table(config, results, record.threshold)

# %% [markdown]
# ## Fig. 13: renders of the fused agent after retraining
# For each group above (both parents reach / a parent does not), the evaluation episode with the
# median return in the group's seed whose fused agent has the median mean, one per mode where the
# returns fall into two (`render.representative_episodes`), replayed as the evaluation played it,
# from the default camera (the red dot is the goal): a filmstrip, and for the first group an
# animation (a frame every 3 steps).

# %%
fetchreach.renders(config, SCALE, groups)

# %% [markdown]
# ## Verdict
# The answer is the pre-registered confirmatory run: the paper's primary claims scored on the plan's
# fresh seeds under our protocol and the paper's own, each cell the registered label → the amended one
# where they differ (`answer.section_answer`; `docs/verdicts.md` says how a label is decided, and "The
# confirmatory run" below has every comparison). The pilot's verdicts follow, on its seeds 0-4.

# %%
report.FullTable(answer.section_answer(record.title, SCALE))

# %% [markdown]
# ### The pilot (seeds 0-4)
# The paper's claims, scored by the project's one verdict rule (`renaissance.analysis.verdicts`;
# `docs/verdicts.md`): per claim our statistic with its 90 % t-interval, the per-seed values and the seeds
# (the cross-task notebook shows the same rows, with the design-stage power of each primary claim).

# %%
print(notebook.evidence(record, config, results, SCALE, digits=2))
scored = record.score(results, config, SCALE)
display(claim_tables.table(scored))
Markdown(claim_tables.summary(scored))

# %% [markdown]
# The same claims on the seeds in which both parents reach their goals (the split above). Three
# seeds are few: a share claim cannot be decided on them (all three seeds give a one-sided p of
# 1/8), a paired comparison only when its gap is steady.

# %%
fetchreach.claims_where_parents_reach(config, groups)

# %% [markdown]
# **Reading the verdicts**, generated from the decisions above (`claims.reading`): per claim its status, its verdict, and per test the effect with its t-interval and the seeds where the claimed order holds, so that no count here is typed by hand.

# %%
Markdown(claim_tables.reading(scored))

# %% [markdown]
# ## The confirmatory run
# The pre-registration (`data/preregistration/plan.json`; `docs/verdicts.md`) names fresh seeds for this section under each protocol. They are scored alone, by the same rule, beside the pilot's seeds 0-4 (`answer.beside_pilot`); a pending cell shows what the seeds finished so far give.
# Once a protocol's planned seeds are all scored, a second table sets each primary test's fresh effect
# beside what the plan expected of it: the effect it was powered for, the pilot's spread it assumed, the
# fresh seeds' spread, and the power the plan recorded (`preregistration.against_plan`).

# %%
display(*answer.confirmatory_cells(record.title, SCALE))

# %% [markdown]
# **Reading what the verdicts rest on** (the tables above are the evidence, and where they disagree with this paragraph, they win).
#
# - *Parents (Table IV)*: parent 2 (top right) learns in each of our seeds, close to the paper's
#   -1.48. Parent 1 (bottom left) fails in seeds 0 and 1: a return of -50, no success, and a
#   training curve flat for all 500k steps. Its reach profile shows what it learned instead: it
#   drives the gripper away from the goal, with most of its action components at the bounds. The
#   goals are reachable (the scripted controller above succeeds in each episode of each domain),
#   so this is PPO with SB3's defaults failing to find the sparse reward from that start, not a
#   broken region. We did not tune anything to rescue it. The paper's single seed (-2.69) learned.
# - *The two modes*: the arms that start from a failed parent 1 fail with it. In seeds 0 and
#   1, the fused agent, the retrained parent 1 and naive averaging end near -50, while the new
#   agent and the retrained parent 2 reach the goal. The pooled Table V mixes the two modes (the
#   claims flag the bimodal comparisons), and the split tables are the better reading.
# - *Where our arms reach the goal*, their returns after retraining are better than the paper's,
#   whose evaluation set-up is not stated, so we leave this gap unexplained.
# - *"The next best needs about 100k"*: the retrained parent 2 is at -2.5 from its first 5k to 10k
#   steps, because parent 2 already solves most of the new domain before retraining.

# %% [markdown]
# ## The paper's own protocol, beside ours
# The paper's numbers came from a protocol its text does not state; the author's public notebook
# (`rl_policy_fusion_new.ipynb`, which prints the paper's Reacher numbers) shows it. The
# as-published sweep sets every difference (`docs/published-protocol.md`): one shared
# initialisation for every network of a seed, only the actor's weight matrices fused into a fresh
# PPO, the output layer aligned too, the notebook's re-ordering of the next layer, and the retrained
# originals keeping their Adam state. FetchReach also takes the dense reward (minus the distance,
# summed): the paper's stds (0.07, 0.19) are impossible under the sparse reward its text states. The
# seeds and the evaluation episodes are ours. At full scale the columns fill in as the as-published
# sweep finishes: Table IV's when a seed's parents are done, Table V's when its arms are (`python -m
# renaissance sweep fetchreach --protocol published`).

# %%
_, theirs, theirs_parents = published.train_or_read(record.key, SCALE, TRAIN_MISSING)
published.show_tables(record.title, results, theirs, theirs_parents)

# %%
claims.compare_protocols(record.score(results, config), record.score(theirs, published_config)) if theirs else None

# %% [markdown]
# **How far OT moves the neurons** (`section.alignment_table`; notebook 03 reads it for
# Walker2d): per seed and aligned actor layer, how many of parent 1's neurons OT matches with a
# neuron of another index in parent 2, whether it moves none at all ("identity": OT fusion is then
# naive averaging), and the fused minus the naive arm's mean return before and after retraining.

# %%
section.show_alignment({"ours": config, "as published": published_config}, SCALE)

# %% [markdown]
# **Reading the two protocols**, computed from the tables above (a claim-by-claim comparison is
# in the verdicts just printed):

# %%
Markdown(published.protocol_reading(record.title, results, theirs, theirs_parents))

# %% [markdown]
# **Reading the change** (5 seeds each; the tables above are the evidence, and where they
# disagree with this paragraph, they win).
#
# - *The protocol's parents learn.* Under it the parents end at -0.49 and -1.53 on their own
#   regions, and the failure mode of our sparse-reward sweep, a parent 1 that fails to find the
#   goal and drags the arms built on it to -50, is gone: the table in "What the agents do" below
#   lists the seeds where a job misses its goals, parent 2 in seed 1 and no arm after retraining.
#   Whether the dense reward alone does it rests on no isolating run (`--only reward_type`): all
#   the differences changed together. The paper's parents
#   (-2.69 and -1.48) look like these, not like ours: further evidence that its FetchReach ran
#   the dense reward.
# - *Verdicts*: the table above scores both protocols by the same rule, claim by claim.
# - *What fusion becomes*: with one shared initialisation, OT moves no first-layer neuron and 2
#   to 16 of the 64 second-layer neurons (under ours, 61-64 of 64 a layer); in seed 0 it
#   moves nothing, and the fused arm trains exactly as naive averaging. The two starts differ by
#   little (the alignment table).
# - *Table V*: the arms end close together (the spread is in Table V above), so "the fused agent
#   ends highest" is not reproduced; our arms end far closer to the goal than the paper's (-5 to
#   -8), whose evaluation we cannot reconstruct.

# %% [markdown]
# ## What the agents do
# The paper: the fused agent "is able to quickly and consistently move its end-effector to target positions located anywhere over the central area". Per seed, the share of an arm's new-domain evaluation episodes that end at the goal (recorded by the sweep). Where seeds split into failure and success (a parent that never finds the goal fails the arms built on it), the failure rate and the return given success are decided apart (`claims.fetchreach_behaviour`: an exact McNemar test on the seeds where one arm fails and the other does not, then paired t-tests on the seeds where every arm succeeds). First, per job, the seeds that reach their goals (at least half the evaluation episodes successful: parents on their own region, arms after retraining) and those that do not. Both protocols; then, for a protocol whose confirmatory seeds are all finished, the same on those seeds alone (still exploratory: the plan registers no behaviour claim).

# %%
fetchreach.what_the_agents_do(answer.behaviour_configs(record.title, config, published_config, SCALE), SCALE)

# %% [markdown]
# ## Appendix: throughput on this machine
# PPO steps per second of each job as it ran, with both cores busy with the sweep. The population
# trainer's rate counts all agents of a population. `bench.json`, when committed, was measured
# with `python -m renaissance bench fetchreach` on one core, with the other core idle. It has the
# simulator alone, with a policy forward per step, SB3's PPO, the exact path and the population
# trainer.

# %%
report.show_throughput(results, config)
