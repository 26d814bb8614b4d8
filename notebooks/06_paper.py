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
# The claims come from `renaissance.claims`, the same functions the section notebooks print.

# %% tags=["parameters"]
import os

SCALE = os.environ.get("RENAISSANCE_SCALE", "full")  # "smoke" (CI) or "full" (the paper)

# %%
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from renaissance import claims, figures, kinematics, mnist, paper, protocol, section, summaries, sweep, tasks
from renaissance.policies import actor_layers
from renaissance.protocol import ARMS, PARENTS, kw
from renaissance.report import FullTable, architecture_table, job_colors
from renaissance.scale import SCALES

assert SCALE in SCALES, f"RENAISSANCE_SCALE must be one of {SCALES}"
configs = {title: tasks.task_config(name, SCALE) for title, name in tasks.SECTION_TITLES.items()}
results = {title: sweep.load_results(c, SCALE) for title, c in configs.items()}
pd.Series({t: f"{len(r)} of {len(configs[t].seeds)} seeds" if r else "pending" for t, r in results.items()},
          name="committed results").to_frame()

# %% [markdown]
# ## Table I: network widths (input, hidden 1, hidden 2, output)

# %%
widths = {"MNIST": [784] + [m.out_features for m in mnist.make_mlp() if hasattr(m, "out_features")],
          **{t: architecture_table(c, t)["ours, actor"].tolist() for t, c in configs.items()}}
pd.DataFrame({t: {"paper": paper.ARCHITECTURE[t], "ours (actor)": widths.get(t, "—")} for t in paper.ARCHITECTURE
              if t in widths}).T

# %% [markdown]
# ## Fig. 1 and Fig. 2: the method, drawn from committed models
# The paper's two method figures are diagrams. Here they are drawn from Walker2d's first seed:
# Fig. 1 from its parents' and arms' results, Fig. 2 from its two parents' first actor layers (64
# neurons, each a 22-dimensional incoming weight vector with its bias). The projection on two
# principal axes loses most of 23 dimensions, so the matrix beside it shows the matching in full.

# %%
walker = configs["Walker2d"]
if results["Walker2d"]:
    first_seed = next(iter(results["Walker2d"]))
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.2))
    figures.plot_concept(axes, results["Walker2d"][first_seed], job_colors())
    fig.tight_layout()
    plt.show()
    parents = [actor_layers(sweep.load_job_model(walker, SCALE, first_seed, p)[0])[0] for p in PARENTS]
    fig, axes = plt.subplots(1, 2, figsize=(15, 5.8))
    matching = figures.plot_ot_technique(axes[0], *parents)
    figures.plot_coupling(axes[1], *parents)
    fig.tight_layout()
    plt.show()
    print(f"mean distance between coupled neurons {matching['matched distance']:.3f}; between neurons of the "
          f"same index (what naive averaging pairs) {matching['index-paired distance']:.3f}")

# %% [markdown]
# ## Fig. 5: the RL environments (one render of each new domain)

# %%
fig, axes = plt.subplots(1, len(configs), figsize=(16, 3.6))
for ax, (title, c) in zip(axes, configs.items()):
    env = protocol.make_env(c.env_id, kw(c.new_kwargs), render_mode="rgb_array")
    env.reset(seed=0)
    ax.imshow(env.render())
    ax.set_title(title)
    ax.axis("off")
    env.close()
plt.show()

# %% [markdown]
# ## Table IV (parents on their own variant) and Table V (after retraining)
# Each cell is the paper's mean, then ours as the mean over seeds with a 95 % percentile bootstrap
# interval over seeds in brackets.

# %%
def cell(t: str, name: str, key: str, paper_value) -> str:
    r = results[t]
    ours = "pending"
    if r:
        v = summaries.seed_means(r, name, key)
        lo, hi = summaries.bootstrap_ci(v)
        ours = f"{v.mean():.2f} [{lo:.2f}, {hi:.2f}]" if len(v) > 1 else f"{v.mean():.2f}"
    return f"{paper_value[0]:.2f} | {ours}"


table_iv = pd.DataFrame({t: {p: cell(t, p, "eval_own", paper.PARENTS[t][k]) for p, k in zip(PARENTS, ("first", "second"))}
                         for t in configs})
paper_rows = {"new": "new", "fused": "fused", "original 1": "parent 1", "original 2": "parent 2",
              "naive averaging": "naive averaging"}
table_v = pd.DataFrame({t: {a: cell(t, a, "eval_after", paper.RETRAINED[t][paper_rows[a]]) for a in ARMS}
                        for t in configs})
display(table_iv.rename_axis("Table IV: paper | ours"))
table_v.rename_axis("Table V: paper | ours")

# %% [markdown]
# ## Every claim of the paper's sections

# %%
mnist_results = mnist.run_sweep(mnist.MnistConfig.for_scale(SCALE), SCALE)  # reads the cache at full scale
scored = claims.mnist(mnist_results)
pending = []
for t, name in tasks.SECTION_TITLES.items():
    if name in claims.SECTIONS and results[t]:
        scored += claims.score(name, results[t], configs[t].threshold)
        if name == "halfcheetah":  # joint-motion profiles from rollouts of the committed models (cached)
            motion = {s: kinematics.seed_motion(configs[t], SCALE, s) for s in results[t]}
            scored += claims.halfcheetah_kinematics(motion)
    else:
        pending.append(t)
print("sections pending: " + (", ".join(pending) if pending else "none"))
display(Markdown(claims.summary(scored)))
claims.table(scored, section=True)

# %% [markdown]
# ## Seeds needed
# For every claim these seeds leave undecided, how many seeds would decide it one way or the other
# in 80 % of resampled experiments at the effect we observe (`verdicts.seeds_needed`: the observed
# per-seed values resampled, the same test and correction; a share claim exactly, by the binomial
# at the observed share). "More than 50" means more seeds are not worth their compute at this
# effect; a small number means a few more seeds would settle it.

# %%
FullTable(claims.seeds_needed_table(scored))

# %% [markdown]
# ## Both protocols: our verdicts beside the paper's own protocol's
# The same claims, scored by the same functions, on the as-published sweeps (`tasks.as_published`:
# the author's notebook's initialisation, fusion and optimiser, and each section's simulator
# details; README, "The paper's own protocol"). A section shows here once its as-published seeds
# are committed. The fields column lists every way the two sweeps differ: a changed verdict rests on
# all of them together, since no committed sweep isolates one for the claims (`sweep --protocol
# published --only FIELD` runs one alone; notebook 04 has HalfCheetah's parents with the episode
# end alone).

# %%
published = {t: sweep.load_results(tasks.task_config(name, SCALE, protocol="published"), SCALE)
             for t, name in tasks.SECTION_TITLES.items()}
mnist_published = mnist.run_sweep(mnist.as_published(mnist.MnistConfig.for_scale(SCALE)), SCALE)  # committed at full scale
both = [{"section": "MNIST", **row, "seeds (ours / as published)": f"{len(mnist_results)} / {len(mnist_published)}",
         "fields that differ": ", ".join(sorted(mnist.MNIST_PUBLISHED))}
        for row in claims.side_by_side(claims.mnist(mnist_results), claims.mnist(mnist_published))]
for t, name in tasks.SECTION_TITLES.items():
    if results[t] and published[t]:
        fields = sorted(tasks.PUBLISHED_FIELDS) + [k for k, _ in tasks.PUBLISHED_ENV_KWARGS.get(name, ())]
        for row in claims.side_by_side(claims.score(name, results[t], configs[t].threshold),
                                       claims.score(name, published[t], configs[t].threshold)):
            both.append({"section": t, **row, "seeds (ours / as published)": f"{len(results[t])} / {len(published[t])}",
                         "fields that differ": ", ".join(fields)})
print("as published: " + ", ".join(f"{t} {len(r)} seeds" if r else f"{t} pending" for t, r in published.items()))
if both:
    both = pd.DataFrame(both)
    display(FullTable(both.drop(columns="fields that differ")))
    changed = both[both["verdict changes"]]
    per_section = both.groupby("section", sort=False)["verdict changes"].sum()
    print(f"verdicts that change: {len(changed)} of {len(both)} claims; "
          + ", ".join(f"{t} {n} of {(both['section'] == t).sum()}" for t, n in per_section.items()))
    display(FullTable(changed[["section", "claim", "ours: verdict", "as published: verdict", "fields that differ"]])
            if len(changed) else "no verdict changes")

# %% [markdown]
# **How far OT moves the neurons, under both protocols.** OT fusion differs from naive
# averaging only where the alignment matches a neuron with one of another index. Per section and
# protocol: the neurons moved per aligned actor layer (the mean over seeds; `section.alignment_table`
# has every seed), and the seeds where nothing moves at any layer, so that OT fusion is naive
# averaging. Independent initialisations (ours) leave the parents' neurons in unrelated orders;
# one shared initialisation (the paper's) keeps them in the order they started in.

# %%
alignment = section.alignment_summary(
    {f"{t}, {label}": tasks.task_config(name, SCALE, protocol=protocol_name)
     for t, name in tasks.SECTION_TITLES.items() for label, protocol_name in (("ours", "ours"), ("as published", "published"))},
    SCALE)
display(alignment)

# %% [markdown]
# ## Across tasks: normalised final returns, IQM and probability of improvement
# Each task's per-seed final returns (after retraining) are scaled to [0, 1] by that task's range
# over every arm and seed, so the tasks weigh alike. The interquartile mean (IQM) pools all tasks'
# runs of an arm. Its 95 % interval comes from a stratified bootstrap: seeds are resampled within
# each task. P(fused > arm) is the chance that a fused run beats a run of the other arm on a task
# drawn at random (per task the Mann-Whitney statistic; ties count half). These statistics follow
# Agarwal et al. (2021), computed with `scipy` rather than `rliable`, whose pins clash with this
# environment's pandas.

# %%
done = {t: r for t, r in results.items() if r}
scores = summaries.normalized_finals(done)
aggregate = pd.DataFrame({a: dict(zip(("IQM", "low", "high"), summaries.aggregate_iqm(scores, a))) for a in ARMS}).T
aggregate["P(fused > arm)"] = [summaries.probability_of_improvement(scores, "fused", a) if a != "fused" else np.nan
                               for a in ARMS]
print(f"tasks pooled: {list(done)}")
aggregate.round(3)

# %% [markdown]
# ## Verdicts, counted

# %%
claims.counts(scored)

# %% [markdown]
# **Reading the paper as a whole** (MNIST, Reacher, Walker2d, HalfCheetah and FetchReach at 5
# seeds each, scored by the one rule of `renaissance.verdicts`; the tables above are the
# evidence, and where they disagree with this paragraph, they win).
#
# - *Most claims are undecided at 5 seeds, and that is the main finding about the evidence.* The
#   paper's claims rest on one run each; with 5 paired seeds and Holm's correction, most of our
#   comparisons cannot tell the arms apart. The verdict counts above say how many. The seeds-needed
#   table says which would be worth more seeds: some would settle with 8 to 22 seeds, some need 32
#   to 42, and many more than 50, where more compute would not pay at the effects we see.
# - *The central claim* (the OT-fused network ends highest, Table V and Table III) is
#   inconclusive in every section, contradicted in none. But it leans against the paper on the
#   locomotion tasks: on Walker2d and HalfCheetah the retrained parent 1 ends above the fused
#   agent in every seed, and on FetchReach the fused agent fails with a failed parent.
# - *The premise* (naive averaging is ineffective): before retraining, OT fusion is the better
#   start on Reacher and Walker2d (reproduced), undecided on HalfCheetah and FetchReach, and on
#   MNIST naive averaging leans ahead. After retraining, naive averaging ends level with OT
#   fusion in every section (inconclusive everywhere): the better start does not carry through.
#   Across the RL tasks the naive arm's IQM is even a little above the fused arm's, inside the
#   intervals, and P(fused > naive) is about one half.
# - *What reproduces* is narrower than the paper's text: the fused start learns faster than a
#   fresh network (Reacher's 15 by 200k steps, MNIST's 2 epochs, HalfCheetah's whole curve), and
#   it reaches the new agent's final return in fewer steps in most seeds. Against the retrained
#   parents, "less time and computational resources" holds only in part: against Reacher's
#   parent 1 and HalfCheetah's weak parent 2, never against Walker2d's or HalfCheetah's parent 1.
# - *What is contradicted*: the claims that the other arms are slow (MNIST's "at least 4 epochs",
#   FetchReach's "about 100,000 timesteps": some other arm is as fast), that the fused agent
#   alone passes 1000 on Walker2d or overtakes both parents on HalfCheetah, that its HalfCheetah
#   gait is the new agent's, and that its Walker2d and FetchReach curves stay above the threshold.
# - *Both protocols*: the paper's own protocol changes 7 of the 37 verdicts scored under both: 4
#   of 8 on Reacher, 1 of 7 on Walker2d, 2 of 8 on FetchReach, none on MNIST or HalfCheetah (the
#   table above lists them and the fields that differ; the section notebooks read each change).
#   Of the 7, the paper's protocol turns 2 into "reproduced" (both FetchReach ones, under its
#   dense reward) and moves 5 away from it (Reacher's 4 and Walker2d's 1). The central claim, the
#   fused agent ending highest, stays inconclusive in every section under both protocols.
# - *What the paper's protocol does to fusion*: with one shared initialisation the parents'
#   neurons stay in the order they started in, so OT moves few of them. On average it moves
#   12.2 first-layer neurons and none after on Reacher, no hidden neuron on Walker2d (only
#   actions: 2.4 of 6), 6.0 second-layer neurons on FetchReach, and nothing at all on HalfCheetah,
#   against 62.4 to 63.6 of 64 a layer under ours. Where it moves nothing (2 of 5 Walker2d seeds,
#   1 of 5 FetchReach seeds, 5 of 5 HalfCheetah seeds), the fused arm is naive averaging. Under the paper's protocol, "OT fusion against naive
#   averaging" compares two nearly identical starts, and its verdicts say little about OT.
