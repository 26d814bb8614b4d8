"""The paper's text claims, checked against our results: one function per section.

Each returns ``Claim`` rows (what the paper says, its number, our statistic with its interval, the
per-seed values and a verdict) computed from ``summaries`` of a sweep's results. The section
notebooks print them, the cross-task notebook tabulates the same rows, and both protocols (ours,
``configs.as_published``) are scored by the same functions, so a verdict is computed in one place.

Every verdict follows the one rule of ``renaissance.analysis.verdicts`` (``docs/verdicts.md``). Each section
declares its primary family (``claim.PRIMARY``): (1) the fused agent ends highest (Table V / III),
(2) OT fusion starts above naive averaging, (3) it ends above naive averaging, (4) the section's
speed claim; they are decided together under Holm's step-down. Every other claim is exploratory,
and no claim repeats another's test (the "highest mean" inside "mean and std" or "min, max and
mean" is claim 1). The paper's Table V margins enter where our returns are on its scale
(``on_papers_scale``), and each task's practical margin (``TaskConfig.equivalence_margin``) where
the claim is about returns.

Length: one function per section, the paper's claims in its order; they read as one list and share
their helpers, so they stay in one module.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np
import pandas as pd

from renaissance.analysis import behaviour as bh
from renaissance.analysis import summaries, verdicts
from renaissance.analysis.claim import (
    Claim,
    consistent,
    decide_family,
    highest_mean,
    less_compute,
    make,
    ot_against_naive,
    per_arm,
    with_per_seed,
)
from renaissance.analysis.claim_tables import legend, side_by_side
from renaissance.analysis.report import FullTable
from renaissance.paper import configs, numbers
from renaissance.paper import mnist as mn
from renaissance.paper.configs import ARMS
from renaissance.rl.results import Results
from renaissance.rl.taskconfig import FUSED, NAIVE, NEW, TaskConfig

RIVALS = tuple(a for a in ARMS if a != FUSED)
RETRAINED_FROM_SCRATCH_OR_PARENTS = (NEW, "original 1", "original 2")
"""the abstract's compute claim's rivals: "retraining the parent policies or training a new policy from scratch" """
COMPUTE = "less time and computational resources"
"""the abstract's words (the compute claim)"""
ABOUT = 2.0
""""about N timesteps" holds within this factor of N either way"""
PREMISE = "naive policy averaging \"is ineffective\""
"""Sec. III's words, the method's premise (primary claims 2 and 3)"""


def on_papers_scale(config: TaskConfig) -> bool:
    """Are ``config``'s returns on the scale of the paper's Table V, so that its margins can be
    tested? Not FetchReach under the sparse reward the text states: the paper's numbers are dense."""
    return config.name != "fetchreach" or dict(config.new_kwargs).get("reward_type") == "dense"


def paper_margins(section: str, config: TaskConfig | None = None) -> dict[str, float]:
    """The paper's Table V margin of the fused agent over each rival (fused - rival), where ``config``
    is on the paper's scale (``on_papers_scale``); empty elsewhere."""
    if config is not None and not on_papers_scale(config):
        return {}
    table = numbers.RETRAINED[section]
    return {a: round(table[FUSED][0] - table[numbers.ARM_ROWS[a]][0], 2) for a in RIVALS}


def _config(name: str, config: TaskConfig | None) -> TaskConfig:
    return config if config is not None else configs.section_config(name)


def _primaries(section: str, results: Results, config: TaskConfig) -> list[Claim]:
    """Primary claims (1)-(3) of an RL section: Table V's top row, OT against naive averaging."""
    margins, e = paper_margins(section, config), config.equivalence_margin
    fused = numbers.RETRAINED[section][FUSED][0]
    naive = numbers.RETRAINED[section][NAIVE][0]
    before, after = ot_against_naive(section, results, PREMISE, margins.get(NAIVE), e, "Sec. III")
    return [highest_mean(section, results, "Table V: the fused agent has the highest mean reward after retraining",
                         f"fused {fused:.2f}, the highest", ARMS, margins=margins, equivalence=e),
            before, replace(after, paper=f"naive averaging {naive:.2f}, the lowest of Table V", where="Table V, Sec. III")]


def _steps(results: Results, threshold: float) -> dict[str, list[int | None]]:
    return summaries.threshold_table(results, threshold, ARMS)


def _speed(section: str, results: Results, threshold: float, where: str) -> list[Claim]:
    """The speed claim of ``numbers.SPEED_CLAIMS[section]``. Primary (4), "much faster than the rest":
    the fused curve passes ``threshold`` by the paper's step, and before every other arm does (per
    seed; an arm that never passes is later). Exploratory: the next best agent (per seed, the first
    other arm to pass it) needs "about" the paper's step, between ``1 / ABOUT`` and ``ABOUT`` times it."""
    c = numbers.SPEED_CLAIMS[section]
    reach = _steps(results, threshold)
    n, by, about = len(results), c["fused_steps"], c["next_best_steps"]
    lo, hi = about / ABOUT, about * ABOUT
    next_best = []  # per seed: (steps, arm) of the first other arm to pass, or None
    for i in range(n):
        passed = [(reach[a][i], a) for a in RIVALS if reach[a][i] is not None]
        next_best.append(min(passed) if passed else None)
    fused_by = [s is not None and s <= by for s in reach[FUSED]]
    first = [s is not None and (nb is None or s < nb[0]) for s, nb in zip(reach[FUSED], next_best)]
    shown = ["never" if s is None else f"{s // 1000}k" for s in reach[FUSED]]
    return [
        make(section, f"the fused agent is faster than the rest: it surpasses {threshold:g} by {by:,} timesteps, "
             f"and before every other agent", f"{by // 1000}k; the next best about {about // 1000}k",
             with_per_seed(verdicts.share(fused_by), shown),
             with_per_seed(verdicts.share(first), [f"fused {f}, next {'never' if nb is None else f'{nb[1]} {nb[0] // 1000}k'}"
                                                   for f, nb in zip(shown, next_best)]),
             labels=(f"by {by // 1000}k", "before every other agent"), where=where, primary=4),
        make(section, f"the next best agent needs about {about:,} timesteps ({lo / 1000:g}k-{hi / 1000:g}k)",
             f"{about // 1000}k",
             with_per_seed(verdicts.share([nb is not None and lo <= nb[0] <= hi for nb in next_best]),
                           ["never" if nb is None else f"{nb[1]} {nb[0] // 1000}k" for nb in next_best]), where=where),
    ]


def _lowest_std(section: str, results: Results) -> Claim:
    return make(section, "Table V: the fused agent has the smallest episode std after retraining",
                f"fused {numbers.RETRAINED[section]['fused'][1]:.2f}, the smallest",
                verdicts.compare(per_arm(results, "eval_after", np.std), FUSED, RIVALS, larger=False), where="Table V")


def reacher(results: Results, config: TaskConfig | None = None) -> list[Claim]:
    """Primary: Table V's top row, OT against naive averaging before and after, "much faster than the
    rest, surpassing 15 after 200,000 timesteps". Exploratory: the smallest std, "the next best ~350,000",
    consistency, the abstract's compute claim."""
    config = _config("reacher", config)
    return decide_family([
        *_primaries("Reacher", results, config),
        *_speed("Reacher", results, config.threshold, "Sec. IV-B"),
        _lowest_std("Reacher", results),
        consistent("Reacher", results, config.threshold, where="Sec. IV-B"),
        less_compute("Reacher", results, RETRAINED_FROM_SCRATCH_OR_PARENTS, paper_says=COMPUTE, where="abstract"),
    ])


def walker2d(results: Results, config: TaskConfig | None = None) -> list[Claim]:
    """Primary: Table V's top row, OT against naive averaging, and, the section's only statement of
    speed being the abstract's, "less time and computational resources". Exploratory: "the only one ...
    surpassing 1000 ... by the end"; "the highest minimum, maximum" (and mean: primary claim 1)
    over 10 evaluation episodes; consistency.

    "The only one": per seed, the fused curve's end (``summaries.curve_end``) is above the
    threshold and no other arm's is."""
    config = _config("walker2d", config)
    threshold = config.threshold
    end = {a: summaries.curve_end(results, a) for a in ARMS}
    only, texts = [], []
    for i in range(len(results)):
        above = [a for a in ARMS if end[a][i] > threshold]
        only.append(above == [FUSED])
        texts.append("+".join(above) if above else "none")
    return decide_family([
        *_primaries("Walker2d", results, config),
        less_compute("Walker2d", results, RETRAINED_FROM_SCRATCH_OR_PARENTS, primary=4, paper_says=COMPUTE,
                     where="abstract"),
        make("Walker2d", f"the fused agent is the only one surpassing {threshold:g} per episode by the end of retraining",
             "fused only", with_per_seed(verdicts.share(only), texts), where="Sec. IV-C"),
        make("Walker2d", "the fused agent has the highest minimum and maximum evaluation reward (the mean: claim 1)",
             "fused, all three", *(verdicts.compare(per_arm(results, "eval_after", f), FUSED, RIVALS, digits=0)
                                   for f in (np.min, np.max)),
             labels=("min", "max"), where="Sec. IV-C, Table V"),
        consistent("Walker2d", results, threshold, where="Sec. IV-C"),
    ])


def halfcheetah(results: Results, config: TaskConfig | None = None) -> list[Claim]:
    """Primary: Table V's top row, OT against naive averaging, "the fused agent learns much faster
    than the new agent" (the whole training curve's mean, the area under it). Exploratory: "overtakes
    the parent agents by the end" (the curve's end, ``summaries.curve_end``), "lowest standard
    deviation" (its "highest mean" is claim 1), the compute claim."""
    config = _config("halfcheetah", config)
    speed = {a: summaries.curve_mean(results, a) for a in (FUSED, NEW)}
    end = {a: summaries.curve_end(results, a) for a in (FUSED, "original 1", "original 2")}
    return decide_family([
        *_primaries("HalfCheetah", results, config),
        make("HalfCheetah", "the fused agent learns much faster than the new agent (whole-curve mean)", "faster",
             verdicts.compare(speed, FUSED, [NEW], digits=0, equivalence=config.equivalence_margin),
             where="Sec. IV-C", primary=4),
        make("HalfCheetah", "the fused agent overtakes the parent agents by the end of retraining (curve end)",
             "overtakes both", verdicts.compare(end, FUSED, ["original 1", "original 2"], digits=0), where="Sec. IV-C"),
        _lowest_std("HalfCheetah", results),
        less_compute("HalfCheetah", results, RETRAINED_FROM_SCRATCH_OR_PARENTS, paper_says=COMPUTE, where="abstract"),
    ])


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


def locomotion_behaviour(section: str, behaviour: Mapping[int, Mapping[str, list[dict[str, Any]]]]) -> list[Claim]:
    """The paper's behaviour claims, measurable (exploratory): Walker2d "the fused agent is able to
    walk forward in a natural-looking manner", HalfCheetah "able to run forward". Per seed, the
    share of the fused agent's evaluation episodes that walk (``behaviour.gait``): (a) it walks in
    most of its episodes, in most seeds (a share of seeds); (b) its share against each rival's,
    paired by seed. "Natural-looking" is not measured."""
    verb = "walks" if section == "Walker2d" else "runs"
    shares = bh.per_seed(dict(behaviour), "walks")
    if FUSED not in shares:
        return []
    rivals = [a for a in shares if a != FUSED]
    where = "Sec. IV-C"
    return [
        make(section, f"the fused agent {verb} forward: in most of its evaluation episodes (at least "
             f"{bh.WALKS_METRES:g} m, not falling), in most seeds", f"{verb} forward",
             with_per_seed(verdicts.share(shares[FUSED] > 0.5), [f"{x:.0%}" for x in shares[FUSED]]), where=where),
        make(section, f"the fused agent {verb} forward in more of its episodes than each rival (share of episodes, "
             f"paired by seed)", f"{verb} forward",
             verdicts.compare(shares, FUSED, rivals,
                              same_agents={r: bh.same_agents(dict(behaviour), FUSED, r) for r in rivals}), where=where),
    ]


REACHES = 0.9
""""reaches targets anywhere over the central area": at least this share of a seed's evaluation episodes succeed"""


def fetchreach_behaviour(results: Results) -> list[Claim]:
    """FetchReach's behaviour claims, exploratory. "The fused agent is able to quickly and
    consistently move its end-effector to target positions located anywhere over the central area":
    per seed, the share of its new-domain evaluation episodes that end at the goal (``REACHES``).
    Where seeds split into failure and success (a parent that never finds the goal fails the arms
    built on it), the failure rate and the return given success are decided apart: the fused agent
    fails (reaches the goal in less than ``summaries.REACHES_AT`` of a seed's episodes, the reaching
    tables' boundary, so a seed that reaches never fails) in no more seeds than each rival (exact
    McNemar, paired), and on the seeds where both succeed it ends above each rival (paired t-tests)."""
    rate = {a: np.array([r[a].success_share("eval_after") for r in results.values()]) for a in ARMS}
    if not np.isfinite(rate[FUSED]).all():
        return []
    returns = per_arm(results, "eval_after")
    fails = {a: rate[a] < summaries.REACHES_AT for a in ARMS}
    parts, labels = [], []
    for a in RIVALS:
        parts.append(verdicts.paired_failures(fails[FUSED], fails[a], FUSED, a))
        labels.append(f"fails less than {a}")
    both = [i for i in range(len(results)) if not fails[FUSED][i] and not any(fails[a][i] for a in RIVALS)]
    out = [
        make("FetchReach", f"the fused agent reaches targets anywhere over the central area: at least {REACHES:.0%} of "
             "its evaluation episodes end at the goal, in most seeds", "quickly and consistently, anywhere",
             with_per_seed(verdicts.share(rate[FUSED] >= REACHES), [f"{x:.0%}" for x in rate[FUSED]]), where="Sec. IV-D"),
        make("FetchReach", "the fused agent fails in fewer seeds than each rival (failure: the goal reached in less than "
             f"{summaries.REACHES_AT:.0%} of a seed's episodes; exact McNemar, paired)", "—", *parts, labels=labels, where="Sec. IV-D"),
    ]
    if len(both) >= 2:
        out.append(make("FetchReach", f"given success (the {len(both)} seeds where every arm succeeds), the fused agent "
                        "ends above each rival", "fused, the highest",
                        verdicts.compare({a: returns[a][both] for a in ARMS}, FUSED, RIVALS), where="Table V"))
    return out


def fetchreach(results: Results, config: TaskConfig | None = None) -> list[Claim]:
    """Primary: Table V's top row, OT against naive averaging, "much faster than the rest, surpassing
    -2.5 rewards per episode by 25,000 timesteps". Exploratory: the lowest std (its "highest mean"
    is claim 1), "approximately 100,000 timesteps for the next best agent", consistency, the compute claim."""
    config = _config("fetchreach", config)
    return decide_family([
        *_primaries("FetchReach", results, config),
        *_speed("FetchReach", results, config.threshold, "Sec. IV-D"),
        _lowest_std("FetchReach", results),
        consistent("FetchReach", results, config.threshold, where="Sec. IV-D"),
        less_compute("FetchReach", results, RETRAINED_FROM_SCRATCH_OR_PARENTS, paper_says=COMPUTE, where="abstract"),
    ])


def mnist(results: list[dict[str, Any]], config: Any = None) -> list[Claim]:
    """Primary: Table III's accuracy ("the fused model exhibits the highest final test accuracy"), OT
    against naive averaging before and after, and the speed claim ("much faster ... surpassing 95 % /
    90 % after only 2 epochs", and before every other model). Exploratory: the lowest loss, "at least
    4 epochs for the next best", the confusion matrix ("mainly predicts true positives and true
    negatives"). From ``renaissance.paper.mnist.train_or_read``'s results; ``config``: its ``MnistConfig``
    (the equivalence margin)."""
    e = (config or mn.MnistConfig()).equivalence_margin
    arms = [a for a in mn.ARMS if a in numbers.MNIST_RETRAINED]
    test = {k: {a: np.array([100 * r.arms[a]["test"][k] for r in results]) for a in mn.ARMS} for k in ("acc", "loss")}
    rivals = [a for a in arms if a != FUSED]
    table = numbers.MNIST_RETRAINED
    acc_margins = {a: round(table[FUSED]["acc"] - table[a]["acc"], 2) for a in rivals}
    loss_margins = {a: round(table[a]["loss"] - table[FUSED]["loss"], 2) for a in rivals}
    c = numbers.MNIST_CLAIM
    reach = mn.epochs_to_claim(results, c["train_acc"], c["val_acc"])
    others = [a for a in mn.ARMS if a != FUSED]
    next_best = [min((e_ for a in others if (e_ := reach[a][i]) is not None), default=None) for i in range(len(results))]
    conf = [np.asarray(r.arms[FUSED]["test"]["confusion"]) for r in results]
    (tp, fn), (fp, tn) = numbers.MNIST_CONFUSION_FUSED
    before = {FUSED: np.array([100 * r.fused_before_retraining["ot"]["acc"] for r in results]),
              NAIVE: np.array([100 * r.fused_before_retraining["average"]["acc"] for r in results])}
    shown = ["never" if x is None else f"epoch {x}" for x in reach[FUSED]]
    fused_first = [f is not None and (nb is None or f < nb) for f, nb in zip(reach[FUSED], next_best)]
    return decide_family([
        make("MNIST", "Table III: the fused model has the highest final test accuracy (%)",
             f"fused {table['fused']['acc']} %", verdicts.compare(test["acc"], FUSED, rivals, digits=3,
                                                                  margins=acc_margins, equivalence=e, measure="test acc"),
             where="Table III", primary=1),
        make("MNIST", "OT fusion starts above naive averaging on the new task (test accuracy %, before retraining)",
             PREMISE, verdicts.compare(before, FUSED, [NAIVE], equivalence=e), where="Sec. III",
             primary=2),
        make("MNIST", "the OT-fused model ends above the naive-averaging model (test accuracy %, after retraining)",
             PREMISE, verdicts.compare({a: test["acc"][a] for a in (FUSED, NAIVE)}, FUSED,
                                       [NAIVE], digits=3, equivalence=e, measure="test acc"),
             where="Sec. III", primary=3),
        make("MNIST", "the fused model is faster than the rest: it passes 95 % training and 90 % validation accuracy "
             "after 2 epochs, and before every other model", "2 epochs; the next best at least 4",
             with_per_seed(verdicts.share([x is not None and x <= c["fused_epochs"] for x in reach[FUSED]]), shown),
             with_per_seed(verdicts.share(fused_first), [f"fused {f}, next {'never' if nb is None else f'epoch {nb}'}"
                                                         for f, nb in zip(shown, next_best)]),
             labels=("by epoch 2", "before every other model"), where="Sec. IV-A", primary=4),
        make("MNIST", "Table III: the fused model has the lowest final test loss (%)",
             f"fused {table['fused']['loss']} %",
             verdicts.compare(test["loss"], FUSED, rivals, larger=False, digits=3, margins=loss_margins),
             where="Table III"),
        make("MNIST", "the next best model needs at least 4 epochs", "4 epochs",
             with_per_seed(verdicts.share([x is None or x >= c["next_best_epochs"] for x in next_best]),
                           ["never" if x is None else f"epoch {x}" for x in next_best]), where="Sec. IV-A"),
        make("MNIST", "the fused model mainly predicts true positives and true negatives "
             "(both rows of its normalised confusion matrix above one half)",
             f"true-positive rate {tp}, false-positive rate {fp}",
             with_per_seed(verdicts.share([m[0, 0] > 0.5 and m[1, 1] > 0.5 for m in conf]),
                           [f"TPR {m[0, 0]:.3f} FPR {m[1, 0]:.3f}" for m in conf]), where="Fig. 4"),
    ])


def compare_protocols(ours: Sequence[Claim], published: Sequence[Claim]) -> FullTable:
    """``side_by_side`` of a section's claims on our sweep and on the as-published one (each scored by
    ``Section.score``), as a table; empty while the as-published sweep has no scored claim."""
    if not published:
        return FullTable(pd.DataFrame())
    return FullTable(pd.DataFrame(side_by_side(list(ours), list(published))), caption=legend())


__all__ = [
    "ABOUT", "compare_protocols", "fetchreach", "fetchreach_behaviour",
    "locomotion_behaviour", "halfcheetah", "halfcheetah_kinematics", "mnist", "on_papers_scale", "paper_margins",
    "reacher", "walker2d"
]
