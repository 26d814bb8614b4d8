"""The MNIST notebook's (01) tables and figures, from ``mnist.train_or_read``'s seed results.

Each function is one of 01's cells, so that the notebook holds narrative and calls:

    results = mnist.train_or_read(config, SCALE)
    mnist_tables.table_ii(results)              # the parents on their own tasks, paper beside ours
    mnist_tables.table_iii(results)             # every arm after retraining
    mnist_tables.evidence(results, reach, SCALE)   # the claims' evidence, one printed line each
"""
from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import torch

from renaissance.analysis.report import mean_std
from renaissance.fusion.transport import fuse
from renaissance.paper import mnist, mnist_data, numbers
from renaissance.paper.plots import plot_predictions

SeedResults = Sequence[Mapping[str, Any]]
"""``mnist.train_or_read``'s results: one record per seed"""
PARENT_NAMES = ("0s", "1s")


def architecture(config: mnist.MnistConfig) -> pd.DataFrame:
    """Table I's MNIST column beside our network's layer widths."""
    net = mnist.make_mlp(config.hidden)
    ours = tuple([net[0].in_features] + [m.out_features for m in net if isinstance(m, torch.nn.Linear)])
    return pd.DataFrame({"paper (Table I)": numbers.ARCHITECTURE["MNIST"], "ours": ours},
                        index=["input", "hidden 1", "output"])


def table_ii(results: SeedResults) -> pd.DataFrame:
    """Table II: each parent's test accuracy and loss (%) on its own task, the paper's beside ours."""
    rows = {}
    for name in PARENT_NAMES:
        acc = [r.parents[name]["own_task_test"]["acc"] for r in results]
        loss = [r.parents[name]["own_task_test"]["loss"] for r in results]
        rows[name] = {"paper acc (%)": numbers.MNIST_PARENTS[name]["acc"], "ours acc (%)": mean_std(acc, 100),
                      "paper loss (%)": numbers.MNIST_PARENTS[name]["loss"], "ours loss (%)": mean_std(loss, 100)}
    return pd.DataFrame(rows).T


def before_table(results: SeedResults) -> pd.DataFrame:
    """Every start on the new task before retraining: test accuracy and each class's recall (%)."""
    before = {
        "OT fused": [r.fused_before_retraining["ot"] for r in results],
        "naive averaging": [r.fused_before_retraining["average"] for r in results],
        "parent 0s": [r.parents["0s"]["new_task_test"] for r in results],
        "parent 1s": [r.parents["1s"]["new_task_test"] for r in results],
    }
    return pd.DataFrame({k: {"new-task test acc (%)": mean_std([e["acc"] for e in v], 100),
                             "recall of yes (%)": mean_std([e["confusion"][0][0] for e in v], 100),
                             "recall of no (%)": mean_std([e["confusion"][1][1] for e in v], 100)}
                         for k, v in before.items()}).T


def fused_predictions(config: mnist.MnistConfig, results: SeedResults, scale: str) -> None:
    """Fig. 3: the first seed's OT-fused model, before any retraining, on 40 "yes" and 20 "no" test
    digits of the new task (false negatives in red)."""
    data = mnist_data.load_mnist()
    fused = fuse(mnist.load_parents(config, results[0].seed, scale), method="ot")
    y_new = mnist_data.binary_labels(data["y_test"], config.new_digits)
    idx = np.concatenate([np.flatnonzero(y_new == mnist_data.YES)[:40], np.flatnonzero(y_new == mnist_data.NO)[:20]])
    x = torch.from_numpy(data["x_test"][idx].reshape(len(idx), -1).astype(np.float32) / 255.0)
    with torch.no_grad():
        pred = fused(x).argmax(1).numpy()
    fig = plot_predictions(data["x_test"][idx], y_new[idx], pred, yes=mnist_data.YES)
    fig.suptitle("OT-fused model, no retraining: predicted label (false negatives in red)", y=1.01)
    plt.show()


def table_iii(results: SeedResults) -> pd.DataFrame:
    """Table III: every arm's final test accuracy and loss (%) after retraining, the paper's beside ours."""
    rows = {}
    for arm in mnist.ARMS:
        acc = [r.arms[arm]["test"]["acc"] for r in results]
        loss = [r.arms[arm]["test"]["loss"] for r in results]
        p = numbers.MNIST_RETRAINED.get(arm, {})
        rows[arm] = {"paper acc (%)": p.get("acc", "—"), "ours acc (%)": mean_std(acc, 100),
                     "paper loss (%)": p.get("loss", "—"), "ours loss (%)": mean_std(loss, 100)}
    return pd.DataFrame(rows).T


def epochs_to_claim(results: SeedResults) -> tuple[dict[str, list[int | None]], pd.DataFrame]:
    """Per arm and seed, the first epoch at which both of the speed claim's thresholds are met
    (``None``: not within the budget), and the same as a table (a column per seed)."""
    speed = numbers.MNIST_CLAIM
    reach = mnist.epochs_to_claim(results, speed["train_acc"], speed["val_acc"])
    return reach, pd.DataFrame(reach, index=[f"seed {r.seed}" for r in results]).T


def evidence(results: SeedResults, reach: Mapping[str, Sequence[int | None]], scale: str) -> None:
    """The evidence for the section's text claims, computed from the tables above, one printed line each."""
    speed = numbers.MNIST_CLAIM
    final_acc = {arm: np.mean([r.arms[arm]["test"]["acc"] for r in results]) for arm in mnist.ARMS}
    final_loss = {arm: np.mean([r.arms[arm]["test"]["loss"] for r in results]) for arm in mnist.ARMS}
    paper_arms = [a for a in mnist.ARMS if a in numbers.MNIST_RETRAINED]
    best_acc = max(paper_arms, key=final_acc.get)
    best_loss = min(paper_arms, key=final_loss.get)
    others = {a: reach[a] for a in paper_arms if a != "fused"}
    fused_by_2 = sum(e is not None and e <= speed["fused_epochs"] for e in reach["fused"])
    others_before_4 = {a: sum(e is not None and e < speed["next_best_epochs"] for e in v) for a, v in others.items()}
    parents_acc = {n: np.mean([r.parents[n]["own_task_test"]["acc"] for r in results]) for n in PARENT_NAMES}
    print(f"Scale: {scale}, {len(results)} seeds.")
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


def _acc_loss(runs: SeedResults, get: Callable[[Mapping[str, Any]], Mapping[str, float]]) -> list[str]:
    """Test accuracy and loss (%) over seeds, each "mean ± std"."""
    return [mean_std([get(r)["acc"] for r in runs], 100), mean_std([get(r)["loss"] for r in runs], 100)]


def protocols_table(results: SeedResults, published: SeedResults) -> pd.DataFrame:
    """Tables II and III under both protocols: the paper's "acc / loss", ours, and the as-published run's."""
    rows = {}
    for name in PARENT_NAMES:
        p = numbers.MNIST_PARENTS[name]
        own = lambda r, name=name: r.parents[name]["own_task_test"]  # noqa: E731
        rows[f"Table II: parent {name}"] = [f"{p['acc']} / {p['loss']}", *_acc_loss(results, own), *_acc_loss(published, own)]
    for arm in mnist.ARMS:
        p = numbers.MNIST_RETRAINED.get(arm)
        test = lambda r, arm=arm: r.arms[arm]["test"]  # noqa: E731
        rows[f"Table III: {arm}"] = ["—" if p is None else f"{p['acc']} / {p['loss']}",
                                     *_acc_loss(results, test), *_acc_loss(published, test)]
    return pd.DataFrame(rows, index=["paper acc / loss (%)", "ours acc (%)", "ours loss (%)", "as published acc (%)",
                                     "as published loss (%)"]).T


__all__ = ["PARENT_NAMES", "SeedResults", "architecture", "before_table", "epochs_to_claim", "evidence",
           "fused_predictions", "protocols_table", "table_ii", "table_iii"]
