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
import torch
from IPython.display import Markdown, display

from renaissance.analysis import claim
from renaissance.analysis.plots import plot_bands
from renaissance.analysis.report import FullTable, mean_std
from renaissance.fusion.transport import fuse
from renaissance.paper import claims, mnist, mnist_data, numbers
from renaissance.paper.plots import plot_confusion, plot_predictions
from renaissance.sweeps.scale import SCALES

assert SCALE in SCALES, f"RENAISSANCE_SCALE must be one of {SCALES}"
config = mnist.MnistConfig.at_scale(SCALE)
config

# %% [markdown]
# ## Setup
# Table I's MNIST column is a 784-32-2 MLP. Ours is `Linear(784, 32) → ReLU → Linear(32, 2)`
# producing logits, trained with Adam (lr 1e-3) on cross-entropy, 10 epochs, batch 128,
# 10% validation split. The paper names no optimiser; `MnistConfig` records each choice.

# %%
net = mnist.make_mlp(config.hidden)
ours = tuple([net[0].in_features] + [m.out_features for m in net if isinstance(m, torch.nn.Linear)])
pd.DataFrame({"paper (Table I)": numbers.ARCHITECTURE["MNIST"], "ours": ours},
             index=["input", "hidden 1", "output"])

# %% [markdown]
# Run (or read from `data/results/mnist/`) every seed of the protocol: two parents,
# OT and naive fusion, then five retraining arms on the new task.

# %%
results = mnist.train_or_read(config, SCALE)
print(f"{len(results)} seeds; training set sizes after undersampling: {results[0]['n_train']}")

# %% [markdown]
# ## Table II: the parents on their own tasks
# Test accuracy and test loss (cross-entropy × 100, the paper's "%") on the 10,000 test
# images, labels modified the same way (no undersampling of the test set).

# %%
rows = {}
for name in ("0s", "1s"):
    acc = [r["parents"][name]["own_task_test"]["acc"] for r in results]
    loss = [r["parents"][name]["own_task_test"]["loss"] for r in results]
    rows[name] = {"paper acc (%)": numbers.MNIST_PARENTS[name]["acc"], "ours acc (%)": mean_std(acc, 100),
                  "paper loss (%)": numbers.MNIST_PARENTS[name]["loss"], "ours loss (%)": mean_std(loss, 100)}
pd.DataFrame(rows).T

# %% [markdown]
# ## The fused model before any retraining
# The paper shows only that the fused model "classifies some digits correctly but not all".
# We measure it on the new task, for OT and for naive averaging, beside the parents
# (each parent alone says "yes" to only one of the two digits).

# %%
before = {
    "OT fused": [r["fused_before_retraining"]["ot"] for r in results],
    "naive averaging": [r["fused_before_retraining"]["average"] for r in results],
    "parent 0s": [r["parents"]["0s"]["new_task_test"] for r in results],
    "parent 1s": [r["parents"]["1s"]["new_task_test"] for r in results],
}
pd.DataFrame({k: {"new-task test acc (%)": mean_std([e["acc"] for e in v], 100),
                  "recall of yes (%)": mean_std([e["confusion"][0][0] for e in v], 100),
                  "recall of no (%)": mean_std([e["confusion"][1][1] for e in v], 100)}
              for k, v in before.items()}).T

# %% [markdown]
# ### Fig. 3: predictions of the fused model without retraining
# Seed 0's parents are read back from disk and fused again here (fusion is deterministic).
# Each image is titled with the prediction; **false negatives are red**. The sample is
# the first 40 test images that are 0s or 1s plus the first 20 others.

# %%
data = mnist_data.load_mnist()
fused = fuse(mnist.load_parents(config, results[0]["seed"], SCALE), method="ot")
y_new = mnist_data.binary_labels(data["y_test"], config.new_digits)
idx = np.concatenate([np.flatnonzero(y_new == mnist_data.YES)[:40], np.flatnonzero(y_new == mnist_data.NO)[:20]])
x = torch.from_numpy(data["x_test"][idx].reshape(len(idx), -1).astype(np.float32) / 255.0)
with torch.no_grad():
    pred = fused(x).argmax(1).numpy()
fig = plot_predictions(data["x_test"][idx], y_new[idx], pred, yes=mnist_data.YES)
fig.suptitle("OT-fused model, no retraining: predicted label (false negatives in red)", y=1.01)
plt.show()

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
rows = {}
for arm in mnist.ARMS:
    acc = [r["arms"][arm]["test"]["acc"] for r in results]
    loss = [r["arms"][arm]["test"]["loss"] for r in results]
    p = numbers.MNIST_RETRAINED.get(arm, {})
    rows[arm] = {"paper acc (%)": p.get("acc", "—"), "ours acc (%)": mean_std(acc, 100),
                 "paper loss (%)": p.get("loss", "—"), "ours loss (%)": mean_std(loss, 100)}
table3 = pd.DataFrame(rows).T
table3

# %% [markdown]
# ## The speed claim
# "The fused model surpasses 95% training and 90% validation accuracy after only 2 epochs;
# it takes at least 4 epochs for the next best model." Below: per arm and seed, the first
# epoch at which both thresholds are met (`None`: not within the budget).

# %%
speed = numbers.MNIST_CLAIM
reach = mnist.epochs_to_claim(results, speed["train_acc"], speed["val_acc"])
pd.DataFrame(reach, index=[f"seed {r['seed']}" for r in results]).T

# %% [markdown]
# ## Verdict
# First the evidence, computed from the numbers above:

# %%
final_acc = {arm: np.mean([r["arms"][arm]["test"]["acc"] for r in results]) for arm in mnist.ARMS}
final_loss = {arm: np.mean([r["arms"][arm]["test"]["loss"] for r in results]) for arm in mnist.ARMS}
paper_arms = [a for a in mnist.ARMS if a in numbers.MNIST_RETRAINED]
best_acc = max(paper_arms, key=final_acc.get)
best_loss = min(paper_arms, key=final_loss.get)
fused_epochs = [e for e in reach["fused"]]
others = {a: reach[a] for a in paper_arms if a != "fused"}
fused_by_2 = sum(e is not None and e <= speed["fused_epochs"] for e in fused_epochs)
others_before_4 = {a: sum(e is not None and e < speed["next_best_epochs"] for e in v) for a, v in others.items()}
parents_acc = {n: np.mean([r["parents"][n]["own_task_test"]["acc"] for r in results]) for n in ("0s", "1s")}
print(f"Scale: {SCALE}, {len(results)} seeds.")
print(f"1. Parents (Table II): ours {parents_acc['0s']:.1%} / {parents_acc['1s']:.1%} test accuracy "
      f"vs the paper's {numbers.MNIST_PARENTS['0s']['acc']}% / {numbers.MNIST_PARENTS['1s']['acc']}%.")
print(f"2. Highest final test accuracy (Table III, paper: fused): {best_acc} "
      f"({final_acc[best_acc]:.2%}; fused {final_acc['fused']:.2%}; spread of arm means "
      f"{max(final_acc[a] for a in paper_arms) - min(final_acc[a] for a in paper_arms):.2%}).")
print(f"3. Lowest final test loss (Table III, paper: fused): {best_loss} "
      f"({100 * final_loss[best_loss]:.2f}%; fused {100 * final_loss['fused']:.2f}%).")
print(f"4. Fused meets 95%/90% by epoch {speed['fused_epochs']} in {fused_by_2}/{len(results)} seeds; "
      f"seeds in which another arm meets it before epoch {speed['next_best_epochs']}: {others_before_4}.")
print(f"5. Naive averaging (ours) final test accuracy {final_acc['naive averaging']:.2%}.")

# %% [markdown]
# The paper's claims, scored by the project's one verdict rule (`renaissance.analysis.verdicts`; README,
# "Verdicts"): per claim our statistic with its 90 % t-interval, the per-seed values and the seeds.
# The cross-task notebook shows the same rows.

# %%
scored = claims.mnist(results, config)
display(claim.table(scored))
Markdown(claim.summary(scored))

# %% [markdown]
# **Reading the verdicts**, generated from the decisions above (`claims.reading`): per claim its status, its verdict, and per test the effect with its t-interval and the seeds where the claimed order holds, so that no count here is typed by hand.

# %%
Markdown(claim.reading(scored))

# %% [markdown]
# ## The confirmatory run
# The pre-registration (`data/preregistration/plan.json`; README, "Verdicts") names fresh seeds for this section under each protocol. They are scored alone, by the same rule, beside the pilot's seeds 0-4 (`answer.beside_pilot`); a pending cell shows what the seeds finished so far give.
# Once a protocol's planned seeds are all scored, a second table sets each primary test's fresh effect
# beside what the plan expected of it: the effect it was powered for, the pilot's spread it assumed, the
# fresh seeds' spread, and the power the plan recorded (`preregistration.against_plan`).

# %%
from renaissance.paper import answer

for cell in answer.confirmatory_cells("MNIST", SCALE):
    display(cell)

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
published_config = mnist.as_published(config)
published = mnist.train_or_read(published_config, SCALE)


def acc_loss(runs, get) -> list[str]:
    """Test accuracy and loss (%) over seeds, each "mean ± std"."""
    return [mean_std([get(r)["acc"] for r in runs], 100), mean_std([get(r)["loss"] for r in runs], 100)]


rows = {}
for name in ("0s", "1s"):
    p = numbers.MNIST_PARENTS[name]
    rows[f"Table II: parent {name}"] = [f"{p['acc']} / {p['loss']}",
                                        *acc_loss(results, lambda r: r["parents"][name]["own_task_test"]),
                                        *acc_loss(published, lambda r: r["parents"][name]["own_task_test"])]
for arm in mnist.ARMS:
    p = numbers.MNIST_RETRAINED.get(arm)
    rows[f"Table III: {arm}"] = ["—" if p is None else f"{p['acc']} / {p['loss']}",
                                 *acc_loss(results, lambda r: r["arms"][arm]["test"]),
                                 *acc_loss(published, lambda r: r["arms"][arm]["test"])]
pd.DataFrame(rows, index=["paper acc / loss (%)", "ours acc (%)", "ours loss (%)", "as published acc (%)",
                          "as published loss (%)"]).T

# %%
FullTable(pd.DataFrame(claim.side_by_side(claims.mnist(results, config), claims.mnist(published, published_config))))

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
