"""One-shot fusion: how good is a fused model on the new task *before* any retraining?

The paper's fusion matches neurons by their incoming weights and averages them (``"weights-OT"``).
The model-merging literature knows two reasons why such a model can be poor on its own: weight
matching can pair neurons that compute different things, and averaging two unrelated neurons
shrinks their activations' spread. So beside the paper's fusion we measure activation matching
(``fuse(match="activations")``), the REPAIR-style correction (``fuse(correct=True)``), both, and
naive averaging with and without the correction, against each parent, on the new task.

Inputs for matching and correction: for MNIST, a batch of the new task's training images; for
an RL section, observations of the new domain from the parents' own deterministic rollouts
(episodes seeded apart from the evaluation episodes). Evaluation is exactly the protocol's
"before retraining" evaluation (same episodes), so the parents' numbers here equal their
``eval_new`` in the sweep's results.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd
import torch

from renaissance.fusion.observations import merge_stats
from renaissance.fusion.policies import fuse_policies
from renaissance.fusion.transport import fuse
from renaissance.paper import mnist, mnist_data
from renaissance.paper.configs import PARENTS
from renaissance.rl import seeds
from renaissance.rl.episodes import evaluate
from renaissance.rl.protocol import one_shot_inputs
from renaissance.rl.taskconfig import ONE_SHOT_VARIANTS, TaskConfig, kw
from renaissance.sweeps import cache
from renaissance.sweeps.folder import SweepFolder

VARIANTS = ONE_SHOT_VARIANTS  # name -> options of ``fusion.fuse`` / ``policies.fuse_policies``
VERSION = 1  # of the procedure; part of the cache file name


def alone(parent: str) -> str:
    """The row of parent ``parent`` evaluated alone, beside the fusions (``VARIANTS``' rows)."""
    return f"{parent} alone"


def rl_one_shot(task: TaskConfig, scale: str, seed: int) -> dict[str, list[float]]:
    """New-domain evaluation returns of each parent and each ``VARIANTS`` fusion of seed ``seed``'s
    parents (cached next to the seed's jobs)."""
    run = SweepFolder(task, scale)

    def returns() -> dict[str, list[float]]:
        parents = [run.model(seed, p) for p in PARENTS]
        new_kwargs = kw(task.new_kwargs)
        inputs = one_shot_inputs(task, parents)
        first = seeds.new_domain_episodes(seed)  # the arms' "before retraining" episodes
        out = {alone(p): evaluate(m, task.env_id, new_kwargs, task.eval_episodes, first, s)
               for p, (m, s) in zip(PARENTS, parents)}
        normalizers = [s for _, s in parents] if task.ppo.normalize_obs else None
        stats = merge_stats(normalizers) if normalizers is not None else None  # what every fusion reads with
        for name, options in VARIANTS.items():
            fused = fuse_policies([m for m, _ in parents], normalizers=normalizers, inputs=inputs, **options)
            out[name] = evaluate(fused, task.env_id, new_kwargs, task.eval_episodes, first, stats)
        return out

    return run.derived(seed, f"one_shot_v{VERSION}.json", returns)


def _mnist_inputs(config: mnist.MnistConfig, seed: int, batch: int, data: dict[str, np.ndarray] | None):
    data = mnist_data.load_mnist() if data is None else data
    task = mnist_data.make_task(data, config.new_digits, config.no_per_yes, config.val_fraction, seed, config.train_fraction)
    inputs = task.x_train[torch.randperm(len(task.x_train), generator=torch.Generator().manual_seed(seed))[:batch]]
    return task, inputs


def mnist_one_shot(config: mnist.MnistConfig, scale: str, seed: int, batch: int = 2000,
                   data: dict[str, np.ndarray] | None = None) -> dict[str, dict[str, Any]]:
    """New-task test accuracy, loss and confusion of each parent and each ``VARIANTS`` fusion of
    seed ``seed``'s MNIST parents; matching and correction use ``batch`` new-task training images.

    Cached beside the seed's results (``one_shot_v<VERSION>.json``), as the RL sections' are: the
    activation coupling depends on the CPU's float rounding (``float_path_spread``), so a machine
    reads the committed numbers rather than its own recomputation."""
    path = mnist.seed_dir(config, seed, scale) / f"one_shot_v{VERSION}_batch{batch}.json"
    if path.exists():
        return cache.read_json(path)
    task, inputs = _mnist_inputs(config, seed, batch, data)
    parents = mnist.load_parents(config, seed, scale)
    names = ["".join(map(str, d)) + "s" for d in config.parent_digits]
    out = {alone(f"parent {n}"): mnist.evaluate(p, task.x_test, task.y_test) for n, p in zip(names, parents)}
    for name, options in VARIANTS.items():
        out[name] = mnist.evaluate(fuse(parents, inputs=inputs, **options), task.x_test, task.y_test)
    cache.atomic_write_json(path, out)
    return out


def float_path_spread(config: mnist.MnistConfig, scale: str, seed: int, variants: Sequence[str],
                      relative: float = 1e-12, draws: int = 4, batch: int = 2000,
                      data: dict[str, np.ndarray] | None = None) -> dict[str, dict[str, float]]:
    """How far a fusion's new-task accuracy moves when its matching inputs move by one part in
    ``1 / relative`` (each input value times ``1 + relative * noise``, ``draws`` draws): a stand-in
    for another CPU's float rounding, which differs from this one's in the last bits (about 1e-16)
    of every sum. Per variant: the accuracy (%) unperturbed, the lowest and highest over the
    draws, the test loss (%, as ``mnist_bar``) and its largest shift, and the draws whose coupling
    moved (fused weights apart by more than 1e-6)."""
    task, inputs = _mnist_inputs(config, seed, batch, data)
    parents = mnist.load_parents(config, seed, scale)
    out = {}
    for name in variants:
        options = VARIANTS[name]
        base_model = fuse(parents, inputs=inputs, **options)
        first = mnist.evaluate(base_model, task.x_test, task.y_test)
        base, base_loss = 100 * first["acc"], 100 * first["loss"]
        accs, losses, moved = [], [], 0
        for d in range(draws):
            noise = torch.randn(inputs.shape, generator=torch.Generator().manual_seed(1000 + d), dtype=torch.float64)
            nudged = inputs.double() * (1 + relative * noise)  # matched in float64, as fuse computes activations
            model = fuse(parents, inputs=nudged, **options)
            result = mnist.evaluate(model, task.x_test, task.y_test)
            accs.append(100 * result["acc"])
            losses.append(100 * result["loss"])
            # a coupling that moved pairs other neurons: weights apart by far more than the nudge
            with torch.no_grad():
                moved += any(float((a - b).abs().max()) > 1e-6 for a, b in zip(model.parameters(), base_model.parameters()))
        out[name] = {"accuracy": base, "lowest": min(accs), "highest": max(accs), "loss": base_loss,
                     "largest loss shift": max(abs(x - base_loss) for x in losses), "draws": draws,
                     "draws whose coupling moved": moved}
    return out


def spread_table(spread: dict[int, dict[str, dict[str, float]]]) -> pd.DataFrame:
    """``float_path_spread`` over seeds, per variant: the draws whose coupling moved ("k of n") and
    the largest accuracy shift (percentage points) any draw of any seed made."""
    names = list(next(iter(spread.values()))) if spread else []
    rows = {}
    for n in names:
        per = [s[n] for s in spread.values()]
        moved, draws = sum(p["draws whose coupling moved"] for p in per), sum(p["draws"] for p in per)
        shift = max(max(abs(p["lowest"] - p["accuracy"]), abs(p["highest"] - p["accuracy"])) for p in per)
        rows[n] = {"draws whose coupling moved": f"{moved} of {draws}", "largest accuracy shift (points)": round(shift, 3),
                   "largest test-loss shift (points)": round(max(p["largest loss shift"] for p in per), 3)}
    return pd.DataFrame(rows).T


def mnist_bar(results: dict[int, dict[str, dict[str, Any]]]) -> dict[str, dict[str, float]]:
    """Per row of ``mnist_one_shot``: mean test accuracy, recall of "yes" and loss (percent) over
    seeds, and in how many seeds the accuracy reaches the better parent's of that seed."""
    names = list(next(iter(results.values())))
    parents = [n for n in names if n not in VARIANTS]  # the rows that are not fusions: the parents alone
    out = {}
    for n in names:
        rows = list(results.values())
        out[n] = {"test accuracy (%)": 100 * float(np.mean([r[n]["acc"] for r in rows])),
                  "recall of yes (%)": 100 * float(np.mean([r[n]["confusion"][0][0] for r in rows])),
                  "test loss (%)": 100 * float(np.mean([r[n]["loss"] for r in rows])),
                  "seeds at or above the better parent": int(sum(r[n]["acc"] >= max(r[p]["acc"] for p in parents)
                                                                 for r in rows)),
                  "of seeds": len(rows)}
    return out


def bar(results: dict[int, dict[str, list[float]]], parent_names: tuple[str, str]) -> dict[str, dict[str, float]]:
    """Per variant: the mean new-domain return over seeds, and in how many seeds it reaches the
    better parent's return of that seed (the bar for a one-shot fusion worth using)."""
    out = {}
    present = next(iter(results.values())).keys()
    names = [p for p in parent_names if p in present] + [v for v in VARIANTS if v in present]
    for name in names:
        per_seed = np.array([np.mean(r[name]) for r in results.values()])
        better = np.array([max(np.mean(r[p]) for p in parent_names) for r in results.values()])
        out[name] = {"mean": float(per_seed.mean()), "std across seeds": float(per_seed.std(ddof=1)) if len(per_seed) > 1
                     else float("nan"), "seeds at or above the better parent": int((per_seed >= better).sum()),
                     "of seeds": len(per_seed)}
    return out


def best_variant(table: dict[str, dict[str, float]], score: str) -> dict[str, Any]:
    """Of a ``bar`` / ``mnist_bar`` table: the fusion with the highest ``score``, its score, the
    parents' scores, and the fusions at or above the better parent in every seed."""
    parents = {n: v[score] for n, v in table.items() if n not in VARIANTS}
    fused = {n: v for n, v in table.items() if n in VARIANTS}
    best = max(fused, key=lambda n: fused[n][score])
    worth = [n for n, v in fused.items() if v["seeds at or above the better parent"] == v["of seeds"]]
    return {"best": best, "score": fused[best][score], "parents": parents, "worth using": worth,
            "paper": fused["weights-OT (paper)"][score]}


__all__ = ["VARIANTS", "alone", "bar", "best_variant", "float_path_spread", "mnist_bar", "mnist_one_shot", "rl_one_shot", "spread_table"]
