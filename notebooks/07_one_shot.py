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
# # One-shot fusion: a fused model worth using before any retraining?
#
# Beyond the paper. The paper uses the OT-fused network as an *initialisation*: before
# retraining, our MNIST fused model answers "no" to almost every image, and our Reacher fused
# policy earns less on the new domain than either parent. The model-merging literature (OT
# fusion, Git Re-Basin, REPAIR) offers two reasons. Matching neurons by their incoming weights
# can pair neurons that compute different things. And the average of two unrelated neurons has
# a smaller activation spread than either. `renaissance.fusion.fuse` has an option against each:
#
# - `match="activations"`: the ground cost between two neurons is the distance between their
#   activations on a batch of inputs, not between their weights;
# - `correct=True`: a REPAIR-style correction that rescales each fused neuron's pre-activation so
#   its mean and std on those inputs are the average of its two matched parents' neurons.
#
# Inputs: for MNIST, 2,000 training images of the new task (0 or 1 vs the rest); for each RL
# section, the new domain's observations from 10 deterministic episodes of each parent. We measure each variant
# on the new task before any retraining, beside each parent. The bar for a one-shot fusion worth
# using is at least the better parent's score. The section notebooks run our protocol, with the paper's own beside it.

# %% tags=["parameters"]
import os

SCALE = os.environ.get("RENAISSANCE_SCALE", "full")  # "smoke" (CI, minutes) or "full" (the paper)
# 0: only show what is finished on disk, never start training (the sixth arm: 2.5M steps at full scale)
TRAIN_MISSING = os.environ.get("RENAISSANCE_TRAIN_MISSING", "1") != "0"

# %%
from renaissance.paper import across, mnist_data, oneshot_tables, sections
from renaissance.sweeps import sweep
from renaissance.sweeps.scale import SCALES

assert SCALE in SCALES, f"RENAISSANCE_SCALE must be one of {SCALES}"

# %% [markdown]
# ## MNIST: new-task test accuracy before retraining
# The parents of the MNIST notebook (`data/results/mnist/`), one row per variant; means over seeds.
# "recall of yes" is the share of 0s and 1s the model calls "yes".

# %%
mnist_section = sections.section("mnist")
mnist_config = mnist_section.config(SCALE)
mnist_section.train_or_read(mnist_config, SCALE)  # reads the cached parents (trains them at smoke scale)
data = mnist_data.load_mnist()
mnist_results = oneshot_tables.mnist_one_shots(mnist_config, SCALE, data)
oneshot_tables.mnist_table(mnist_results)

# %% [markdown]
# ### Why activation matching moves from one machine to another
# The numbers above are cached beside each seed's results (`one_shot_v1_batch2000.json`), so a
# rerun reads them. Recomputed on another CPU, activations-OT gave other numbers: its coupling
# rests on sums of 2,000 activations, which another CPU's kernels round differently in the last
# bits. Here each seed's matching images are nudged by one part in 10^12 (four draws), far less
# than any image's own noise, and each variant is fused again: where a draw pairs other neurons,
# the coupling has near-ties that a float path decides. Weights-OT matches on the weights alone
# and reads no activation sums.

# %%
oneshot_tables.float_path_spreads(mnist_config, SCALE, ["weights-OT (paper)", "activations-OT",
                                                        "activations-OT + correction"], data)

# %% [markdown]
# ## The RL sections: new-domain reward before retraining
# Every RL section whose parents are committed, evaluated on the same 10 new-domain episodes as
# every arm "before retraining" in its notebook (so the parents' rows equal their `eval_new`
# there). Each cell is the mean return over seeds, then in how many seeds the variant reaches the
# better parent of that seed. A section whose parents are not committed yet shows as pending.

# %%
rl_configs = across.rl_configs(SCALE)
reacher = rl_configs["Reacher"]
sweep.run_sweep(reacher, SCALE, progress=False) if SCALE == "smoke" else None  # smoke: Reacher's parents
rl_results, rl_bars = oneshot_tables.rl_one_shots(rl_configs, SCALE)
oneshot_tables.rl_table(list(rl_configs), rl_bars)

# %% [markdown]
# The spread of each section's rows: the std across seeds of the mean return.

# %%
oneshot_tables.rl_spread_table(rl_bars)

# %% [markdown]
# ## Verdict

# %%
oneshot_tables.best_variants(mnist_results, rl_bars)

# %% [markdown]
# ## The best one-shot start, retrained
# A sixth Reacher arm beside the paper's five: it starts from the fusion with the best mean in the
# Reacher table above ("naive averaging + correction" at full scale) and is retrained exactly as the
# others are (500k steps, SB3's loop, the same seeds and evaluation episodes). Does a better start
# learn faster than the paper's fused agent? It runs from the committed parents and leaves the other
# jobs alone (`TaskConfig.extra_arms`).

# %%
oneshot_tables.sixth_arm(reacher, SCALE, TRAIN_MISSING)

# %% [markdown]
# **Reading the verdict at full scale** (5 seeds each; the tables above are the evidence, and
# where they disagree with this paragraph, they win).
#
# - *MNIST*: the correction is what matters. It lifts the paper's weights-OT fusion from 79.05 %
#   (near the share of "no" in the test set: it says "no" to almost everything) to 86.49 %, and
#   it helps naive averaging as much (86.61 %). Matching by activations instead of weights
#   changes little. No variant reaches the better parent (parent 1s, 89.52 %) on average, so
#   none is a one-shot fusion worth using here.
# - *Reacher*: no variant clears the bar either. The returns before retraining are small and
#   vary a lot across seeds, the parents' included (2.17 and 4.52 on the two-quadrant domain).
#   Naive averaging with the correction has the best mean, and the paper's weights-OT fusion is
#   close to parent 1.
# - *Walker2d*: here matching by weights is what matters. The paper's weights-OT fusion keeps a
#   gait (500.75), and the correction lifts it to 653.16, the best variant. Matching by
#   activations does worse (247.42, and 319.60 with the correction), and naive averaging falls at
#   once (42.16; 155.09 with the correction). No variant reaches the better parent (767.87 on the
#   new domain) in more than one seed of five.
# - *HalfCheetah*: every fusion fails. Parent 1 (stiff legs) already runs on the new domain
#   (1333.29), parent 2 less so (434.20), and the best fusion, the paper's, earns -104.83. The
#   correction does not help weight matching (-248.60 with it), but it does help activation
#   matching, which then beats weights-OT + correction (-179.48 against -248.60), though not the
#   paper's uncorrected fusion. Naive averaging is the worst (-771.92).
# - *FetchReach*: parent 2 alone (-1.88 on the new domain) is the better parent, and no fusion
#   comes close. In seeds 0 and 1 parent 1 did not learn, and the fusions with it fail. The correction helps a little on average (-21.12 with weight matching, against -23.36
#   without it), and it reaches the better parent in one seed only (weights-OT + correction).
# - *Across sections*: no one-shot fusion is worth using in the sense of the bar: none reaches the
#   better parent throughout any section (the table above counts the seeds). The correction helps where the fusion is already
#   close to a working policy (MNIST, Walker2d), and does little where it is far from one.
#   Activation matching beats weight matching only once, on HalfCheetah with the correction.
# - *The sixth arm* (naive averaging + correction, retrained): a better start did not learn
#   faster. It starts higher than the paper's fused agent (2.73 against 1.96), but its mean
#   training curve over the first 100k steps is lower (8.44 against 9.48), and so is its mean
#   over the whole 500k (13.76 against 15.30). It ends a little lower (14.86 against 15.64 after
#   retraining), and one of its 5 seeds does not reach 15. By the project's verdict rule (the
#   paired tests printed above), neither gap is decided at 5 seeds. The honest summary: on
#   Reacher the one-shot correction buys a slightly better zero-shot policy, and nothing
#   measurable after retraining.
