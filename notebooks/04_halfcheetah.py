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
# # HalfCheetah: fusing policies trained with stiff legs or stiff feet
#
# Paper section "Generalising over Changes in Robot Kinematics", HalfCheetah. A planar quadruped
# (pybullet's `HalfCheetahBulletEnv`) runs forward. The paper trains parent 1 with "greater thigh
# and shin power, but reduced foot power", parent 2 with "the opposite kinematics", and the new
# domain with "neutral power for all joints", and gives no numbers. **Our choice** (in
# `configs.HalfCheetahConfig`) mirrors the Walker2d section's 40 and 20 around its stock 30:
# parent 1 scales the simulator's stock thigh and shin coefficients by 4/3 and its feet by 2/3,
# parent 2 the reverse, and "neutral" is the stock coefficients (bthigh 120, bshin 90, bfoot 60,
# fthigh 140, fshin 60, ffoot 30). Another defensible reading, all six joints equal, would change
# the new domain itself. The parents are fused with optimal transport, and five agents then train
# on the new domain for the same budget: a new agent from scratch, the fused agent, each original
# parent, and naive weight averaging.
#
# The paper ran one seed. We run several, each training its own parents. A number below is a mean
# over seeds, and its spread is given each time.

# %% tags=["parameters"]
import os

SCALE = os.environ.get("RENAISSANCE_SCALE", "full")  # "smoke" (CI, minutes) or "full" (the paper)
# 0: only show the seeds already finished on disk, never start training (hours at full scale)
TRAIN_MISSING = os.environ.get("RENAISSANCE_TRAIN_MISSING", "1") != "0"

# %%
import matplotlib.pyplot as plt
from IPython.display import Markdown, display

from renaissance.analysis import behaviour, claim_tables, report, section
from renaissance.paper import answer, claims, halfcheetah, notebook, published, sections

record = sections.section("halfcheetah")
config, published_config = record.config(SCALE), record.config(SCALE, "published")
report.config_table(config)

# %% [markdown]
# ## Setup
#
# - **Environment**: `renaissance/HalfCheetahPower-v0`, pybullet-envs-gymnasium's
#   `HalfCheetahBulletEnv` (observation 26, action 6, 1000 steps: the simulator never ends a
#   HalfCheetah episode itself). The only change is the six joints' power coefficients: the torque
#   on a joint is `robot.power * power_coef * action`. They are set after the simulator's own reset,
#   on every reset. **Reward**: the simulator's own (progress, an alive bonus that turns negative
#   when the body tips or a knee touches the ground, electricity and joint-limit costs).
# - **PPO**: SB3's defaults (`PPOConfig`), actor and critic 2x64 with tanh, no observation
#   normalisation, 500k steps per parent and per arm, as for Reacher. The trainer is shown in
#   the config above (`trainer`). "population" is `renaissance.rl.population.trainer`: the same PPO per
#   agent, which the Reacher notebook checked against SB3's loop over the whole section.
# - **Fusion**: as for Reacher. Actor and critic are aligned separately, `log_std` is averaged,
#   and every arm starts with a fresh Adam.
#
# Table I's HalfCheetah column against our networks:

# %%
report.architecture_table(config, record.architecture)

# %% [markdown]
# The three variants: the power coefficient in force on each joint, read from the simulator after
# a reset:

# %%
report.coefficients_table(config)

# %% [markdown]
# ## Run the protocol
# At full scale this reads the committed results under `data/results/halfcheetah/full/` and trains
# only what is missing (`python -m renaissance sweep halfcheetah` runs the same sweep from a shell,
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
section.before_table(config, results, digits=1)

# %% [markdown]
# ## Fig. 12: retraining curves (the paper's "Retraining curves for HalfCheetah environment")
# Mean return of the training episodes that end in each window of the timestep grid, so
# exploration noise is included. Lines are means over seeds, and the bands are
# 95 % t intervals (mean ± t(0.975, n - 1) standard errors across the n seeds, 2.78 at 5 seeds), clipped to the seeds' own range.

# %%
section.plot_curves(config, results, f"HalfCheetah, retraining with the stock coefficients ({len(results)} seeds)",
                    threshold_label="the paper's threshold")
plt.show()

# %% [markdown]
# ## Table V (HalfCheetah column): after retraining

# %%
section.after_table(config, results, record.paper_arms, scale=SCALE)

# %% [markdown]
# The paper also says that the fused agent "exhibits the highest mean reward and lowest standard
# deviation" over its 10 evaluation episodes. Ours, as means over seeds of each seed's minimum,
# maximum, mean and std:

# %%
section.extremes_table(config, results)

# %% [markdown]
# ## Fig. 11: renders of the fused agent after retraining
# Which episode: the seed whose fused agent has the median mean evaluation reward, and in it the
# evaluation episode with the median return; when that seed's ten returns fall into two modes
# (the widest gap between them is over half their range), the median episode of each mode
# (`render.representative_episodes`). Each is replayed as the evaluation played it (the same
# policy, reset seed and preceding episodes in one env), and its return is printed beside the
# recorded one: where they differ, the replay has drifted from the recorded run, and the frames
# show that policy from that reset rather than the recorded run itself. A camera follows the
# torso: a filmstrip of the whole episode, then its first 300 steps as an animation (a frame every
# 3 steps).

# %%
section.show_renders(config, SCALE, results, )

# %% [markdown]
# ## Kinematics: how much each joint moves
# The paper says that "the retrained parent agents still exhibit very similar kinematics to what
# they learned from their original training domain", while "both the fused agent and the new agent
# display the desired kinematics of the new domain, which has less joint rigidity". It shows this
# with renders only. We measure it (`renaissance.paper.kinematics`): a policy's joint-motion profile is,
# per joint, the std of the joint's scaled position over two deterministic evaluation episodes
# (a rigid joint moves little). Parents are measured on their own variant and the arms after
# retraining on the new domain. Bars are means over seeds, and dots are seeds.

# %%
motion = halfcheetah.motion(config, SCALE, results)
halfcheetah.motion_figure(motion)

# %% [markdown]
# The claims, per seed: the retrained parents keep their kinematics when each retrained original's
# profile is closer (Euclidean distance over the six joints) to its parent's than the new agent's
# is; the fused agent shows the new domain's kinematics when its profile is closer to the new
# agent's than to either retrained original's. The distances, as means over seeds:

# %%
halfcheetah.profile_distances(motion)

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
print(notebook.evidence(record, config, results, SCALE))
scored = record.score(results, config, SCALE)
display(claim_tables.table(scored))
Markdown(claim_tables.summary(scored))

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
# - *Parents (Table IV)*: parent 1 (thighs and shins at 4/3 of stock, feet at 2/3) learns to run
#   (2477, against the paper's 2258.43). Parent 2 (the reverse) is much weaker than the paper's
#   (1006 against 2013.14) and varies a lot across seeds. This is a consequence of our
#   coefficients (the paper gives none), and another reading would give other parents.
# - *Before retraining*: the fused start is far better than a fresh network (-105 against -1411)
#   but far below parent 1 on the new domain (1333): parent 1 runs on the stock robot almost as
#   it is.
# - *The retrained parent 1* is ahead of every arm from the first step to the last (the curves).
# - *Kinematics*: the new agents' own joint-motion profiles differ a lot from seed to seed:
#   independent runs find different gaits, which makes "the new domain's kinematics" a loose
#   target.
# - *Our choice of coefficients*: the verdicts above hold for the 4/3, 2/3 reading. It is the
#   reading that mirrors Walker2d's 40 and 20 around 30, and it is a config field
#   (`HalfCheetahConfig.parent_kwargs`), so another reading is one sweep away.

# %% [markdown]
# ## The paper's own protocol, beside ours
# The paper's numbers came from a protocol its text does not state; the author's public notebook
# (`rl_policy_fusion_new.ipynb`, which prints the paper's Reacher numbers) shows it. The
# as-published sweep sets every difference (`docs/published-protocol.md`): one shared
# initialisation for every network of a seed, only the actor's weight matrices fused into a fresh
# PPO, the output layer aligned too, the notebook's re-ordering of the next layer, and the retrained
# originals keeping their Adam state. HalfCheetah also ends an episode as pybulletgym does (a thigh
# or shin on the ground, or the pitch past 1 rad), which pybullet-envs-gymnasium never does. The
# seeds and the evaluation episodes are ours. At full scale the columns fill in as the as-published
# sweep finishes: Table IV's when a seed's parents are done, Table V's when its arms are (`python -m
# renaissance sweep halfcheetah --protocol published`).

# %%
_, theirs, theirs_parents = published.train_or_read(record.key, SCALE, TRAIN_MISSING)
published.show_tables(record.title, results, theirs, theirs_parents)

# %%
claims.compare_protocols(record.score(results, config), record.score(theirs, published_config)) if theirs else None

# %%
section.show_alignment({"ours": config, "as published": published_config}, SCALE)

# %% [markdown]
# **Reading the two protocols**, computed from the tables above (a claim-by-claim comparison is
# in the verdicts just printed):

# %%
Markdown(published.protocol_reading(record.title, results, theirs, theirs_parents))

# %% [markdown]
# Parent 2's robot is the weakened one; how much weaker it ends than parent 1, on their own
# variants, is the number the milder reading (`configs.MILDER_HALFCHEETAH`) was chosen from.

# %%
halfcheetah.parent_ratio(results, theirs_parents)

# %% [markdown]
# The two protocols also evaluate differently: pybulletgym's episode end cuts an episode at a fall.
# To tell the evaluation from the training, every parent is evaluated again on the very episodes
# of its Table IV row under the other protocol's episode end (`section.evaluate_under`): means
# over seeds, by the protocol it trained under and the episode end it is evaluated with.

# %%
halfcheetah.episode_end(config, published_config, SCALE, theirs_parents)

# %% [markdown]
# Two training differences can make the as-published parent 2 stronger: the shared
# initialisation, and pybulletgym's episode end. To separate them, a sweep takes the episode end
# alone and keeps ours for the rest (`python -m renaissance sweep halfcheetah --protocol published
# --only episode_end --parents-only`: its own cache key, parents only). Parent 1 starts from the
# same network in all three runs, since the shared initialisation takes parent 1's own seed.
# Table IV of the three, each parent on its own variant, "mean ± episode std (seeds)":

# %%
halfcheetah.episode_end_alone(results, theirs_parents, SCALE)

# %% [markdown]
# **Reading the change** (5 seeds each; the tables above are the evidence, and where they
# disagree with this paragraph, they win).
#
# - *Parents (Table IV)*: parent 2 is much less weakened under the paper's protocol: 1792.57
#   against our 1006.16, the paper's at 2013.14. Parent 1 scores 2164.32 against our 2476.89.
#   Parent 2 ends at 83 % of parent 1 under the paper's protocol, against 41 % under ours and 89 %
#   in the paper. The coefficients are the same under both protocols, so most of the gap between
#   our parent 2 and the paper's comes from the protocol, not from our reading of the
#   coefficients. The milder reading was chosen from the 41 %, so it is less needed than it
#   looked: it stays a sensitivity run, not run.
# - *In the training, not the evaluation*: evaluated with the same episode end, the as-published
#   parent 2 still scores far above ours, 1608.53 against 1006.16 with no episode end and 1792.57
#   against 685.60 with pybulletgym's. Our parents, trained where a fall does not end an episode, are
#   cut short by pybulletgym's rule (parent 1: 2476.89 becomes 1421.87); the as-published ones
#   barely move (2164.32 and 2147.36).
# - *Which training difference*: the episode end. With pybulletgym's episode end alone and ours
#   for the rest, parent 2 scores 1963.12, above the as-published 1792.57 and against our 1006.16
#   (122 % of the way; the line under the table above). Parent 1 is the as-published one exactly
#   (2164.32). So the episode end alone accounts for the whole of parent 2's gap. Whether the
#   shared initialisation adds to it, alone, rests on no isolating run (`--only init`); parent 1,
#   trained from its own seed under both, cannot tell.
# - *Fusion*: the as-published parents align by the identity (the alignment table), so the fused
#   arm starts as naive averaging does and trains exactly as it does, episode for episode: both
#   end at 2333.07. Every "OT against naive averaging" comparison under the paper's protocol is
#   of an arm with itself: OT adds nothing, so the amended labels call claims (2) and (3) refuted
#   there (the registered rule had said "not testable"), while claim (1) is still tested against
#   the three other rivals.
# - *Table V*: the retrained originals gain the most from the paper's protocol. Original 2 ends at
#   2515.27 against our 1362.54: it starts from the stronger parent 2, with its trained Adam
#   state. Original 1 ends at 2825.88 against 2634.16. The fused agent ends at 2333.07 (ours
#   2124.97, the paper's 2810.22) and the new agent at 1951.71 (ours 2166.59). Original 1 ends
#   highest under both protocols, above the fused agent by 492.80 per seed under the paper's
#   (509.19 under ours).
# - *Verdicts*: the table above scores both protocols by the same rule, claim by claim.

# %% [markdown]
# ## What the agents do
# A HalfCheetah's return is mostly its forward travel, so returns and running go together more closely than on Walker2d; the table says how far each arm's runs go. `renaissance.analysis.behaviour` reads, for each arm's evaluation episodes after retraining, how far the torso travelled, whether the episode ended early (a fall), and a gait label: *walks* at 5 m or more forward in an episode, *falls* when it ended early, *stands* otherwise (the rule and its reason: the module's docstring). Jobs evaluated since behaviour is recorded carry it in their results; older ones are replayed on their recorded episodes, and the drift line says how far this machine's replayed returns are from the recorded ones (another machine's float path replays to other returns). Both protocols, then the paper's behaviour claim made measurable (exploratory); then, for a protocol whose confirmatory seeds are all finished, the same on those seeds alone (still exploratory: the plan registers no behaviour claim).

# %%
display(*answer.what_the_agents_do(record.title, answer.behaviour_configs(record.title, config, published_config, SCALE),
                                   SCALE, behaviour.verb(config)))

# %% [markdown]
# ## Beside Walker2d with parents that have the skill (notebook 08)
# Here the agents already run at the paper's budget (the table above counts the episodes), so this
# is the section where fusion had a skill to transfer, and the claims above are the paper's question
# asked where it can be answered. On Walker2d the parents stand at 500k steps; notebook 08 trains
# them longer (to 4M steps at most) and fuses them only at a budget its registered rule chooses,
# so that the two sections could be read side by side; whether the rule chose one, and the
# parents' walk shares per budget, are there.

# %% [markdown]
# ## Appendix: throughput on this machine
# PPO steps per second of each job as it ran, with both cores busy with the sweep. The population
# trainer's rate counts all agents of a population. `bench.json`, when committed, was measured
# with `python -m renaissance bench halfcheetah` on one core, with the other core idle. It has the
# simulator alone, with a policy forward per step, SB3's PPO, the exact path and the population
# trainer.

# %%
report.show_throughput(results, config)
