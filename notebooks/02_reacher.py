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
# # Reacher: fusing policies trained on different target quadrants
#
# Paper section "Generalising over Changes in the Environment". A two-link arm (pybullet's
# `ReacherBulletEnv`) reaches for a random target. Parent 1 is trained with targets in
# **quadrant 1** of the workspace, parent 2 with targets in **quadrant 2**; the new domain
# places targets anywhere in **quadrants 1 and 2**. The parents are fused with optimal
# transport (`renaissance.fusion.policies.fuse_policies`) and five agents are then trained on the new
# domain for the same budget: a new agent from scratch, the fused agent, each original
# parent, and naive weight averaging.
#
# The paper ran one seed. We run several, each training its own parents; a number below is a
# mean over seeds, with the spread said each time.

# %% tags=["parameters"]
import os

SCALE = os.environ.get("RENAISSANCE_SCALE", "full")  # "smoke" (CI, minutes) or "full" (the paper)
# 0: only show the seeds already finished on disk, never start training (hours at full scale)
TRAIN_MISSING = os.environ.get("RENAISSANCE_TRAIN_MISSING", "1") != "0"

# %%
import matplotlib.pyplot as plt
from IPython.display import Markdown, display

from renaissance.analysis import claim_tables, report, section
from renaissance.paper import answer, claims, published, reacher, sections

record = sections.section("reacher")
config, published_config = record.config(SCALE), record.config(SCALE, "published")
report.config_table(config)

# %% [markdown]
# ## Setup
#
# - **Environment**: `renaissance/ReacherQuadrants-v0`, pybullet-envs-gymnasium's
#   `ReacherBulletEnv` with only the target's reset changed (observation 9, action 2,
#   150 steps). **Reward**: the simulator's own (progress towards the target minus
#   electricity and stuck-joint costs). The paper's text speaks of "0.1 rewards for each
#   timestep" at the target, but its reported returns (about 20 per episode) match the
#   simulator's reward, so we keep it.
# - **PPO**: SB3's defaults (`PPOConfig`), actor and critic 2x64 with tanh, no observation
#   normalisation: the paper gives no hyperparameters and its author's notebook used SB3's
#   defaults. 500k steps per parent and per retraining arm.
# - **Fusion**: actor and critic are aligned separately (each has its own hidden neurons),
#   weights and biases both; `log_std` is averaged; the fused agent gets a fresh Adam. The
#   paper's author's public notebook instead fused only the actor's weight matrices into a
#   fresh PPO, leaving biases, `log_std` and the critic at random initialisation; that variant
#   is available as `fuse_policies(..., actor_only=True)` (and `--actor-only` on the command
#   line) but is not what we run here. The retrained originals also start with a fresh Adam,
#   so every arm differs only in its initial parameters.
# - **Observation normalisation**: none here, so nothing is folded. With `VecNormalize`
#   parents, `fuse_policies` folds each parent's statistics into its first layer, fuses in raw
#   observation space and re-expresses the result in the parents' pooled statistics
#   (`tests/test_policies.py` checks that this is exact).
#
# Table I's Reacher column against our networks:

# %%
report.architecture_table(config, record.architecture)

# %% [markdown]
# The three domains, seen from above (pybullet's headless renderer; x to the right, y up). Each
# panel is one reset, with its target (the red sphere) circled, and the targets of 300 resets
# as dots: parent 1's fall in quadrant 1, parent 2's in quadrant 2, the new domain's in both. The
# dashed circle is the arm's reach (its two links straight, read from the simulator): the
# simulator draws targets from the whole square, so many lie where the fingertip cannot go, and
# the best an agent can do there is to come as close as the arm allows.

# %%
reacher.domains_figure(config)

# %% [markdown]
# ## Run the protocol
# At full scale this reads the committed results under `data/results/reacher/full/` and trains
# only what is missing (`python -m renaissance sweep reacher` runs the same sweep from a shell,
# resumable; `RENAISSANCE_TRAIN_MISSING=0` shows the finished seeds only); at smoke scale it
# runs the whole protocol with tiny budgets.

# %%
results = section.train_or_read(config, SCALE, train_missing=TRAIN_MISSING)

# %% [markdown]
# ## Table IV: the parents on their own variant
# Mean episode reward over 10 deterministic evaluation episodes. The paper's "±" is the std
# over its 10 episodes (one seed); ours gives the mean over seeds of the 10-episode mean, the
# mean within-seed episode std, and the std of the 10-episode means across seeds.

# %%
section.parents_table(config, results, record.paper_parents, scale=SCALE)

# %% [markdown]
# ## Before retraining: every starting point on the new domain
# The same 10 evaluation episodes (targets in quadrants 1 and 2) for every arm of a seed.

# %%
section.before_table(config, results, digits=2)

# %% [markdown]
# ## Fig. 8: retraining curves (the paper's "Retraining curves for Reacher environment")
# Mean return of the training episodes that end in each window of the timestep grid
# (`curve_every` steps), so exploration noise is included; lines are means over seeds,
# bands 95 % t intervals (mean ± t(0.975, n - 1) standard errors across the n seeds, 2.78 at 5 seeds), clipped to the seeds' own range.

# %%
section.plot_curves(config, results, f"Reacher, retraining on quadrants 1 and 2 ({len(results)} seeds)",
                    threshold_label="the paper's threshold")
plt.show()

# %% [markdown]
# ## Table V (Reacher column): after retraining
# 10 deterministic evaluation episodes per seed, the same episodes for every arm.

# %%
section.after_table(config, results, record.paper_arms, scale=SCALE)

# %% [markdown]
# ## The speed claim
# "The fused agent surpasses 15 rewards per episode after 200,000 timesteps; it takes
# approximately 350,000 timesteps for the next best agent." First grid timestep at which each
# arm's training curve reaches the threshold, per seed (`None`: not within the budget).

# %%
section.steps_table(config, results, record.threshold)

# %% [markdown]
# ## Fig. 7: renders of the fused agent after retraining
# The evaluation episode with the median return in the seed whose fused agent has the median
# mean (one per mode when that seed's returns fall into two; `render.representative_episodes`),
# replayed as the evaluation played it, seen from above (x to the right, y up; the target,
# circled, is the red sphere; dashed, the arm's reach): its first 60 steps, where the arm moves,
# then the whole episode as an animation.

# %%
reacher.renders(config, SCALE, results)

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
# First the evidence, computed from the numbers above:

# %%
reacher.evidence(config, results, SCALE)

# %% [markdown]
# The paper's claims, scored by the project's one verdict rule (`renaissance.analysis.verdicts`;
# `docs/verdicts.md`): per claim our statistic with its 90 % t-interval, the per-seed values and the seeds.
# The cross-task notebook shows the same rows.

# %%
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
# - *Parents (Table IV)*: close to the paper but lower on average, with a large spread across
#   seeds: SB3-default PPO does not always master a quadrant in 500k steps.
# - *The new agent* mostly fails to learn the two-quadrant task within 500k steps, far below the
#   paper's 16.64, which is what puts the fused agent far above it.
# - *Speed* is read on the training-episode curve, which includes exploration noise.
# - *Before retraining*: no starting point does well on the new domain; the fused start is not a
#   good policy by itself, it is a good initialisation.

# %% [markdown]
# ## The paper's own protocol, beside ours
# The paper's numbers came from a protocol its text does not state; the author's public notebook
# (`rl_policy_fusion_new.ipynb`, which prints the paper's Reacher numbers) shows it. The
# as-published sweep sets every difference (`docs/published-protocol.md`): one shared
# initialisation for every network of a seed, only the actor's weight matrices fused into a fresh
# PPO, the output layer aligned too, the notebook's re-ordering of the next layer, and the retrained
# originals keeping their Adam state. Reacher also swaps the parents: the notebook's first agent
# reaches into x < 0 (our quadrant 2), so in the as-published column "parent 1" is the quadrant-2
# agent, the one the other is aligned onto. The seeds and the evaluation episodes are ours. At full
# scale the columns fill in as the as-published sweep finishes: Table IV's when a seed's parents are
# done, Table V's when its arms are (`python -m renaissance sweep reacher --protocol published`).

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
# - *Parents*: weaker under the paper's protocol (13.98 and 14.76 against 17.69 and 15.78), and
#   further from the paper's 20.10 and 19.57: the shared initialisation and PPO seed do not explain
#   the paper's stronger parents.
# - *What fusion becomes*: with one shared initialisation, OT moves 6 to 16 of the 64 first-layer
#   neurons and none in the later layers (under ours, 61-64 of 64 a layer). The fused and
#   naive starts differ, but by little (the table above).
# - *Table V*: the fused agent's mean is all but unchanged (15.57 against 15.64), and so is naive
#   averaging's. What moves is the new agent: its mean is far higher under
#   the paper's protocol (13.93 against 2.87). Both are fresh networks trained alike; only their
#   seeds differ, so with 5 seeds the new arm is mostly seed luck. Under both protocols the
#   fused agent's lead over the arms that learn is small and undecided.
# - *Verdicts*: the table above scores both protocols by the same rule, claim by claim.

# %% [markdown]
# ## Appendix: the population trainer against SB3's loop
# `renaissance.rl.population.trainer` trains a seed's two parents, then its five arms, in lockstep in one
# process: the same PPO per agent (its tests check losses, clipped gradients and Adam steps
# against SB3's `PPO.train()` to float rounding), several times faster, but not bitwise SB3's
# run, because its noise comes from per-agent generators instead of SB3's global streams. So
# the check is in distribution: the whole section again with `trainer="population"` (its own
# cache key), set beside the SB3 results above, job by job. Each row tests the per-seed means
# of one evaluation with Welch's t-test at 5 % divided by the number of rows (Bonferroni), the
# Mann-Whitney p beside it: a row that does not reject shows no difference detected, not agreement.
# Agreement needs an equivalence test: Welch's TOST within the practical margin (±0.85) says
# whether a row is shown equivalent. With 5 seeds a side, only large differences can be detected,
# so the curves and the speed claim are shown as well.

# %%
agreement = reacher.trainer_agreement(config, results, SCALE, TRAIN_MISSING)

# %% [markdown]
# **Reading the check at full scale** (5 seeds a side; the printed lines above are the evidence,
# and where they disagree with this paragraph, they win).
#
# - *What it shows*: no row differs detectably, for the parents on their own and on the new
#   domain, and for every arm before and after retraining; and no row is shown equivalent within
#   the practical margin (the two counts printed above). So the check shows only the absence of
#   large differences, not agreement: the trainers' equivalence rests on the population trainer's
#   own tests (SB3's `train()` maths to float rounding), not on this comparison. One thing to watch: the fused arm's training curve runs
#   below SB3's for most of the budget, inside the bands, and it still ends at about 14 after
#   retraining against SB3's 15.6. The row closest to the level is the fused start before
#   retraining (Welch p ≈ 0.05, against a level of 0.0036). Those starts depend on which parents
#   each trainer produced, and one seed's fused start is much better under SB3. "new: eval_before"
#   is the same in both columns (to 1e-6), as it must be: a fresh PPO from the same seed, before
#   any training.
# - *Power*: with 5 seeds a side, only large differences can be detected. The Mann-Whitney U test
#   cannot reach the Bonferroni level at all (its smallest two-sided p for 5 against 5 is printed
#   above), so Welch's test carries the check. The steps to 15 tell the same story as SB3's: the
#   fused and naive arms get there first.
# - *Decision*: the Walker2d, HalfCheetah and FetchReach sweeps use the population trainer
#   (`configs.LATER_SECTIONS_TRAINER`). Reacher's own section stays on the SB3 results above.
# - *Cost*: the core-hours printed above, training only: the population trainer needs a fraction
#   of the SB3 loop's.

# %% [markdown]
# ## Appendix: throughput on this machine
# PPO steps per second of each job as it ran (one core each, both cores busy with the sweep).
# `python -m renaissance bench reacher` measures the simulator alone, with a policy forward per
# step, SB3's PPO and the project's training path side by side on one core (`docs/trainers.md`: its numbers).

# %%
reacher.job_rates(results)
