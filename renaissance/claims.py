"""The paper's text claims, checked against our results: one function per RL section.

Each returns ``Claim`` rows (what the paper says, its number, ours, and a verdict) computed from
``summaries`` of a sweep's results. The section notebooks print them, and the cross-task notebook
tabulates the same rows, so a verdict is computed in one place only.

Verdicts over seeds: a claim about "the" run holds for our seeds when it holds in a majority of
them ("reproduced"), in some but not most ("partly"), or in none ("not reproduced"). A claim with
several parts is "partly" when only some parts hold.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from . import paper, summaries
from .protocol import ARMS

REPRODUCED, PARTLY, NOT = "reproduced", "partly", "not reproduced"


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and our verdict on it."""

    section: str
    claim: str
    paper: str
    ours: str
    verdict: str

    def row(self) -> dict[str, str]:
        return asdict(self)


def by_seeds(hits: int, n: int) -> str:
    """"reproduced" in a majority of ``n`` seeds, "partly" in some, else "not reproduced"."""
    return REPRODUCED if hits > n / 2 else PARTLY if hits > 0 else NOT


def by_parts(parts: Sequence[bool]) -> str:
    return REPRODUCED if all(parts) else PARTLY if any(parts) else NOT


def _table_v(section: str, results: summaries.Results) -> tuple[str, dict, Claim]:
    """The arm with the highest mean after retraining, the episode extremes, and the claim row."""
    after = summaries.eval_table(results, ARMS, "eval_after")
    best = max(ARMS, key=lambda a: after[a]["mean"])
    row = Claim(section, "Table V: the fused agent has the highest mean reward after retraining",
                f"fused {paper.RETRAINED[section]['fused'][0]:.2f}",
                f"{best} {after[best]['mean']:.2f} (fused {after['fused']['mean']:.2f})",
                REPRODUCED if best == "fused" else NOT)
    return best, summaries.episode_extremes(results, ARMS, "eval_after"), row


#: "about N timesteps" holds within this factor of N either way
ABOUT = 2.0


def _speed(section: str, results: summaries.Results, threshold: float) -> list[Claim]:
    """The speed claim of ``paper.SPEED_CLAIMS[section]``: the fused arm's training curve passes
    ``threshold`` by the paper's step; and the next best agent (per seed, the first other arm to
    pass it) needs "about" the paper's step for it: between ``1 / ABOUT`` and ``ABOUT`` times it.
    An arm that never passes it does not need "about" anything."""
    c = paper.SPEED_CLAIMS[section]
    reach = summaries.threshold_table(results, threshold)
    n, by, about = len(results), c["fused_steps"], c["next_best_steps"]
    fused_by = sum(s is not None and s <= by for s in reach["fused"])
    lo, hi = about / ABOUT, about * ABOUT
    next_best = []  # per seed: (steps, arm) of the first other arm to pass, or None
    for i in range(n):
        passed = [(reach[a][i], a) for a in ARMS if a != "fused" and reach[a][i] is not None]
        next_best.append(min(passed) if passed else None)
    near = sum(nb is not None and lo <= nb[0] <= hi for nb in next_best)
    seen = ", ".join("never" if nb is None else f"{nb[1]} {nb[0] // 1000}k" for nb in next_best)
    return [
        Claim(section, f"the fused agent surpasses {threshold:g} rewards per episode by {by:,} timesteps",
              f"{by // 1000}k", f"{fused_by} of {n} seeds", by_seeds(fused_by, n)),
        Claim(section, f"the next best agent needs about {about:,} timesteps",
              f"{about // 1000}k", f"{near} of {n} seeds within {lo / 1000:g}k-{hi / 1000:g}k (per seed: {seen})",
              by_seeds(near, n)),
    ]


def reacher(results: summaries.Results, threshold: float = 15.0) -> list[Claim]:
    """Table V's top row and spread; "fused surpasses 15 after 200,000 timesteps; the next best ~350,000"."""
    _, extremes, best = _table_v("Reacher", results)
    steadiest = min(ARMS, key=lambda a: extremes[a]["std"])
    return [
        best,
        Claim("Reacher", "Table V: the fused agent has the smallest episode std after retraining", "fused 7.37",
              f"{steadiest} {extremes[steadiest]['std']:.2f} (fused {extremes['fused']['std']:.2f})",
              REPRODUCED if steadiest == "fused" else NOT),
        *_speed("Reacher", results, threshold),
    ]


def walker2d(results: summaries.Results, threshold: float = 1000.0) -> list[Claim]:
    """"The fused agent is the only one ... surpassing 1000 ... by the end"; "the highest minimum,
    maximum and mean reward" over 10 evaluation episodes."""
    _, extremes, best = _table_v("Walker2d", results)
    n = len(results)
    above = {a: int((summaries.curve_end(results, a) > threshold).sum()) for a in ARMS}
    others = max(v for a, v in above.items() if a != "fused")
    top = {k: max(ARMS, key=lambda a: extremes[a][k]) for k in ("min", "max", "mean")}
    only = REPRODUCED if above["fused"] > n / 2 and others <= n / 2 else PARTLY if above["fused"] > 0 else NOT
    return [
        best,
        Claim("Walker2d", "the fused agent is the only one surpassing 1000 per episode by the end of retraining",
              "fused only", f"seeds above 1000 at the end: {above}", only),
        Claim("Walker2d", "the fused agent has the highest minimum, maximum and mean evaluation reward",
              "fused, all three", f"highest: {top}", by_parts([v == "fused" for v in top.values()])),
    ]


def halfcheetah(results: summaries.Results) -> list[Claim]:
    """"The fused agent learns much faster than the new agent, and overtakes the parent agents by the
    end"; "the highest mean reward and lowest standard deviation"."""
    best_arm, extremes, best = _table_v("HalfCheetah", results)
    n = len(results)
    speed = {a: summaries.curve_mean(results, a) for a in ARMS}
    end = {a: summaries.curve_end(results, a) for a in ARMS}
    faster = int((speed["fused"] > speed["new"]).sum())
    ahead = [int((end["fused"] > end[a]).sum()) for a in ("original 1", "original 2")]
    steadiest = min(ARMS, key=lambda a: extremes[a]["std"])
    return [
        best,
        Claim("HalfCheetah", "the fused agent learns much faster than the new agent", "faster",
              f"whole-curve mean higher in {faster} of {n} seeds", by_seeds(faster, n)),
        Claim("HalfCheetah", "the fused agent overtakes the parent agents by the end of retraining", "overtakes both",
              f"ahead of original 1 / 2 at the end in {ahead[0]} / {ahead[1]} of {n} seeds",
              by_parts([h > n / 2 for h in ahead])),
        Claim("HalfCheetah", "the fused agent has the highest mean and the lowest std of evaluation reward",
              "fused, both", f"highest mean {best_arm}, lowest std {steadiest}",
              by_parts([best.verdict == REPRODUCED, steadiest == "fused"])),
    ]


def halfcheetah_kinematics(motion: dict[int, dict[str, dict[str, float]]]) -> list[Claim]:
    """"The retrained parent agents still exhibit very similar kinematics to what they learned from
    their original training domain"; "both the fused agent and the new agent display the desired
    kinematics of the new domain". ``motion``: per seed, ``kinematics.seed_motion``'s profiles.

    Per seed, the first holds when each retrained original's profile is closer to its parent's (on
    the parent's own variant) than the new agent's is; the second when the fused agent's profile is
    closer to the new agent's than to either retrained original's."""
    n = len(motion)
    dist = [summaries.profile_distances(m) for m in motion.values()]
    kept = sum(d["original 1 - parent 1"] < d["new - parent 1"] and d["original 2 - parent 2"] < d["new - parent 2"]
               for d in dist)
    like_new = sum(d["fused - new"] < min(d["fused - original 1"], d["fused - original 2"]) for d in dist)
    return [
        Claim("HalfCheetah", "the retrained parents keep the kinematics of their own training domain", "kept",
              f"each retrained original closer to its parent's joint motion than the new agent, in {kept} of {n} seeds",
              by_seeds(kept, n)),
        Claim("HalfCheetah", "the fused agent shows the new domain's kinematics, as the new agent does", "as new",
              f"fused closer to the new agent's joint motion than to either retrained original, in {like_new} of {n} seeds",
              by_seeds(like_new, n)),
    ]


def mnist(results: list[dict[str, Any]]) -> list[Claim]:
    """Table III ("the fused model exhibits the highest final test accuracy as well as the lowest
    final test loss") and the speed claim ("surpassing 95 % / 90 % after only 2 epochs ... at
    least 4 epochs for the next best"), from ``renaissance.mnist.run_sweep``'s results."""
    from . import mnist as mn

    arms = [a for a in mn.ARMS if a in paper.MNIST_RETRAINED]
    acc = {a: float(np.mean([r["arms"][a]["test"]["acc"] for r in results])) for a in arms}
    loss = {a: float(np.mean([r["arms"][a]["test"]["loss"] for r in results])) for a in arms}
    best_acc, best_loss = max(arms, key=acc.get), min(arms, key=loss.get)
    c = paper.MNIST_CLAIM
    reach = mn.epochs_to_claim(results, c["train_acc"], c["val_acc"])
    n = len(results)
    fused_by = sum(e is not None and e <= c["fused_epochs"] for e in reach["fused"])
    early = {a: sum(e is not None and e < c["next_best_epochs"] for e in reach[a]) for a in arms if a != "fused"}
    rival = max(early, key=early.get)
    return [
        Claim("MNIST", "Table III: the fused model has the highest final test accuracy", "fused 98.3 %",
              f"{best_acc} {100 * acc[best_acc]:.2f} % (fused {100 * acc['fused']:.2f} %)",
              REPRODUCED if best_acc == "fused" else NOT),
        Claim("MNIST", "Table III: the fused model has the lowest final test loss", "fused 7.96 %",
              f"{best_loss} {100 * loss[best_loss]:.2f} % (fused {100 * loss['fused']:.2f} %)",
              REPRODUCED if best_loss == "fused" else NOT),
        Claim("MNIST", "the fused model passes 95 % training and 90 % validation accuracy after 2 epochs",
              "2 epochs", f"{fused_by} of {n} seeds", by_seeds(fused_by, n)),
        Claim("MNIST", "the next best model needs at least 4 epochs", "4 epochs",
              f"{rival}: before epoch 4 in {early[rival]} of {n} seeds", by_seeds(n - early[rival], n)),
    ]


def fetchreach(results: summaries.Results, threshold: float = -2.5) -> list[Claim]:
    """Table V's top row; "surpassing -2.5 rewards per episode by 25,000 timesteps ... approximately
    100,000 timesteps for the next best agent"."""
    return [_table_v("FetchReach", results)[2], *_speed("FetchReach", results, threshold)]


SECTIONS = {"reacher": reacher, "walker2d": walker2d, "halfcheetah": halfcheetah, "fetchreach": fetchreach}


def rows(claims: Sequence[Claim]) -> list[dict[str, Any]]:
    return [c.row() for c in claims]


def compare_protocols(section: str, ours: summaries.Results, published: summaries.Results) -> "pd.DataFrame":
    """``side_by_side`` of RL section ``section``'s claims (a key of ``SECTIONS``) on our sweep and
    the as-published one, as a table (empty while the as-published sweep has no finished seed)."""
    import pandas as pd

    if not published:
        return pd.DataFrame()
    return pd.DataFrame(side_by_side(SECTIONS[section](ours), SECTIONS[section](published)))


def side_by_side(ours: Sequence[Claim], published: Sequence[Claim]) -> list[dict[str, Any]]:
    """The same claims scored on two sweeps (our protocol, the paper's own: ``tasks.as_published``):
    per claim, both sets of evidence and verdicts, and whether the verdict changes."""
    by_claim = {c.claim: c for c in published}
    out = []
    for c in ours:
        p = by_claim.get(c.claim)
        out.append({"claim": c.claim, "paper": c.paper, "ours": c.ours, "ours: verdict": c.verdict,
                    "as published": "—" if p is None else p.ours, "as published: verdict": "—" if p is None else p.verdict,
                    "verdict changes": p is not None and p.verdict != c.verdict})
    return out


__all__ = ["Claim", "NOT", "PARTLY", "REPRODUCED", "SECTIONS", "by_parts", "by_seeds", "fetchreach", "halfcheetah", "halfcheetah_kinematics", "mnist", "reacher",
           "compare_protocols", "rows", "side_by_side", "walker2d"]
