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
# # The paper as a whole: Tables I, IV and V across tasks, every claim, statistics over seeds
#
# Each section notebook makes one column of the paper's tables. This one puts the columns side by
# side, as the paper lays its tables out, with ours beside the paper's. It reads the committed
# results and trains nothing, so a section whose results are not committed yet shows as pending.
# The claims come from `renaissance.paper.claims`, the same functions the section notebooks print.

# %% tags=["parameters"]
import os

SCALE = os.environ.get("RENAISSANCE_SCALE", "full")  # "smoke" (CI) or "full" (the paper)

# %%
from IPython.display import Markdown, display

from renaissance.analysis import claim_tables
from renaissance.analysis.report import FullTable
from renaissance.paper import across, amendment, answer, preregistration, sections, skill_run
from renaissance.sweeps.scale import SCALES

assert SCALE in SCALES, f"RENAISSANCE_SCALE must be one of {SCALES}"
plan = preregistration.read()
configs = across.rl_configs(SCALE)  # the pilot's seeds 0-4: the one-screen pilot table, Figs. 1 and 2
results = across.rl_results(configs, SCALE)
everything = across.rl_results(across.committed_configs(SCALE, plan=plan), SCALE)  # every committed seed

# %% [markdown]
# ## The answer: the confirmatory run
# One row per primary claim per section (`claim.PRIMARY`: (1) the fused agent ends highest, Table
# III / V; (2) OT fusion starts above naive averaging; (3) it ends above naive averaging; (4) the
# section's speed claim), scored on the pre-registered fresh seeds (`data/preregistration/plan.json`)
# under our protocol and the paper's own. Each cell is the registered label, then, where it differs,
# the amended one (Verdicts v3, `renaissance.analysis.labels`: a claim is labelled from all of its
# comparisons; `data/preregistration/amendment-2026-12-22-labels.json`, post hoc, changes no test,
# seed or margin). The count above the table is computed from the same claims; the table under it
# counts the committed seeds, the pilot's and the confirmatory run's, per section and protocol.

# %%
confirmed = preregistration.confirmatory_all(plan, SCALE)
display(Markdown(amendment.count_sentence(confirmed)))
display(FullTable(amendment.answer_table(confirmed)))
across.seeds_status(SCALE, plan)

# %% [markdown]
# ### Beyond the paper's budgets: Walker2d with parents that walk (notebook 08)
# The same question asked where the parents have the skill: parents trained to the budget its
# pilot's rule chooses, under a plan of its own (`data/preregistration/skill-plan.json`, our
# protocol only, claims (1)-(4) and a behavioural (5)). Its labels appear here once every seed of
# its re-estimated count is finished; until then each row says why it is pending, or why it was
# never run (neither pilot chose a budget: the section stops there, by its rule).

# %%
skill_rows, skill_status = skill_run.answer_rows(SCALE)
print(skill_status)
FullTable(skill_rows)

# %% [markdown]
# The amended labels in full: each names the comparisons it rests on ("holds", "undecided (below)",
# "tied within the practical margin", "the paper's margin ruled out over 2 of 4"), beside the
# registered label, and which test the family now counts under another claim. Then every
# comparison's own outcome: its 90 % t-interval and its interval at the level that decides it (lower
# end at the claim's level, upper end at the test's own Holm level on the reverse side), the
# practical and the paper's margins, and the checks (the sign-flip test on either side, the
# interquartile-mean bootstrap, bimodal or zero-inflated differences).

# %%
display(Markdown(claim_tables.legend()))
display(FullTable(amendment.label_table(confirmed)))
FullTable(amendment.per_rival(confirmed))

# %% [markdown]
# Both rules' counts, per protocol:

# %%
amendment.counts(confirmed)

# %% [markdown]
# ## The pilot (seeds 0-4), on one screen
# The same primary claims on the pilot's seeds, from which the plan was derived; the columns give
# the paper's words and where they stand, the label under each protocol, the effect that binds it
# (the comparison with the largest claimed-order p, or each part's count) with its 90 % t-interval,
# the paper's margins, why, and the confirmatory cell.

# %%
pilot = preregistration.pilot(SCALE)
screen = answer.one_screen(pilot, plan, confirmed)
FullTable(screen)

# %% [markdown]
# The same rows in sentences, counted from the table (`answer.reading`):

# %%
Markdown(answer.reading(screen))

# %% [markdown]
# What the confirmatory run has decided so far, counted from its scored sweeps (`answer.confirmatory_reading`;
# each section notebook's "The confirmatory run" sets every primary test beside what the plan expected of it).
# An undecided claim's confirmatory cell above gives the power the plan recorded for its weakest test;
# the list below adds that test's power at the fresh seeds' spread (same seeds, same planned effect), which
# says whether the pilot's spread, on which the plan rested, held.

# %%
Markdown(answer.confirmatory_reading(confirmed, plan))

# %% [markdown]
# ## What the Walker2d agents do
# Walker2d's returns rank agents that mostly do not walk: the walker earns +1 a step upright and
# about 61 per metre travelled (notebook 03, "What the agents do", has the rule, both protocols,
# and the replays' drift from the recorded returns on this machine). Per arm, counted from the
# evaluation episodes, the pilot's seeds and, once a protocol's planned seeds are all finished,
# its confirmatory seeds:

# %%
walker = sections.section("walker2d")
answer.behaviour_reading("Walker2d", answer.behaviour_configs("Walker2d", walker.config(SCALE, "ours"),
                                                              walker.config(SCALE, "published"), SCALE), SCALE)

# %% [markdown]
# ## Table I: network widths (input, hidden 1, hidden 2, output)

# %%
across.architectures(configs)

# %% [markdown]
# ## Fig. 1 and Fig. 2: the method, drawn from committed models
# The paper's two method figures are diagrams. Here they are drawn from Walker2d's median pilot seed (by
# the fused agent's final evaluation return): Fig. 1 from its parents' and every arm's results, on
# one y-scale, Fig. 2 from its two parents' first actor layers (64 neurons, each a 22-dimensional
# incoming weight vector with its bias). The projection on two principal axes loses most of 23
# dimensions, so the panels below it show the matching in full: the ground-cost matrix in both
# networks' own neuron order with the coupling where it falls, and the distances of matched
# neurons against index-paired ones (what naive averaging pairs) and against the matches with a
# third network trained independently (the seed's new agent, trained from scratch on the new domain).

# %%
across.method_figures(configs["Walker2d"], results["Walker2d"], SCALE)

# %% [markdown]
# ## Fig. 5: the RL environments (one render of each new domain)

# %%
across.new_domains_figure(configs)

# %% [markdown]
# ## Table IV (parents on their own variant) and Table V (after retraining)
# Each cell is the paper's mean, then ours as the mean over every committed seed of our protocol
# (the pilot's and the confirmatory run's; the status table at the top counts them) with a 95 %
# t-interval over seeds in brackets.

# %%
table_iv, table_v = across.tables_iv_v(everything)
display(table_iv)
table_v

# %% [markdown]
# ## Design-stage power and the pre-registration
# For each primary test: the between-seed standard deviation of its paired differences over the
# pilot's seeds (never the observed effect), and the seeds for 80 % power to detect (a) the paper's
# margin and (b) the declared practical margin (`TaskConfig.equivalence_margin`: 5 % of the paper's
# fused return; MNIST 0.1 percentage points), at the level of Holm's first step over the family
# and with each of a claim's tests at the power that leaves the claim 80 % (`claim_tables.power_table`).
# A share's alternative is a share of 0.9. The plan (`preregistration.derive`, committed before
# any further seed) takes per section and protocol the largest need a capped count of 20 can
# meet; a test that needs more runs underpowered, with its power recorded.

# %%
display(across.power_table(pilot))
FullTable(preregistration.seeds_table(plan))

# %% [markdown]
# ## Both protocols: our verdicts beside the paper's own protocol's
# The same claims, scored by the same functions, on the as-published sweeps (`configs.as_published`:
# the author's notebook's initialisation, fusion and optimiser, and each section's simulator
# details; `docs/published-protocol.md`). A section shows here once its as-published seeds
# are committed. The fields column lists every way the two sweeps differ: a changed verdict rests on
# all of them together, since no committed sweep isolates one for the claims (`sweep --protocol
# published --only FIELD` runs one alone; notebook 04 has HalfCheetah's parents with the episode
# end alone).

# %%
published = across.rl_results(across.rl_configs(SCALE, "published"), SCALE)
both = across.protocol_changes(pilot, published)

# %% [markdown]
# **How far OT moves the neurons, under both protocols.** OT fusion differs from naive
# averaging only where the alignment matches a neuron with one of another index. Per section and
# protocol: the neurons moved per aligned actor layer (the mean over seeds; `section.alignment_table`
# has every seed), and the seeds where nothing moves at any layer, so that OT fusion is naive
# averaging. Independent initialisations (ours) leave the parents' neurons in unrelated orders;
# one shared initialisation (the paper's) keeps them in the order they started in.

# %%
display(across.alignment(SCALE))

# %% [markdown]
# ## Across tasks: normalised final returns, IQM and probability of improvement
# Each task's per-seed final returns (after retraining) are scaled to [0, 1] by that task's range
# over every arm and seed, so the tasks weigh alike. The interquartile mean (IQM) pools all tasks'
# runs of an arm. Its 95 % interval comes from a stratified bootstrap: seeds are resampled within
# each task. P(fused > arm) is the chance that a fused run beats a run of the other arm on a task
# drawn at random (per task the Mann-Whitney statistic; ties count half). These statistics follow
# Agarwal et al. (2021), computed with `scipy` rather than `rliable`, whose pins clash with this
# environment's pandas. Every committed seed of our protocol is pooled, as in Tables IV and V.

# %%
across.iqm_table(everything)

# %% [markdown]
# ## Verdicts of the pilot, counted
# Every claim of the pilot (seeds 0-4), as the appendix lists them: exploratory claims included,
# which the confirmatory run did not score (its counts, primary claims only, are at the top). Under
# ours these include the claims read from the models themselves (HalfCheetah's kinematics), which
# are scored under ours alone.

# %%
scored = across.with_model_claims(across.claims_under(pilot, "ours"), configs, results, SCALE)
display(claim_tables.counts(scored).rename_axis(["ours", None]))
claim_tables.counts(across.claims_under(pilot, "published")).rename_axis(["as published", None])

# %% [markdown]
# **Reading the paper as a whole** (the one-screen table and its sentences at the top are the
# answer; they are generated from the decisions, and where this paragraph disagrees with them,
# they win).
#
# - *What five seeds decide.* Under the intersection-union rule, with Holm over each section's
#   primary family, the pilot decides the rows the sentences at the top count, and says of what
#   kind each decision is. Besides the paper's claims reproduced or contradicted, a claim can be
#   refuted by evidence other than a reversal (the label names it: its own margins ruled out where
#   our returns are on the paper's scale, a rival tied within a practical margin, identical arms),
#   and every rival can be equivalent within the practical margin.
# - *Identical arms refute an OT claim.* Where the fused arm is naive averaging throughout (the
#   paper's protocol on HalfCheetah), "OT fusion starts (ends) above naive averaging" is false: OT
#   adds nothing there. The registered rule had called it not testable.
# - *What the rest needs.* The power table gives each undecided primary test's seeds at the
#   paper's margin and at the practical margin, from the spread of the pilot's differences; the
#   pre-registration fixes those counts, and the confirmatory run scores only its fresh seeds.
# - *Both protocols*: the paper's own protocol changes verdicts in the sections the count above
#   the alignment table lists; each change rests on all of that section's differences together.
# - *What the paper's protocol does to fusion*: with one shared initialisation the parents'
#   neurons stay in the order they started in, so OT moves few of them (the alignment table);
#   where it moves nothing, the fused arm is naive averaging, and "OT fusion against naive
#   averaging" compares an arm with itself.

# %% [markdown]
# ## Appendix: every claim, per seed
# Every claim of the pilot under our protocol, with its per-seed values (the sections' own
# notebooks print the same rows), then every claim under both protocols side by side.

# %%
display(Markdown(claim_tables.summary(scored)))
claim_tables.table(scored, section=True)

# %%
across.protocol_table(both)
