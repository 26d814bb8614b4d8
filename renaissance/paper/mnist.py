"""MNIST for the proof of concept: the fusion protocol, its models and its summaries.

Protocol (paper, "Proof of Concept: Image Classification Task"): parent A learns 0s vs
rest, parent B 1s vs rest, each on a training set randomly undersampled so that "no"
has twice as many samples as "yes"; both are fused (OT and naive averaging) and every
arm is then retrained on 0-or-1 vs rest. ``train_or_read_seed`` is one seed of the whole protocol
and caches its result; ``train_or_read`` runs all seeds of a config. The data and the binary
tasks are ``renaissance.paper.mnist_data``'s.

Length: the whole proof-of-concept protocol (config, model, training loop, fusion, per-seed cache);
its tables are ``mnist_tables``, its data ``mnist_data``.
"""
from __future__ import annotations

import copy
import dataclasses
import sys
import time
from collections.abc import Collection
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from renaissance.fusion.transport import fuse
from renaissance.paper.mnist_data import NO, PIXELS, YES, TaskData, load_mnist, make_task, mnist_path, prepare_mnist
from renaissance.rl import seeds, taskconfig
from renaissance.rl.docfields import document_fields
from renaissance.sweeps import cache
from renaissance.sweeps.progress import progress_bar

# ---------------------------------------------------------------------------
# Model, training, evaluation
# ---------------------------------------------------------------------------

ACTIVATIONS = {"relu": nn.ReLU, "sigmoid": nn.Sigmoid}


def make_mlp(hidden: int = 32, seed: int = 0, activation: str = "relu") -> nn.Sequential:
    """The paper's 784-32-2 classifier (Table I): Linear, ``activation``, Linear; outputs are logits."""
    if activation not in ACTIVATIONS:
        raise ValueError(f"activation must be one of {sorted(ACTIVATIONS)}, got {activation!r}")
    torch.manual_seed(seed)
    return nn.Sequential(nn.Linear(784, hidden), ACTIVATIONS[activation](), nn.Linear(hidden, 2))


@torch.no_grad()
def evaluate(model: nn.Module, x: torch.Tensor, y: torch.Tensor) -> dict[str, Any]:
    """Accuracy, mean cross-entropy, and the confusion matrix normalised per true label.

    ``confusion[i][j]`` = fraction of true class ``i`` predicted as ``j``, rows/cols ordered (yes, no).
    """
    model.eval()
    logits = model(x)
    loss = nn.functional.cross_entropy(logits, y).item()
    pred = logits.argmax(1)
    order = (YES, NO)
    conf = [[float(((y == t) & (pred == p)).sum() / max(int((y == t).sum()), 1)) for p in order] for t in order]
    return {"acc": float((pred == y).float().mean()), "loss": loss, "confusion": conf}


OPTIMIZERS = {"adam": torch.optim.Adam, "sgd": torch.optim.SGD}


def train(model: nn.Module, data: TaskData, epochs: int, batch_size: int, lr: float, seed: int,
          desc: str = "train", optimizer: str = "adam") -> dict[str, list[float]]:
    """Adam (or plain SGD: ``optimizer="sgd"``) on cross-entropy; returns per-epoch curves.

    ``train_acc``/``train_loss`` are running averages over the epoch's batches (as Keras
    reports them); ``val_*`` are measured after each epoch. ``val_acc_before`` is the
    validation accuracy at epoch 0, before any step.
    """
    gen = torch.Generator().manual_seed(seed)
    if optimizer not in OPTIMIZERS:
        raise ValueError(f"optimizer must be one of {sorted(OPTIMIZERS)}, got {optimizer!r}")
    opt = OPTIMIZERS[optimizer](model.parameters(), lr=lr)
    curves: dict[str, Any] = {"train_acc": [], "train_loss": [], "val_acc": [], "val_loss": []}
    curves["val_acc_before"] = evaluate(model, data.x_val, data.y_val)["acc"]
    n = len(data.y_train)
    for _ in progress_bar(range(epochs), desc=desc, leave=False):
        model.train()
        perm = torch.randperm(n, generator=gen)
        correct, total_loss = 0, 0.0
        for i in range(0, n, batch_size):
            idx = perm[i:i + batch_size]
            logits = model(data.x_train[idx])
            loss = nn.functional.cross_entropy(logits, data.y_train[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
            correct += int((logits.argmax(1) == data.y_train[idx]).sum())
            total_loss += loss.item() * len(idx)
        curves["train_acc"].append(correct / n)
        curves["train_loss"].append(total_loss / n)
        val = evaluate(model, data.x_val, data.y_val)
        curves["val_acc"].append(val["acc"])
        curves["val_loss"].append(val["loss"])
    return curves


# ---------------------------------------------------------------------------
# The protocol
# ---------------------------------------------------------------------------

#: Retraining arms, in the order of the paper's figure; "naive averaging" is ours.
ARMS = ("new", "fused", "original 0s", "original 1s", "naive averaging")


@dataclass(frozen=True)
class MnistConfig:
    """The MNIST proof of concept. Defaults are the paper's values unless a comment says otherwise."""

    hidden: int = 32
    """hidden width of the 784-H-2 MLP (Table I: 32)"""
    epochs: int = 10
    """training epochs for parents and for each retraining arm (paper: 10)"""
    batch_size: int = 128
    """minibatch size (paper: 128)"""
    val_fraction: float = 0.1
    """validation split (paper: 10%). Ours is a random 10% of the undersampled set; Keras'
    validation_split would take the last 10%, which after class-sorted undersampling is one class."""
    no_per_yes: float = 2.0
    """undersampling ratio: "no" samples per "yes" sample (paper: 2)"""
    lr: float = 1e-3
    """Adam learning rate. The paper gives no optimiser; Adam at 1e-3 is the Keras default it most likely used."""
    parent_digits: tuple[tuple[int, ...], tuple[int, ...]] = ((0,), (1,))
    """"yes" digits of parent A and parent B"""
    new_digits: tuple[int, ...] = (0, 1)
    """"yes" digits of the new task"""
    train_fraction: float = 1.0
    """fraction of the 60,000 training images used (1.0 = paper; smoke scale uses less)"""
    seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    equivalence_margin: float = 0.1
    """analysis only, never in the cache key: the practical margin (test accuracy, percentage points)
    of the verdicts' equivalence test. Table III prints accuracies to 0.1 %, its smallest difference:
    10 of the 10,000 test images"""
    """seeds; each trains its own parents. The paper ran one, we run five for spread."""

    # How the paper's author ran it (julia-lina-tan/rl-policy-fusion, classification_nn_fusion.ipynb,
    # Keras). Defaults are ours and stay out of the cache key; ``as_published`` sets the notebook's.
    optimizer: str = "adam"
    """"adam" (ours) or "sgd": the notebook compiles with ``optimizer="sgd"`` (Keras: plain SGD at 0.01)"""
    activation: str = "relu"
    """hidden units: "relu" (ours) or "sigmoid" (the notebook's ``Dense(32, activation='sigmoid')``)"""
    pixels: str = "unit"
    """"unit" (0-1, ours) or "raw" (0-255: the notebook feeds ``load_data()``'s pixels as they are)"""
    drop_other_digit: bool = False
    """remove each parent's training images of the other parent's digit (the notebook's ``to_remove``)"""
    fusion: str = "ours"
    """"ours": ``fusion.fuse`` as documented; "notebook": the output layer aligned too, neurons
    matched on weights alone, the notebook's re-ordering, and the fused biases at the fresh Keras
    layers' zeros (the notebook sets only the weight matrices)"""

    @classmethod
    def at_scale(cls, scale: str) -> "MnistConfig":
        if scale == "full":
            return cls()
        if scale == "smoke":
            return cls(epochs=3, train_fraction=0.1, seeds=(0, 1))
        raise ValueError(f"unknown scale {scale!r}: expected 'smoke' or 'full'")

    def key(self) -> str:
        """Cache key of one seed's job: every field but ``seeds``; the author's-protocol fields only
        when they are not ours (so results made before they existed keep their key)."""
        d = dataclasses.asdict(self)
        d.pop("seeds")
        d.pop("equivalence_margin")  # the analysis's, not the training's
        for name, default in MNIST_PROTOCOL_DEFAULTS.items():
            if d[name] == default:
                d.pop(name)
        return taskconfig.config_key(d)

    def __post_init__(self) -> None:
        for name, choices in (("optimizer", OPTIMIZERS), ("activation", ACTIVATIONS), ("pixels", PIXELS),
                              ("fusion", ("ours", "notebook"))):
            if getattr(self, name) not in choices:
                raise ValueError(f"{name} must be one of {sorted(choices)}, got {getattr(self, name)!r}")


document_fields(MnistConfig)

MNIST_PROTOCOL_DEFAULTS = {"optimizer": "adam", "activation": "relu", "pixels": "unit", "drop_other_digit": False,
                           "fusion": "ours"}
#: The author's notebook's values (lr: Keras' SGD default, 0.01).
MNIST_PUBLISHED = {"optimizer": "sgd", "lr": 0.01, "activation": "sigmoid", "pixels": "raw", "drop_other_digit": True,
                   "fusion": "notebook"}


def as_published(config: MnistConfig) -> MnistConfig:
    """``config`` with the author's notebook's training and fusion (``MNIST_PUBLISHED``)."""
    return dataclasses.replace(config, **MNIST_PUBLISHED)


def config_at(scale: str = "full", protocol: str = "ours", only: Collection[str] | None = None) -> MnistConfig:
    """The section's config at ``scale`` under ``protocol`` ("ours", or "published": ``as_published``)."""
    if protocol not in ("ours", "published"):
        raise ValueError(f"unknown protocol {protocol!r}: expected one of ('ours', 'published')")
    if only is not None:
        raise ValueError("MNIST's paper protocol is taken whole: only picks differences of the RL sections' protocol")
    config = MnistConfig.at_scale(scale)
    return as_published(config) if protocol == "published" else config


def fuse_parents(config: MnistConfig, parents: list[nn.Sequential], method: str) -> nn.Sequential:
    """The parents fused by ``method`` ("ot" or "average"), as ``config.fusion`` says."""
    if config.fusion == "ours":
        return fuse(parents, method=method)
    fused = fuse(parents, method=method, align_output=True, bias_in_cost=False, reorder="notebook")
    with torch.no_grad():
        for m in fused:
            if isinstance(m, nn.Linear):
                m.bias.zero_()  # Keras' fresh Dense layers: only their kernels were replaced
    return fused


@document_fields
@dataclass(frozen=True)
class MnistResult:
    """One MNIST seed's ``result.json``: the whole protocol of that seed (MNIST's counterpart of
    ``renaissance.rl.results.JobResult``, which holds one job). Read from and written to the same
    JSON: ``MnistResult.from_json(d).to_json() == d``."""

    seed: int
    """the seed"""
    scale: str
    """the scale it ran at ("smoke", "full", ...)"""
    config: dict[str, Any]
    """the ``MnistConfig`` it ran, as ``dataclasses.asdict`` gives it"""
    parents: dict[str, dict[str, Any]]
    """per parent ("0s", "1s"): ``own_task_test`` and ``new_task_test`` (``acc``, ``loss``, ``confusion``) and ``curves``"""
    fused_before_retraining: dict[str, dict[str, Any]]
    """per fusion ("ot", "average"): the fused network's test on the new task before retraining"""
    arms: dict[str, dict[str, Any]]
    """per arm (``ARMS``): its retraining ``curves`` (per epoch) and its ``test`` after retraining"""
    seconds: float
    """wall seconds of the whole seed"""
    n_train: dict[str, Any]
    """training-set sizes: ``parents`` (one per parent) and ``new``"""

    @classmethod
    def from_json(cls, record: dict[str, Any]) -> "MnistResult":
        """The result of one MNIST ``result.json``; a missing or unknown key is an error."""
        names = [f.name for f in dataclasses.fields(cls)]
        if set(record) != set(names):
            raise ValueError(f"not an MNIST seed's result.json: missing {sorted(set(names) - set(record))}, "
                             f"unknown {sorted(set(record) - set(names))}")
        return cls(**record)

    def to_json(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def seed_dir(config: MnistConfig, seed: int, scale: str) -> Path:
    return cache.results_dir() / "mnist" / scale / config.key() / f"seed{seed}"


def train_or_read_seed(config: MnistConfig, seed: int, scale: str, mnist: dict[str, np.ndarray] | None = None,
                       force: bool = False) -> MnistResult:
    """One seed of the protocol; cached in ``seed_dir`` (parents' weights and ``result.json``)."""
    out = seed_dir(config, seed, scale)
    done = out / "result.json"
    if done.exists() and not force:
        return MnistResult.from_json(cache.read_json(done))
    mnist = load_mnist() if mnist is None else mnist
    t0 = time.perf_counter()
    others = [tuple(d for d in config.parent_digits[1 - i]) if config.drop_other_digit else () for i in range(2)]
    tasks = [make_task(mnist, d, config.no_per_yes, config.val_fraction, seed, config.train_fraction, config.pixels, o)
             for d, o in zip(config.parent_digits, others)]
    new_task = make_task(mnist, config.new_digits, config.no_per_yes, config.val_fraction, seed, config.train_fraction,
                         config.pixels)
    kw = dict(epochs=config.epochs, batch_size=config.batch_size, lr=config.lr, optimizer=config.optimizer)

    parents, parent_results = [], {}
    for i, (digits, task) in enumerate(zip(config.parent_digits, tasks)):
        name = "".join(map(str, digits)) + "s"
        net = make_mlp(config.hidden, seed=seeds.mnist_net_seed(seed, i), activation=config.activation)
        curves = train(net, task, seed=seed, desc=f"parent {name}", **kw)
        parents.append(net)
        parent_results[name] = {
            "own_task_test": evaluate(net, task.x_test, task.y_test),
            "new_task_test": evaluate(net, new_task.x_test, new_task.y_test),
            "curves": curves,
        }
        cache.atomic_torch_save(out / f"parent_{name}.pt", net.state_dict())

    fused_ot = fuse_parents(config, parents, "ot")
    fused_avg = fuse_parents(config, parents, "average")
    before = {"ot": evaluate(fused_ot, new_task.x_test, new_task.y_test),
              "average": evaluate(fused_avg, new_task.x_test, new_task.y_test)}

    inits = {
        "new": make_mlp(config.hidden, seed=seeds.mnist_net_seed(seed, None), activation=config.activation),
        "fused": fused_ot, "original 0s": parents[0], "original 1s": parents[1], "naive averaging": fused_avg,
    }
    arms = {}
    for arm in ARMS:
        net = copy.deepcopy(inits[arm])
        curves = train(net, new_task, seed=seed + 1, desc=arm, **kw)
        arms[arm] = {"curves": curves, "test": evaluate(net, new_task.x_test, new_task.y_test)}

    result = MnistResult(seed=seed, scale=scale, config=dataclasses.asdict(config), parents=parent_results,
                         fused_before_retraining=before, arms=arms, seconds=time.perf_counter() - t0,
                         n_train={"parents": [len(t.y_train) for t in tasks], "new": len(new_task.y_train)})
    cache.atomic_write_json(done, result.to_json())
    return result


def train_or_read(config: MnistConfig, scale: str) -> list[MnistResult]:
    """All seeds of ``config``; finished seeds are read from the cache."""
    mnist = None
    results = []
    for seed in progress_bar(config.seeds, desc="MNIST seeds"):
        if mnist is None and not (seed_dir(config, seed, scale) / "result.json").exists():
            mnist = load_mnist()
        results.append(train_or_read_seed(config, seed, scale, mnist))
    return results


def read_results(config: MnistConfig, scale: str = "full") -> list[MnistResult]:
    """The finished seeds' results of ``config``, read from the cache; nothing is trained."""
    done = tuple(s for s in config.seeds if (seed_dir(config, s, scale) / "result.json").exists())
    return train_or_read(dataclasses.replace(config, seeds=done), scale) if done else []


def load_parents(config: MnistConfig, seed: int, scale: str) -> list[nn.Sequential]:
    """The cached parents of one seed (run ``train_or_read_seed`` first)."""
    nets = []
    for i, digits in enumerate(config.parent_digits):
        net = make_mlp(config.hidden, activation=config.activation)
        path = seed_dir(config, seed, scale) / f"parent_{''.join(map(str, digits))}s.pt"
        net.load_state_dict(torch.load(path, weights_only=True))
        nets.append(net)
    return nets


def first_epoch_reaching(curves: dict[str, list[float]], train_acc: float, val_acc: float) -> int | None:
    """First epoch (1-based) at which train and validation accuracy both reach the thresholds, else None."""
    for e, (tr, va) in enumerate(zip(curves["train_acc"], curves["val_acc"]), start=1):
        if tr >= train_acc and va >= val_acc:
            return e
    return None


# ---------------------------------------------------------------------------
# Summaries over seeds (what the notebook shows)
# ---------------------------------------------------------------------------

def curves(results: list[MnistResult], key: str, with_epoch0: bool = False) -> dict[str, np.ndarray]:
    """``{arm: (n_seeds, epochs)}`` array of one curve (``train_acc``, ``val_acc``, ...).

    ``with_epoch0`` prepends the value before any retraining (``val_acc`` only), giving
    ``(n_seeds, epochs + 1)``.
    """
    def row(c: dict[str, Any]) -> list[float]:
        return ([c[key + "_before"]] if with_epoch0 else []) + c[key]
    return {arm: np.array([row(r.arms[arm]["curves"]) for r in results]) for arm in ARMS}


def epochs_to_claim(results: list[MnistResult], train_acc: float, val_acc: float) -> dict[str, list[int | None]]:
    """Per arm, per seed: first epoch with train >= ``train_acc`` and val >= ``val_acc`` (None: never)."""
    return {arm: [first_epoch_reaching(r.arms[arm]["curves"], train_acc, val_acc) for r in results]
            for arm in ARMS}


def mean_confusion(results: list[MnistResult], arm: str) -> np.ndarray:
    """Mean over seeds of an arm's normalised test confusion matrix, ``(2, 2)`` rows/cols (yes, no)."""
    return np.mean([r.arms[arm]["test"]["confusion"] for r in results], axis=0)


if __name__ == "__main__":
    if sys.argv[1:] == ["prepare"]:
        if mnist_path().exists():
            load_mnist()
            print(f"{mnist_path()} present and verified")
        else:
            print(f"wrote {prepare_mnist()}")
    else:
        sys.exit("usage: python -m renaissance.paper.mnist prepare")
