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

from renaissance.analysis.report import FullTable
from renaissance.paper import skill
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
Markdown(f"**The first pilot**: {why}. **The fallback, with VecNormalize** ({len(normalised)} snapshots on disk): "
         f"{fallback_why}.")

# %% [markdown]
# ## The plan
# Derived before any arm from the only spread of these claims measured before this section: the
# Walker2d confirmatory seeds under our protocol (parents at 500k, agents that stand), by the
# amended planning rule (the SD's one-sided upper 80 % bound, capped at 24; a claim whose planned
# power is below 0.5 is exploratory), with a blinded re-estimation of the spread half-way.

# %%
plan = json.loads(skill.PLAN_FILE.read_text())
entry = next(iter(plan["sections"].values()))["ours"]
display(pd.DataFrame(entry["primary"])[["number", "claim", "tests", "role"]])
print(f"seeds {entry['seeds'][0]}-{entry['seeds'][-1]} ({len(entry['seeds'])}): {entry['why this count']}")
FullTable(pd.DataFrame(entry["power"]))

# %% [markdown]
# ## The arms
# They train only once the pilot has chosen B, from fresh parents at B on the plan's seeds
# (`skill.section_config`), and are scored by `skill.walker2d_with_walks`: Tables IV/V with the gait columns,
# the curves, the claims and what the agents do appear here then.

# %%
chosen = budget if budget is not None else fallback_budget
print("no arm is trained yet: " + ("no pilot has chosen a budget" if chosen is None else f"B = {chosen:,}"))

# %% [markdown]
# ## Beside HalfCheetah
# HalfCheetah is the section where the agents already have the skill at the paper's budget: its
# fused agent runs in most of its episodes (notebook 04, "What the agents do", counts them), and
# there the fused agent's lead over naive averaging is undecided at its Holm level (06). This
# section asks whether Walker2d, once its parents walk, looks like HalfCheetah or like its own
# 500k run.
