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
# # Parents that have the skill: Walker2d's question where there is something to fuse
#
# The paper's claim is that fusion transfers skills. On Walker2d, at its 500k steps, our parents
# do not walk: they stand, and most of their return is the alive bonus (notebook 03, "What the
# agents do"), and the paper's parents' returns (Table IV: 660.80 and 728.28) are in the range of
# standing episodes too. So the claim was tested where there was no skill to transfer. This
# section asks it again with parents that walk, in two registered steps:
#
# 1. **A parents-only pilot**, by a rule committed before it ran
#    (`data/preregistration/skill-pilot-rule.json`): Walker2d's two foot-power parents, SB3's PPO
#    defaults, 2x64 networks, each trained once to 4M steps with a snapshot at 1M, 2M and 3M
#    (`renaissance.sweeps.budgets`; a snapshot is bitwise the parent of that budget). The budget B is the
#    smallest at which both parents walk in at least 70 % of their own-variant episodes in at
#    least 4 of 5 seeds. No arm trains in the pilot.
# 2. **The plan** (`data/preregistration/skill-plan.json`), committed before any arm: claims
#    (1)-(4) of the Walker2d section and a behavioural (5), labelled by Verdicts v3, at the paper's
#    retraining budget and new domain; the only change from the paper's section is B.

# %% tags=["parameters"]
import os

SCALE = os.environ.get("RENAISSANCE_SCALE", "full")  # "smoke" (CI) or "full" (the committed pilot)

# %%
import json

import matplotlib.pyplot as plt
import pandas as pd
from IPython.display import Markdown, display

from renaissance.analysis import behaviour, claim_tables, section
from renaissance.analysis.report import FullTable
from renaissance.paper import skill, skill_plan, skill_run
from renaissance.rl.taskconfig import arms_of
from renaissance.sweeps import budgets

config = skill.pilot_config(SCALE)
if SCALE == "smoke":  # at full scale the pilot runs in the background (tools/skill_pilot.sh): read it only
    budgets.train(config, SCALE, skill.pilot_budgets(SCALE), workers=1)
pilot = skill.table(config, SCALE)
print(f"seeds {list(config.seeds)}, budgets {list(skill.pilot_budgets(SCALE))}, snapshots on disk: {len(pilot)}")

# %% [markdown]
# ## The pilot: walk share and return against the parents' budget
# Per seed (colour) and parent (solid: parent 1, foot 40 / left foot 10; dashed: parent 2, 20 /
# 25), the share of the 10 own-variant evaluation episodes that walk (5 m or more forward without
# falling) and their mean return, at each budget reached so far.

# %%
fig, axes = plt.subplots(1, 2, figsize=(13, 4.2))
skill.plot_pilot(axes, pilot)
fig.tight_layout()
plt.show()

# %% [markdown]
# Per budget, the seeds where both parents pass the rule's 70 %, and what the rule decides:

# %%
if len(pilot):
    display(pilot.pivot_table(index=["seed", "parent"], columns="budget", values="walks").round(2))
display(skill.per_budget(pilot, config, SCALE))
budget, why = skill.chosen_budget(pilot, config, SCALE)
Markdown(f"**The rule**: {skill.RULE['rule']}\n\n**Decision so far**: {why}.")

# %% [markdown]
# ## The rule's fallback: the same pilot with observation normalisation
# Where no budget passes, the committed rule takes its fallback: the same five seeds and budgets,
# with `VecNormalize` (as rl-baselines3-zoo trains Walker2d), a deviation from the paper's section
# declared in the config (`skill.pilot_config(normalize=True)`, its own cache key). It runs only
# once the first pilot has decided that no budget passes (`python -m renaissance.paper.skill pilot
# --normalize` refuses before), and in the background at full scale; its snapshots carry the
# observation statistics as they stood at each budget.

# %%
fallback = skill.pilot_config(SCALE, normalize=True)
if SCALE == "smoke":  # at full scale it runs in the background (tools/skill_pilot.sh --normalize): read it only
    budgets.train(fallback, SCALE, skill.pilot_budgets(SCALE), workers=1)
normalised = skill.table(fallback, SCALE)
fig, axes = plt.subplots(1, 2, figsize=(13, 4.2))
skill.plot_pilot(axes, normalised)
fig.tight_layout()
plt.show()
fallback_budget, fallback_why = skill.chosen_budget(normalised, fallback, SCALE)
display(skill.per_budget(normalised, fallback, SCALE))
Markdown(skill.reading({"**The first pilot** (SB3 defaults)": (pilot, config),
                        "**The fallback** (with VecNormalize)": (normalised, fallback)}, SCALE))

# %% [markdown]
# ## The plan
# Derived before any arm from the only spread of these claims measured before this section: the
# Walker2d confirmatory seeds under our protocol (parents at 500k, agents that stand), by the
# amended planning rule (the SD's one-sided upper 80 % bound, capped at 24; a claim whose planned
# power is below 0.5 is exploratory), with a blinded re-estimation of the spread half-way.

# %%
plan = json.loads(skill_plan.PLAN_FILE.read_text())
entry = next(iter(plan["sections"].values()))["ours"]
display(pd.DataFrame(entry["primary"])[["number", "claim", "tests", "role"]])
print(f"seeds {entry['seeds'][0]}-{entry['seeds'][-1]} ({len(entry['seeds'])}): {entry['why this count']}")
FullTable(pd.DataFrame(entry["power"]))

# %% [markdown]
# ## The arms
# Once a pilot has chosen B, `tools/skill_section.sh` trains the arms in the background, in the
# plan's two stages (`renaissance.paper.skill_run`): parents at B and the five arms on the first
# half of the plan's seeds, then the blinded re-estimation
# (`data/preregistration/skill-reestimation.json`: the count from the paired differences' spread
# about zero, never a test), then the rest. Parents and arms train with VecNormalize when the
# fallback pilot chose B (the plan's amendment of 2026-12-24,
# `data/preregistration/skill-amendment-2026-12-24-normalize.json`). This notebook never trains
# an arm at full scale, and shows none before the count is final. At smoke scale it trains both
# stages at two seeds, as a check of the pipeline, not of the claims.

# %%
arms, results, why, claims_read = skill_run.shown(SCALE)
print(why)
reestimated = skill_run.final_seeds(SCALE) and json.loads(skill_run.reestimation_file(SCALE).read_text())
FullTable(pd.DataFrame(reestimated["comparisons"])) if reestimated else None

# %% [markdown]
# ### Table IV with the gait: the parents at B, on their own variant

# %%
section.parents_table(arms, results, scale=SCALE) if results else None

# %% [markdown]
# ### Before retraining, and the curves on the new domain (equal feet)

# %%
section.before_table(arms, results, digits=1) if results else None

# %%
if results:
    section.plot_curves(arms, results, f"Walker2d, skilled parents: retraining on equal feet ({len(results)} seeds)")
    plt.show()

# %% [markdown]
# ### Table V with the gait: after retraining

# %%
section.after_table(arms, results, scale=SCALE) if results else None

# %% [markdown]
# ### What the agents do
# A render of each arm, chosen by gait (a walking fused agent first, if one walks).

# %%
section.show_renders(arms, SCALE, results, by_gait=True, clip=240, strip=6, ncols=6) if results else None

# %% [markdown]
# ### The claims (registered labels, Verdicts v3), and the reading they generate

# %%
scored = skill_plan.walker2d_with_walks(arms, results, behaviour.of_jobs(arms, SCALE, arms_of(arms))) if claims_read else []
display(claim_tables.table(scored)) if scored else print(why)

# %%
Markdown(claim_tables.reading(scored) if scored else f"No claim is read: {why}.")

# %% [markdown]
# ## Beside HalfCheetah
# HalfCheetah is the section where the agents already have the skill at the paper's budget: its
# fused agent runs in most of its episodes (notebook 04, "What the agents do", counts them), and
# there the fused agent's lead over naive averaging is undecided at its Holm level (06). This
# section asks whether Walker2d, once its parents walk, looks like HalfCheetah or like its own
# 500k run.
