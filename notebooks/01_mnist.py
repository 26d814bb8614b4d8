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
# # MNIST proof of concept: does an OT-fused classifier learn a new task faster?
#
# Paper section "Proof of Concept: Image Classification Task". Two parents are trained on
# MNIST binary tasks, **0s vs rest** and **1s vs rest**, each on a training set randomly
# undersampled so that "no" has twice as many samples as "yes". They are fused neuron by
# neuron with optimal transport (`renaissance.fusion.fuse(..., method="ot")`), and the fused
# model is retrained on a **new task, 0-or-1 vs rest**, beside four other starting points:
# a new model from scratch, each original parent, and naive weight averaging (the last is
# ours: the paper reports it for the RL tasks only).
#
# The paper ran one seed. We run several; every seed trains its own parents, and each
# number below is a mean ± sample standard deviation over seeds.

# %% tags=["parameters"]
import os

SCALE = os.environ.get("RENAISSANCE_SCALE", "full")  # "smoke" (CI, seconds) or "full" (the paper)

# %%
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from renaissance.analysis import claim_tables
from renaissance.analysis.plots import plot_bands
from renaissance.analysis.report import FullTable
from renaissance.paper import answer, mnist, mnist_tables, numbers, sections
from renaissance.paper.plots import plot_confusion
from renaissance.sweeps.scale import SCALES

assert SCALE in SCALES, f"RENAISSANCE_SCALE must be one of {SCALES}"
section = sections.section("mnist")
config = section.config(SCALE)
config

# %% [markdown]
# ## Setup
# Table I's MNIST column is a 784-32-2 MLP. Ours is `Linear(784, 32) → ReLU → Linear(32, 2)`
# producing logits, trained with Adam (lr 1e-3) on cross-entropy, 10 epochs, batch 128,
# 10% validation split. The paper names no optimiser; `MnistConfig` records each choice.

# %%
mnist_tables.architecture(config)

# %% [markdown]
# Run (or read from `data/results/mnist/`) every seed of the protocol: two parents,
# OT and naive fusion, then five retraining arms on the new task.

# %%
results = mnist.train_or_read(config, SCALE)
print(f"{len(results)} seeds; training set sizes after undersampling: {results[0].n_train}")

# %% [markdown]
# ## Table II: the parents on their own tasks
# Test accuracy and test loss (cross-entropy × 100, the paper's "%") on the 10,000 test
# images, labels modified the same way (no undersampling of the test set).

# %%
mnist_tables.table_ii(results)

# %% [markdown]
# ## The fused model before any retraining
# The paper shows only that the fused model "classifies some digits correctly but not all".
# We measure it on the new task, for OT and for naive averaging, beside the parents
# (each parent alone says "yes" to only one of the two digits).

# %%
mnist_tables.before_table(results)

# %% [markdown]
# ### Fig. 3: predictions of the fused model without retraining
# Seed 0's parents are read back from disk and fused again here (fusion is deterministic).
# Each image is titled with the prediction; **false negatives are red**. The sample is
# the first 40 test images that are 0s or 1s plus the first 20 others.

# %%
mnist_tables.fused_predictions(config, results, SCALE)

# %% [markdown]
# ## After retraining on 0-or-1 vs rest
# ### Fig. 4: confusion matrix of the fused model
# Normalised per true label on the 10,000 test images; ours is the mean over seeds.

# %%
fig, axes = plt.subplots(1, 2, figsize=(7, 3))
plot_confusion(axes[0], np.array(numbers.MNIST_CONFUSION_FUSED), title="paper (fused, retrained)")
plot_confusion(axes[1], mnist.mean_confusion(results, "fused"), title=f"ours (fused, mean of {len(results)} seeds)")
fig.tight_layout()
plt.show()

# %% [markdown]
# ### Fig. 6: accuracy over the retraining epochs
# Lines are means over seeds, bands 95 % t intervals (mean ± t(0.975, n - 1) standard errors across
# the n seeds), clipped to the seeds' own range.
# Training accuracy is the running average over each epoch's batches (as Keras reports it);
# validation accuracy is measured at the end of each epoch, and at epoch 0 before any step
# (the starting point each arm brings to the new task).

# %%
epochs = np.arange(1, config.epochs + 1)
fig, axes = plt.subplots(1, 2, figsize=(12, 4))
plot_bands(axes[0], epochs, mnist.curves(results, "train_acc"), "training accuracy", "epoch",
           ours=("naive averaging",), threshold=numbers.MNIST_CLAIM["train_acc"])
plot_bands(axes[1], np.arange(config.epochs + 1), mnist.curves(results, "val_acc", with_epoch0=True),
           "validation accuracy", "epoch", ours=("naive averaging",), threshold=numbers.MNIST_CLAIM["val_acc"])
fig.suptitle("Retraining on 0-or-1 vs rest")
fig.tight_layout()
plt.show()

# %% [markdown]
# ## Table III: final test accuracy and loss after retraining

# %%
mnist_tables.table_iii(results)

# %% [markdown]
# ## The speed claim
# "The fused model surpasses 95% training and 90% validation accuracy after only 2 epochs;
# it takes at least 4 epochs for the next best model." Below: per arm and seed, the first
# epoch at which both thresholds are met (`None`: not within the budget).

# %%
reach, reach_table = mnist_tables.epochs_to_claim(results)
reach_table

# %% [markdown]
# ## Verdict
# The answer is the pre-registered confirmatory run: the paper's primary claims scored on the plan's
# fresh seeds under our protocol and the paper's own, each cell the registered label → the amended one
# where they differ (`answer.section_answer`; `docs/verdicts.md` says how a label is decided, and "The
# confirmatory run" below has every comparison). The pilot's verdicts follow, on its seeds 0-4.

# %%
FullTable(answer.section_answer(section.title, SCALE))

# %% [markdown]
# ### The pilot (seeds 0-4)
# First the evidence, computed from the numbers above:

# %%
mnist_tables.evidence(results, reach, SCALE)

# %% [markdown]
# The paper's claims, scored by the project's one verdict rule (`renaissance.analysis.verdicts`;
# `docs/verdicts.md`): per claim our statistic with its 90 % t-interval, the per-seed values and the seeds.
# The cross-task notebook shows the same rows.

# %%
scored = section.score(results, config)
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
from renaissance.paper import answer

display(*answer.confirmatory_cells("MNIST", SCALE))

# %% [markdown]
# **Reading what the verdicts rest on** (the tables above are the evidence, and where they disagree with this paragraph, they win).
#
# - *Parents (Table II)*: our parents are more accurate than the paper's and their test loss is
#   several times lower. The paper's losses may come from the author's set-up (see the next
#   section: it trains otherwise than the text lets one guess).
# - *Fused model before retraining*: the paper's "classifies some digits correctly but not all"
#   holds only loosely. Our OT-fused parents answer "no" to almost every image, so their accuracy
#   on the new task sits near the share of "no" in the test set.
# - *Speed*: the paper's "2 epochs" is not a sign that the fused start learns faster: a model from
#   scratch meets both thresholds as early (the speed claim's second part above).

# %% [markdown]
# ## The paper's own protocol, beside ours
# The author's classifier notebook (`classification_nn_fusion.ipynb`, Keras) trains otherwise than
# the paper's text lets one guess: plain SGD at 0.01, sigmoid hidden units, raw 0-255 pixels, and
# each parent's data without the other parent's digit. It fuses as its RL notebook does: the
# output layer aligned too, neurons matched on their weights alone, its re-ordering of the next
# layer, and the fused biases left at the fresh layers' zeros. `mnist.as_published` sets all of
# it (the seeds, the undersampling and our torch training loop stay ours).

# %%
published_config = section.config(SCALE, "published")
published = section.train_or_read(published_config, SCALE)
mnist_tables.protocols_table(results, published)

# %%
FullTable(pd.DataFrame(claim_tables.side_by_side(scored, section.score(published, published_config))))

# %% [markdown]
# **Reading the two protocols** (5 seeds each; the tables above are the evidence).
#
# - The author's set-up trains worse models: test losses of about 5 % against our 3 %, closer to
#   the paper's 8-10 % but still below them, and accuracies a few tenths of a percent lower. Its
#   parents are as accurate as ours on their own tasks.
# - It changes no verdict. Under both protocols the arms end within a few tenths of a percent of
#   each other, the fused model is not decidedly ahead of the retrained parents (the verdicts
#   above), and every arm meets the speed thresholds by epoch 2. The paper's
#   Table III ranking does not come from the training set-up its notebook shows.
