"""The paper's text claims, checked against our results: one function per section.

Each returns ``Claim`` rows (what the paper says, its number, our statistic with its interval, the
per-seed values and a verdict) computed from ``summaries`` of a sweep's results. The section
notebooks print them, the cross-task notebook tabulates the same rows, and both protocols (ours,
``tasks.as_published``) are scored by the same functions, so a verdict is computed in one place.

Every verdict follows the one rule of ``renaissance.verdicts``: a comparative claim ("the fused
agent ends highest") is a set of paired one-sided t-tests over seeds, Holm-corrected within the
claim; a threshold claim ("passes 15 by 200k steps") is the share of seeds where it holds, with an
exact binomial test against one half. A claim is *reproduced*, *contradicted* or *inconclusive*,
and *partly* when its parts split.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from . import paper, summaries, verdicts
from .claim import (STAYS, VERDICTS, Claim, consistent, counts, for_task, highest_mean, less_compute, make,
                    ot_against_naive, per_arm, rows, seeds_needed_table, side_by_side, summary, table, with_per_seed)
from .protocol import ARMS
from .verdicts import CONTRADICTED, INCONCLUSIVE, PARTLY, REPRODUCED

RIVALS = tuple(a for a in ARMS if a != "fused")
ABOUT = 2.0
""""about N timesteps" holds within this factor of N either way"""


def _highest_mean(section: str, results: summaries.Results) -> Claim:
    return highest_mean(section, results, "Table V: the fused agent has the highest mean reward after retraining",
                        f"fused {paper.RETRAINED[section]['fused'][0]:.2f}, the highest")


def _mean_and_std(section: str, results: summaries.Results) -> Claim:
    return make(section, "the fused agent has the highest mean and the lowest std of evaluation reward",
                f"fused {paper.RETRAINED[section]['fused'][0]:.2f} ± {paper.RETRAINED[section]['fused'][1]:.2f}",
                verdicts.compare(per_arm(results, "eval_after"), "fused", RIVALS),
                verdicts.compare(per_arm(results, "eval_after", np.std), "fused", RIVALS, larger=False),
                labels=("highest mean", "lowest std"))


def _ot_against_naive(section: str, results: summaries.Results) -> list[Claim]:
    """The method's premise, "naive policy averaging ... is ineffective" (Sec. III): OT fusion
    against naive averaging on the new domain, before and after retraining."""
    naive = paper.RETRAINED[section]["naive averaging"][0]
    before, after = ot_against_naive(section, results)
    return [before, replace(after, paper=f"naive averaging {naive:.2f}, the lowest of Table V")]


def _speed(section: str, results: summaries.Results, threshold: float) -> list[Claim]:
    """The speed claim of ``paper.SPEED_CLAIMS[section]``: the fused arm's training curve passes
    ``threshold`` by the paper's step; and the next best agent (per seed, the first other arm to
    pass it) needs "about" the paper's step for it: between ``1 / ABOUT`` and ``ABOUT`` times it.
    An arm that never passes it does not need "about" anything."""
    c = paper.SPEED_CLAIMS[section]
    reach = summaries.threshold_table(results, threshold)
    n, by, about = len(results), c["fused_steps"], c["next_best_steps"]
    lo, hi = about / ABOUT, about * ABOUT
    next_best = []  # per seed: (steps, arm) of the first other arm to pass, or None
    for i in range(n):
        passed = [(reach[a][i], a) for a in RIVALS if reach[a][i] is not None]
        next_best.append(min(passed) if passed else None)
    fused = [s is not None and s <= by for s in reach["fused"]]
    near = [nb is not None and lo <= nb[0] <= hi for nb in next_best]
    return [
        make(section, f"the fused agent surpasses {threshold:g} rewards per episode by {by:,} timesteps", f"{by // 1000}k",
             with_per_seed(verdicts.share(fused), ["never" if s is None else f"{s // 1000}k" for s in reach["fused"]])),
        make(section, f"the next best agent needs about {about:,} timesteps ({lo / 1000:g}k-{hi / 1000:g}k)",
             f"{about // 1000}k",
             with_per_seed(verdicts.share(near), ["never" if nb is None else f"{nb[1]} {nb[0] // 1000}k" for nb in next_best])),
    ]


def reacher(results: summaries.Results, threshold: float = 15.0) -> list[Claim]:
    """Table V's top row and spread; "fused surpasses 15 after 200,000 timesteps; the next best
    ~350,000"; its consistency; the premise and the abstract's compute claim."""
    return [
        _highest_mean("Reacher", results),
        make("Reacher", "Table V: the fused agent has the smallest episode std after retraining",
             f"fused {paper.RETRAINED['Reacher']['fused'][1]:.2f}, the smallest",
             verdicts.compare(per_arm(results, "eval_after", np.std), "fused", RIVALS, larger=False)),
        *_speed("Reacher", results, threshold),
        consistent("Reacher", results, threshold),
        *_ot_against_naive("Reacher", results),
        less_compute("Reacher", results),
    ]


def walker2d(results: summaries.Results, threshold: float = 1000.0) -> list[Claim]:
    """"The fused agent is the only one ... surpassing 1000 ... by the end"; "the highest minimum,
    maximum and mean reward" over 10 evaluation episodes; the premise and the compute claim.

    "The only one": per seed, the fused curve's end (``summaries.curve_end``) is above the
    threshold and no other arm's is."""
    end = {a: summaries.curve_end(results, a) for a in ARMS}
    only, texts = [], []
    for i in range(len(results)):
        above = [a for a in ARMS if end[a][i] > threshold]
        only.append(above == ["fused"])
        texts.append("+".join(above) if above else "none")
    return [
        _highest_mean("Walker2d", results),
        make("Walker2d", f"the fused agent is the only one surpassing {threshold:g} per episode by the end of retraining",
             "fused only", with_per_seed(verdicts.share(only), texts)),
        make("Walker2d", "the fused agent has the highest minimum, maximum and mean evaluation reward",
             "fused, all three", *(verdicts.compare(per_arm(results, "eval_after", f), "fused", RIVALS, digits=0)
                                   for f in (np.min, np.max, np.mean)),
             labels=("min", "max", "mean")),
        consistent("Walker2d", results, threshold),
        *_ot_against_naive("Walker2d", results),
        less_compute("Walker2d", results),
    ]


def halfcheetah(results: summaries.Results) -> list[Claim]:
    """"The fused agent learns much faster than the new agent, and overtakes the parent agents by the
    end"; "the highest mean reward and lowest standard deviation"; the premise and the compute claim.

    "Faster" compares the whole training curve's mean (the area under it); "overtakes by the end"
    the curve's end (``summaries.curve_end``)."""
    speed = {a: summaries.curve_mean(results, a) for a in ("fused", "new")}
    end = {a: summaries.curve_end(results, a) for a in ("fused", "original 1", "original 2")}
    return [
        _highest_mean("HalfCheetah", results),
        make("HalfCheetah", "the fused agent learns much faster than the new agent (whole-curve mean)", "faster",
             verdicts.compare(speed, "fused", ["new"], digits=0)),
        make("HalfCheetah", "the fused agent overtakes the parent agents by the end of retraining (curve end)",
             "overtakes both", verdicts.compare(end, "fused", ["original 1", "original 2"], digits=0)),
        _mean_and_std("HalfCheetah", results),
        *_ot_against_naive("HalfCheetah", results),
        less_compute("HalfCheetah", results),
    ]


def halfcheetah_kinematics(motion: Mapping[int, Mapping[str, Mapping[str, float]]]) -> list[Claim]:
    """"The retrained parent agents still exhibit very similar kinematics to what they learned from
    their original training domain"; "both the fused agent and the new agent display the desired
    kinematics of the new domain". ``motion``: per seed, ``kinematics.seed_motion``'s profiles.

    Per seed, the first holds when each retrained original's profile is closer to its parent's (on
    the parent's own variant) than the new agent's is; the second when the fused agent's profile is
    closer to the new agent's than to either retrained original's."""
    dist = [summaries.profile_distances(m) for m in motion.values()]
    kept = [d["original 1 - parent 1"] < d["new - parent 1"] and d["original 2 - parent 2"] < d["new - parent 2"]
            for d in dist]
    like_new = [d["fused - new"] < min(d["fused - original 1"], d["fused - original 2"]) for d in dist]
    return [
        make("HalfCheetah", "the retrained parents keep the kinematics of their own training domain "
             "(each retrained original closer to its parent's joint motion than the new agent)", "kept",
             with_per_seed(verdicts.share(kept), [f"{d['original 1 - parent 1']:.2f}/{d['original 2 - parent 2']:.2f} "
                                                   f"vs new {d['new - parent 1']:.2f}/{d['new - parent 2']:.2f}"
                                                   for d in dist])),
        make("HalfCheetah", "the fused agent shows the new domain's kinematics, as the new agent does "
             "(fused closer to the new agent's joint motion than to either retrained original)", "as new",
             with_per_seed(verdicts.share(like_new), [f"{d['fused - new']:.2f} vs "
                                                       f"{min(d['fused - original 1'], d['fused - original 2']):.2f}"
                                                       for d in dist])),
    ]


def fetchreach(results: summaries.Results, threshold: float = -2.5) -> list[Claim]:
    """Table V's top row and spread ("the highest mean reward as well as the lowest standard
    deviation"); "surpassing -2.5 rewards per episode by 25,000 timesteps ... approximately 100,000
    timesteps for the next best agent"; consistency; the premise and the compute claim."""
    return [
        _highest_mean("FetchReach", results),
        _mean_and_std("FetchReach", results),
        *_speed("FetchReach", results, threshold),
        consistent("FetchReach", results, threshold),
        *_ot_against_naive("FetchReach", results),
        less_compute("FetchReach", results),
    ]


def mnist(results: list[dict[str, Any]]) -> list[Claim]:
    """Table III ("the fused model exhibits the highest final test accuracy as well as the lowest
    final test loss"), the speed claim ("surpassing 95 % / 90 % after only 2 epochs ... at least 4
    epochs for the next best"), the confusion matrix ("mainly predicts true positives and true
    negatives") and the premise, from ``renaissance.mnist.run_sweep``'s results."""
    from . import mnist as mn

    arms = [a for a in mn.ARMS if a in paper.MNIST_RETRAINED]
    test = {k: {a: np.array([100 * r["arms"][a]["test"][k] for r in results]) for a in mn.ARMS} for k in ("acc", "loss")}
    rivals = [a for a in arms if a != "fused"]
    c = paper.MNIST_CLAIM
    reach = mn.epochs_to_claim(results, c["train_acc"], c["val_acc"])
    fused_by = [e is not None and e <= c["fused_epochs"] for e in reach["fused"]]
    next_best = [min((e for a in rivals if (e := reach[a][i]) is not None), default=None) for i in range(len(results))]
    conf = [np.asarray(r["arms"]["fused"]["test"]["confusion"]) for r in results]
    (tp, fn), (fp, tn) = paper.MNIST_CONFUSION_FUSED
    before = {"fused": np.array([100 * r["fused_before_retraining"]["ot"]["acc"] for r in results]),
              "naive averaging": np.array([100 * r["fused_before_retraining"]["average"]["acc"] for r in results])}
    return [
        make("MNIST", "Table III: the fused model has the highest final test accuracy (%)",
             f"fused {paper.MNIST_RETRAINED['fused']['acc']} %", verdicts.compare(test["acc"], "fused", rivals, digits=3)),
        make("MNIST", "Table III: the fused model has the lowest final test loss (%)",
             f"fused {paper.MNIST_RETRAINED['fused']['loss']} %",
             verdicts.compare(test["loss"], "fused", rivals, larger=False, digits=3)),
        make("MNIST", "the fused model passes 95 % training and 90 % validation accuracy after 2 epochs", "2 epochs",
             with_per_seed(verdicts.share(fused_by), ["never" if e is None else f"epoch {e}" for e in reach["fused"]])),
        make("MNIST", "the next best model needs at least 4 epochs", "4 epochs",
             with_per_seed(verdicts.share([e is None or e >= c["next_best_epochs"] for e in next_best]),
                            ["never" if e is None else f"epoch {e}" for e in next_best])),
        make("MNIST", "the fused model mainly predicts true positives and true negatives "
             "(both rows of its normalised confusion matrix above one half)",
             f"true-positive rate {tp}, false-positive rate {fp}",
             with_per_seed(verdicts.share([m[0, 0] > 0.5 and m[1, 1] > 0.5 for m in conf]),
                            [f"TPR {m[0, 0]:.3f} FPR {m[1, 0]:.3f}" for m in conf])),
        make("MNIST", "OT fusion starts above naive averaging on the new task (test accuracy %, before retraining)",
             "naive averaging is ineffective (Sec. III)", verdicts.compare(before, "fused", ["naive averaging"])),
        make("MNIST", "the OT-fused model ends above the naive-averaging model (test accuracy %, after retraining)",
             "naive averaging is ineffective (Sec. III)",
             verdicts.compare({a: test["acc"][a] for a in ("fused", "naive averaging")}, "fused", ["naive averaging"],
                              digits=3)),
    ]


SECTIONS = {"reacher": reacher, "walker2d": walker2d, "halfcheetah": halfcheetah, "fetchreach": fetchreach}


def score(section: str, results: summaries.Results, threshold: float | None = None) -> list[Claim]:
    """The claims of RL section ``section`` (a key of ``SECTIONS``), at the config's ``threshold``
    when the section's claims have one (HalfCheetah's have none)."""
    if section not in SECTIONS:
        raise ValueError(f"no claims for {section!r}: the paper's RL sections are {sorted(SECTIONS)}")
    fn = SECTIONS[section]
    return fn(results) if threshold is None or section == "halfcheetah" else fn(results, threshold)


def compare_protocols(section: str, ours: summaries.Results, published: summaries.Results,
                      threshold: float | None = None) -> "report.FullTable":
    """``side_by_side`` of RL section ``section``'s claims (a key of ``SECTIONS``) on our sweep and
    the as-published one, as a table (empty while the as-published sweep has no finished seed)."""
    import pandas as pd

    from .report import FullTable

    if not published:
        return FullTable(pd.DataFrame())
    return FullTable(pd.DataFrame(side_by_side(score(section, ours, threshold), score(section, published, threshold))))


__all__ = ["ABOUT", "CONTRADICTED", "Claim", "INCONCLUSIVE", "PARTLY", "REPRODUCED", "SECTIONS", "STAYS", "VERDICTS",
           "compare_protocols", "counts", "fetchreach", "for_task", "halfcheetah", "halfcheetah_kinematics", "mnist",
           "reacher", "rows", "score", "seeds_needed_table", "side_by_side", "summary", "table", "walker2d"]
