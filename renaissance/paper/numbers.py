"""Numbers the paper reports (../shared/paper/renaissance_robot.tex), quoted for side-by-side tables.

These are the paper's values, never ours: notebooks print them beside what we measure.
"""

#: Table I: layer widths (input, hidden..., output) per task.
ARCHITECTURE = {
    "MNIST": (784, 32, 2),
    "Reacher": (9, 64, 64, 2),
    "Walker2d": (22, 64, 64, 6),
    "HalfCheetah": (26, 64, 64, 6),
    "FetchReach": (16, 64, 64, 4),
}

#: Table II: parents' test accuracy (%) and test loss (%, i.e. cross-entropy x 100) on their own task.
MNIST_PARENTS = {"0s": {"acc": 98.1, "loss": 10.7}, "1s": {"acc": 99.0, "loss": 8.32}}

#: Table III: final test accuracy (%) and loss (%) after 10 retraining epochs on 0-or-1 vs rest.
MNIST_RETRAINED = {
    "new": {"acc": 97.5, "loss": 9.75},
    "fused": {"acc": 98.3, "loss": 7.96},
    "original 0s": {"acc": 97.9, "loss": 9.04},
    "original 1s": {"acc": 97.9, "loss": 10.1},
}

#: Fig. "confusion matrix": fused model after retraining, normalised per true label, rows/cols (yes, no).
MNIST_CONFUSION_FUSED = [[0.99, 0.01], [0.07, 0.93]]

#: Text claim: fused passes these accuracies after 2 epochs; the next best needs at least 4.
MNIST_CLAIM = {"train_acc": 0.95, "val_acc": 0.90, "fused_epochs": 2, "next_best_epochs": 4}

#: Table IV: parents' mean episode reward +- std over 10 evaluation episodes.
PARENTS = {
    "Reacher": {"first": (20.10, 6.80), "second": (19.57, 10.06)},
    "Walker2d": {"first": (660.80, 420.96), "second": (728.28, 340.60)},
    "HalfCheetah": {"first": (2258.43, 642.28), "second": (2013.14, 8.02)},
    "FetchReach": {"first": (-2.69, 0.19), "second": (-1.48, 0.07)},
}

#: Table V: mean episode reward +- std over 10 evaluation episodes after retraining.
RETRAINED = {
    "Reacher": {"new": (16.64, 9.51), "fused": (17.05, 7.37), "parent 1": (15.17, 8.03),
                "parent 2": (16.59, 7.92), "naive averaging": (15.09, 8.08)},
    "Walker2d": {"new": (972.02, 5.88), "fused": (1520.59, 232.58), "parent 1": (1000.34, 24.44),
                 "parent 2": (822.42, 345.61), "naive averaging": (580.29, 420.92)},
    "HalfCheetah": {"new": (2244.47, 898.70), "fused": (2810.22, 29.93), "parent 1": (2750.57, 52.82),
                    "parent 2": (2500.23, 444.02), "naive averaging": (1853.18, 1312.92)},
    "FetchReach": {"new": (-5.38, 4.03), "fused": (-5.05, 3.4), "parent 1": (-7.13, 3.73),
                   "parent 2": (-5.95, 3.69), "naive averaging": (-8.03, 3.47)},
}

#: Text claims on retraining speed: the fused agent's steps to the section's threshold, and the next
#: best's. The threshold itself (15 and -2.5) is the section config's ``threshold`` (``configs``).
SPEED_CLAIMS = {
    "Reacher": {"fused_steps": 200_000, "next_best_steps": 350_000},
    "FetchReach": {"fused_steps": 25_000, "next_best_steps": 100_000},
}

#: Our job names to the rows of the paper's Table IV (parents) and Table V (arms): the one map.
PARENT_ROWS = {"parent 1": "first", "parent 2": "second"}
ARM_ROWS = {"new": "new", "fused": "fused", "original 1": "parent 1", "original 2": "parent 2",
            "naive averaging": "naive averaging"}
