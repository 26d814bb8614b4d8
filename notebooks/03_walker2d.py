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
# # Walker2d: fusing policies trained with feet of different power
#
# Paper section "Generalising over Changes in Robot Kinematics", Walker2d. A planar biped
# (pybullet's `Walker2DBulletEnv`) walks forward. Parent 1 has a strong right ("torso-connected")
# foot and a weak left foot (power coefficients 40 and 10), parent 2 the reverse (20 and 25).
# The new domain has two equal feet (30 and 30, the simulator's own). The parents are fused with
# optimal transport, and five agents then train on the new domain for the same budget: a new agent
# from scratch, the fused agent, each original parent, and naive weight averaging.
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
from renaissance.paper import answer, claims, notebook, published, sections

record = sections.section("walker2d")
config, published_config = record.config(SCALE), record.config(SCALE, "published")
report.config_table(config)

# %% [markdown]
# ## Setup
#
# - **Environment**: `renaissance/Walker2DPower-v0`, pybullet-envs-gymnasium's `Walker2DBulletEnv`
#   (observation 22, action 6, at most 1000 steps, an episode ends when the walker falls). The only
#   change is the feet's power coefficients: the torque on a joint is
#   `robot.power * power_coef * action`. They are set after the simulator's own reset, on every
#   reset. **Reward**: the simulator's own (progress, an alive bonus, electricity and joint-limit
#   costs).
# - **PPO**: SB3's defaults (`PPOConfig`), actor and critic 2x64 with tanh, no observation
#   normalisation, 500k steps per parent and per arm, as for Reacher. The trainer is shown in
#   the config above (`trainer`). "population" is `renaissance.rl.population.trainer`: the same PPO per
#   agent, which the Reacher notebook checked against SB3's loop over the whole section.
# - **Fusion**: as for Reacher. Actor and critic are aligned separately, `log_std` is averaged,
#   and every arm starts with a fresh Adam.
#
# Table I's Walker2d column against our networks:

# %%
report.architecture_table(config, record.architecture)

# %% [markdown]
# The three variants: the power coefficient in force on each joint, read from the simulator after
# a reset (the paper's "torso-connected foot" is `foot_joint`):

# %%
report.coefficients_table(config)

# %% [markdown]
# ## Run the protocol
# At full scale this reads the committed results under `data/results/walker2d/full/` and trains
# only what is missing (`python -m renaissance sweep walker2d` runs the same sweep from a shell,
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
# ## Fig. 10: retraining curves (the paper's "Retraining curves for Walker2d environment")
# Mean return of the training episodes that end in each window of the timestep grid, so
# exploration noise is included. Lines are means over seeds, and the bands are
# 95 % t intervals (mean ± t(0.975, n - 1) standard errors across the n seeds, 2.78 at 5 seeds), clipped to the seeds' own range.

# %%
section.plot_curves(config, results, f"Walker2d, retraining on equal feet ({len(results)} seeds)",
                    threshold_label="the paper's threshold")
plt.show()

# %% [markdown]
# ## Table V (Walker2d column): after retraining

# %%
section.after_table(config, results, record.paper_arms, scale=SCALE)

# %% [markdown]
# The paper also says that the fused agent "exhibits the highest minimum, maximum and mean reward"
# over its 10 evaluation episodes. Ours, as means over seeds of each seed's minimum, maximum and
# mean:

# %%
section.extremes_table(config, results)

# %% [markdown]
# ## Fig. 9: renders of the fused agent after retraining
# Which episode: where the fused agent's evaluation episodes both walk and stand (the gait labels
# of "What the agents do" below), one of each, the median return among the episodes of that gait
# over every seed (`render.episodes_by_gait`). Otherwise the seed whose fused agent has the median
# mean evaluation reward, and in it the evaluation episode with the median return; when that
# seed's ten returns fall into two modes (the widest gap between them is over half their range),
# the median episode of each mode (`render.representative_episodes`). Each is replayed as the evaluation played it (the same
# policy, reset seed and preceding episodes in one env), and its return is printed beside the
# recorded one: where they differ, the replay has drifted from the recorded run, and the frames
# show that policy from that reset rather than the recorded run itself. A camera follows the
# torso: a filmstrip of the whole episode, then its first 240 steps (4 s) as an animation (a frame every
# 3 steps).

# %%
section.show_renders(config, SCALE, results, by_gait=True, clip=240, strip=6, ncols=6)  # one row of 6 frames and 4 s a render: under 1 MB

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
# **Reading what the verdicts rest on** (the tables above are the evidence, and where they disagree with this paragraph, they win; its numbers are computed here from the same results).
#
# - *After retraining*: the verdicts above say which of the paper's Table V margins the seeds rule out. What these
#   returns mean for a walker (standing earns most of them) is the section "What the agents do" below, with the
#   share of each arm's episodes that walk beside Table V's returns.

# %%
Markdown(notebook.starts_reading(record, config, results))

# %% [markdown]
# ## The paper's own protocol, beside ours
# The paper's numbers came from a protocol its text does not state; the author's public notebook
# (`rl_policy_fusion_new.ipynb`, which prints the paper's Reacher numbers) shows it. The
# as-published sweep sets every difference (`docs/published-protocol.md`): one shared
# initialisation for every network of a seed, only the actor's weight matrices fused into a fresh
# PPO, the output layer aligned too, the notebook's re-ordering of the next layer, and the retrained
# originals keeping their Adam state. The seeds and the evaluation episodes are ours. At full scale
# the columns fill in as the as-published sweep finishes: Table IV's when a seed's parents are done,
# Table V's when its arms are (`python -m renaissance sweep walker2d --protocol published`).

# %%
_, theirs, theirs_parents = published.train_or_read(record.key, SCALE, TRAIN_MISSING)
published.show_tables(record.title, results, theirs, theirs_parents)

# %%
claims.compare_protocols(record.score(results, config), record.score(theirs, published_config)) if theirs else None

# %% [markdown]
# **How far OT moves the neurons.** Fusion is only as different from naive averaging as the
# alignment moves neurons. Per seed and aligned actor layer: how many of parent 1's neurons OT
# matches with a neuron of another index in parent 2 ("identity": none at any layer, so OT
# fusion averages the same pairs as naive averaging), the fused minus the naive arm's mean return
# before and after retraining, and whether the two arms trained alike, episode for episode.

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
# - *Parents*: parent 1 is the same network under both protocols (737.98 ± 203.54 in both
#   columns): the shared initialisation takes parent 1's own seed, so only parent 2 and the arms
#   start differently. Parent 2 scores 697.22 against 680.21.
# - *What fusion becomes*: one shared initialisation leaves the parents' neurons in the order they
#   started in. OT moves no hidden neuron (the alignment table), so its hidden layers are naive
#   averaging's. In seeds 0 and 4 it moves nothing at all, and the fused arm trains exactly as
#   naive averaging does. In seeds 1-3 the only thing it moves is the action layer, where
#   aligning the outputs (Algorithm 1 to i = N) swaps 4, 5 and 3 of the 6 joints' outputs: the
#   fused start drives the wrong joints, starts below naive averaging (by 438.72, 158.57 and
#   8.35) and ends below it (by 118.03, 842.56 and 281.89). Under ours OT re-orders 62-64 of 64
#   neurons a layer.
# - *Table V*: naive averaging ends at 1003.10 under the paper's protocol (779.90 under ours)
#   and the fused agent at 754.60 (644.98): the paper's fused agent at 1520.59 is not reached
#   by either protocol. Under the paper's, the "fused" arm is naive averaging with some actions
#   swapped, and its mean ends below plain naive averaging's (the paired test is undecided: see
#   the verdicts). The retrained parent 1 has the highest mean under both (1034.48 and 933.92).
# - *Verdicts*: the table above scores both protocols by the same rule, claim by claim.

# %% [markdown]
# ## What the agents do
# Walker2d's returns of 600-1,000 can be earned without walking: the pybullet walker earns +1 a step for staying upright, and about 61 per metre of forward travel. `renaissance.analysis.behaviour` reads, for each arm's evaluation episodes after retraining, how far the torso travelled, whether the episode ended early (a fall), and a gait label: *walks* at 5 m or more forward in an episode, *falls* when it ended early, *stands* otherwise (the rule and its reason: the module's docstring). Jobs evaluated since behaviour is recorded carry it in their results; older ones are replayed on their recorded episodes, and the drift line says how far this machine's replayed returns are from the recorded ones (another machine's float path replays to other returns). Both protocols, then the paper's behaviour claim made measurable (exploratory); then, for a protocol whose confirmatory seeds are all finished, the same on those seeds alone (still exploratory: the plan registers no behaviour claim).

# %%
display(*answer.what_the_agents_do(record.title, answer.behaviour_configs(record.title, config, published_config, SCALE),
                                   SCALE, behaviour.verb(config)))

# %% [markdown]
# ## Appendix: throughput on this machine
# PPO steps per second of each job as it ran, with both cores busy with the sweep. The population
# trainer's rate counts all agents of a population. `bench.json`, when committed, was measured
# with `python -m renaissance bench walker2d` on one core, with the other core idle. It has the
# simulator alone, with a policy forward per step, SB3's PPO, the exact path and the population
# trainer. The jobs ran two to a machine and before the pybullet client kept the functions it
# binds (`docs/trainers.md`); the bench came after. So the jobs' rates are lower than the bench's for
# both reasons.

# %%
report.show_throughput(results, config)
