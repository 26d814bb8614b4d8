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

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from . import paper, summaries, verdicts
from .protocol import ARMS, TaskConfig
from .verdicts import CONTRADICTED, INCONCLUSIVE, PARTLY, REPRODUCED, Decision

VERDICTS = (REPRODUCED, PARTLY, INCONCLUSIVE, CONTRADICTED)
RIVALS = tuple(a for a in ARMS if a != "fused")
RETRAINED_FROM_SCRATCH_OR_PARENTS = ("new", "original 1", "original 2")
"""the abstract's "either retraining the parent policies or training a new policy from scratch\""""
ABOUT = 2.0
""""about N timesteps" holds within this factor of N either way"""
STAYS = 0.9
""""consistent": once past the threshold, the curve is at or above it at this share of the later
points (one dip in ten evaluation windows is noise in a training curve, not inconsistency)"""


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and our verdict on it: one ``Decision`` per part of the claim."""

    section: str
    claim: str
    paper: str
    parts: tuple[Decision, ...]
    labels: tuple[str, ...] = ()
    """names of the parts (``min``, ``max`` ...) when there are several"""

    @property
    def verdict(self) -> str:
        return verdicts.combine(self.parts)

    @property
    def seeds(self) -> int:
        return max(p.seeds for p in self.parts)

    def _joined(self, attr: str) -> str:
        texts = [getattr(p, attr) for p in self.parts]
        if len(texts) == 1:
            return texts[0]
        return " | ".join(f"{label} ({p.verdict}): {t}" if attr == "statistic" else f"{label}: {t}"
                          for label, p, t in zip(self.labels, self.parts, texts))

    @property
    def ours(self) -> str:
        """our statistic and its interval, per part"""
        return self._joined("statistic")

    @property
    def per_seed(self) -> str:
        return self._joined("per_seed")

    def seeds_needed(self) -> int | None:
        """Seeds that would decide each inconclusive part at its observed effect
        (``verdicts.seeds_needed``); None when some part needs more than ``verdicts.MAX_SEEDS``."""
        needs = [verdicts.seeds_needed(p) for p in self.parts if p.verdict == INCONCLUSIVE]
        if not needs:
            return self.seeds
        return None if any(n is None for n in needs) else max(needs)

    def seeds_needed_text(self) -> str:
        """``seeds_needed`` as a table shows it: "—" for a decided claim."""
        if not any(p.verdict == INCONCLUSIVE for p in self.parts):
            return "—"
        n = self.seeds_needed()
        return f"more than {verdicts.MAX_SEEDS}" if n is None else str(n)

    def row(self) -> dict[str, Any]:
        return {"section": self.section, "claim": self.claim, "paper": self.paper, "verdict": self.verdict,
                "ours": self.ours, "per seed": self.per_seed, "seeds": self.seeds,
                "seeds needed": self.seeds_needed_text()}


def _claim(section: str, text: str, paper_says: str, *parts: Decision, labels: Sequence[str] = ()) -> Claim:
    if len(parts) > 1 and len(labels) != len(parts):
        raise ValueError("a claim of several parts names each part")
    return Claim(section, text, paper_says, tuple(parts), tuple(labels))


def _per_arm(results: summaries.Results, key: str, stat: Callable[[np.ndarray], float] = np.mean,
             names: Sequence[str] = ARMS) -> dict[str, np.ndarray]:
    """Per arm, each seed's ``stat`` of its ``key`` evaluation episodes: ``{arm: (n_seeds,)}``."""
    return {a: np.array([stat(np.asarray(r[a][key], dtype=float)) for r in results.values()]) for a in names}


def _with_per_seed(d: Decision, texts: Sequence[str]) -> Decision:
    return replace(d, per_seed=", ".join(texts))


def _highest_mean(section: str, results: summaries.Results) -> Claim:
    return _claim(section, "Table V: the fused agent has the highest mean reward after retraining",
                  f"fused {paper.RETRAINED[section]['fused'][0]:.2f}, the highest",
                  verdicts.compare(_per_arm(results, "eval_after"), "fused", RIVALS))


def _mean_and_std(section: str, results: summaries.Results) -> Claim:
    return _claim(section, "the fused agent has the highest mean and the lowest std of evaluation reward",
                  f"fused {paper.RETRAINED[section]['fused'][0]:.2f} ± {paper.RETRAINED[section]['fused'][1]:.2f}",
                  verdicts.compare(_per_arm(results, "eval_after"), "fused", RIVALS),
                  verdicts.compare(_per_arm(results, "eval_after", np.std), "fused", RIVALS, larger=False),
                  labels=("highest mean", "lowest std"))


def _ot_against_naive(section: str, results: summaries.Results) -> list[Claim]:
    """The method's premise, "naive policy averaging ... is ineffective" (Sec. III): OT fusion
    against naive averaging on the new domain, before and after retraining."""
    naive = paper.RETRAINED[section]["naive averaging"][0]
    before, after = _ot_against_naive_claims(section, results)
    return [before, replace(after, paper=f"naive averaging {naive:.2f}, the lowest of Table V")]


def _ot_against_naive_claims(section: str, results: summaries.Results) -> list[Claim]:
    return [
        _claim(section, "OT fusion starts above naive averaging on the new domain (before retraining)",
               "naive averaging is ineffective (Sec. III)",
               verdicts.compare(_per_arm(results, "eval_before", names=("fused", "naive averaging")), "fused",
                                ["naive averaging"])),
        _claim(section, "the OT-fused agent ends above the naive-averaging agent after retraining",
               "naive averaging is ineffective (Sec. III)",
               verdicts.compare(_per_arm(results, "eval_after", names=("fused", "naive averaging")), "fused",
                                ["naive averaging"])),
    ]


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
        _claim(section, f"the fused agent surpasses {threshold:g} rewards per episode by {by:,} timesteps", f"{by // 1000}k",
               _with_per_seed(verdicts.share(fused), ["never" if s is None else f"{s // 1000}k" for s in reach["fused"]])),
        _claim(section, f"the next best agent needs about {about:,} timesteps ({lo / 1000:g}k-{hi / 1000:g}k)",
               f"{about // 1000}k",
               _with_per_seed(verdicts.share(near), ["never" if nb is None else f"{nb[1]} {nb[0] // 1000}k" for nb in next_best])),
    ]


def _consistent(section: str, results: summaries.Results, threshold: float) -> Claim:
    """"high consistent performance": per seed, once the fused curve passes ``threshold`` it stays
    at or above it at ``STAYS`` of the later points (a seed that never passes it: no)."""
    hits, texts = [], []
    for r in results.values():
        curve = np.asarray(r["fused"]["curve"], dtype=float)
        above = np.flatnonzero(curve >= threshold)
        if not len(above):
            hits.append(False)
            texts.append("never passes")
            continue
        kept = float(np.mean(curve[above[0]:] >= threshold))
        hits.append(kept >= STAYS)
        texts.append(f"{kept:.0%} of points after passing")
    return _claim(section, f"the fused agent's performance is consistent: once past {threshold:g}, it stays there "
                  f"(at or above it at {STAYS:.0%} of the later points)",
                  "high consistent performance", _with_per_seed(verdicts.share(hits), texts))


def _less_compute(section: str, results: summaries.Results,
                  rivals: Sequence[str] = RETRAINED_FROM_SCRATCH_OR_PARENTS) -> Claim:
    """The abstract's "requiring less time and computational resources than either retraining the
    parent policies or training a new policy from scratch". Per seed and rival, the level is the
    rival's final return (its curve's end, ``summaries.curve_end``); the claim holds in a seed when
    the fused curve reaches that level in fewer steps than the rival's own curve first does. The
    per-seed text is the fused arm's steps as a share of the rival's."""
    parts = []
    for rival in rivals:
        level = summaries.curve_end(results, rival)
        hits, texts = [], []
        for r, lv in zip(results.values(), level):
            grid = r[rival]["grid"]
            theirs = summaries.steps_to_threshold(grid, r[rival]["curve"], lv)
            mine = summaries.steps_to_threshold(r["fused"]["grid"], r["fused"]["curve"], lv)
            hits.append(mine is not None and theirs is not None and mine < theirs)
            texts.append("never" if mine is None else f"{mine / theirs:.0%}" if theirs else "—")
        parts.append(_with_per_seed(verdicts.share(hits), texts))
    return _claim(section, "the fused start reaches each rival's final return in fewer steps than the rival does "
                  "(less time and compute than retraining a parent or training anew)",
                  "less time and computational resources (abstract)", *parts,
                  labels=tuple(f"vs {a}" for a in rivals))


def reacher(results: summaries.Results, threshold: float = 15.0) -> list[Claim]:
    """Table V's top row and spread; "fused surpasses 15 after 200,000 timesteps; the next best
    ~350,000"; its consistency; the premise and the abstract's compute claim."""
    return [
        _highest_mean("Reacher", results),
        _claim("Reacher", "Table V: the fused agent has the smallest episode std after retraining",
               f"fused {paper.RETRAINED['Reacher']['fused'][1]:.2f}, the smallest",
               verdicts.compare(_per_arm(results, "eval_after", np.std), "fused", RIVALS, larger=False)),
        *_speed("Reacher", results, threshold),
        _consistent("Reacher", results, threshold),
        *_ot_against_naive("Reacher", results),
        _less_compute("Reacher", results),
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
        _claim("Walker2d", f"the fused agent is the only one surpassing {threshold:g} per episode by the end of retraining",
               "fused only", _with_per_seed(verdicts.share(only), texts)),
        _claim("Walker2d", "the fused agent has the highest minimum, maximum and mean evaluation reward",
               "fused, all three", *(verdicts.compare(_per_arm(results, "eval_after", f), "fused", RIVALS, digits=0)
                                     for f in (np.min, np.max, np.mean)),
               labels=("min", "max", "mean")),
        _consistent("Walker2d", results, threshold),
        *_ot_against_naive("Walker2d", results),
        _less_compute("Walker2d", results),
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
        _claim("HalfCheetah", "the fused agent learns much faster than the new agent (whole-curve mean)", "faster",
               verdicts.compare(speed, "fused", ["new"], digits=0)),
        _claim("HalfCheetah", "the fused agent overtakes the parent agents by the end of retraining (curve end)",
               "overtakes both", verdicts.compare(end, "fused", ["original 1", "original 2"], digits=0)),
        _mean_and_std("HalfCheetah", results),
        *_ot_against_naive("HalfCheetah", results),
        _less_compute("HalfCheetah", results),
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
        _claim("HalfCheetah", "the retrained parents keep the kinematics of their own training domain "
               "(each retrained original closer to its parent's joint motion than the new agent)", "kept",
               _with_per_seed(verdicts.share(kept), [f"{d['original 1 - parent 1']:.2f}/{d['original 2 - parent 2']:.2f} "
                                                     f"vs new {d['new - parent 1']:.2f}/{d['new - parent 2']:.2f}"
                                                     for d in dist])),
        _claim("HalfCheetah", "the fused agent shows the new domain's kinematics, as the new agent does "
               "(fused closer to the new agent's joint motion than to either retrained original)", "as new",
               _with_per_seed(verdicts.share(like_new), [f"{d['fused - new']:.2f} vs "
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
        _consistent("FetchReach", results, threshold),
        *_ot_against_naive("FetchReach", results),
        _less_compute("FetchReach", results),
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
        _claim("MNIST", "Table III: the fused model has the highest final test accuracy (%)",
               f"fused {paper.MNIST_RETRAINED['fused']['acc']} %", verdicts.compare(test["acc"], "fused", rivals, digits=3)),
        _claim("MNIST", "Table III: the fused model has the lowest final test loss (%)",
               f"fused {paper.MNIST_RETRAINED['fused']['loss']} %",
               verdicts.compare(test["loss"], "fused", rivals, larger=False, digits=3)),
        _claim("MNIST", "the fused model passes 95 % training and 90 % validation accuracy after 2 epochs", "2 epochs",
               _with_per_seed(verdicts.share(fused_by), ["never" if e is None else f"epoch {e}" for e in reach["fused"]])),
        _claim("MNIST", "the next best model needs at least 4 epochs", "4 epochs",
               _with_per_seed(verdicts.share([e is None or e >= c["next_best_epochs"] for e in next_best]),
                              ["never" if e is None else f"epoch {e}" for e in next_best])),
        _claim("MNIST", "the fused model mainly predicts true positives and true negatives "
               "(both rows of its normalised confusion matrix above one half)",
               f"true-positive rate {tp}, false-positive rate {fp}",
               _with_per_seed(verdicts.share([m[0, 0] > 0.5 and m[1, 1] > 0.5 for m in conf]),
                              [f"TPR {m[0, 0]:.3f} FPR {m[1, 0]:.3f}" for m in conf])),
        _claim("MNIST", "OT fusion starts above naive averaging on the new task (test accuracy %, before retraining)",
               "naive averaging is ineffective (Sec. III)", verdicts.compare(before, "fused", ["naive averaging"])),
        _claim("MNIST", "the OT-fused model ends above the naive-averaging model (test accuracy %, after retraining)",
               "naive averaging is ineffective (Sec. III)",
               verdicts.compare({a: test["acc"][a] for a in ("fused", "naive averaging")}, "fused", ["naive averaging"],
                                digits=3)),
    ]


def for_task(config: TaskConfig, results: summaries.Results) -> list[Claim]:
    """The claims any task can be held to, by the same rule, labelled with the task's name: the
    fused agent ends highest (against every other arm, an "original k" per parent), OT fusion
    against naive averaging before and after retraining, the compute claim against training anew
    and each retrained parent, and, when the task states a ``threshold``, that the fused agent's
    curve ends above it and stays there once past it."""
    from .protocol import arms_of

    name, arms = config.name, arms_of(config)
    rivals = [a for a in arms if a != "fused" and not a.startswith("one-shot: ")]
    originals = [a for a in arms if a.startswith("original ")]
    out = [_claim(name, "the fused agent has the highest mean reward after retraining", "—",
                  verdicts.compare(_per_arm(results, "eval_after", names=arms), "fused", rivals)),
           *(replace(c, section=name, paper="—") for c in _ot_against_naive_claims(name, results))]
    out.append(replace(_less_compute(name, results, ("new", *originals)), section=name, paper="—"))
    if config.threshold is not None:
        end = summaries.curve_end(results, "fused")
        out.append(_claim(name, f"the fused agent's training curve ends above {config.threshold:g}", "—",
                          _with_per_seed(verdicts.share(end > config.threshold), [f"{e:.4g}" for e in end])))
        out.append(replace(_consistent(name, results, config.threshold), paper="—"))
    return out


SECTIONS = {"reacher": reacher, "walker2d": walker2d, "halfcheetah": halfcheetah, "fetchreach": fetchreach}


def score(section: str, results: summaries.Results, threshold: float | None = None) -> list[Claim]:
    """The claims of RL section ``section`` (a key of ``SECTIONS``), at the config's ``threshold``
    when the section's claims have one (HalfCheetah's have none)."""
    if section not in SECTIONS:
        raise ValueError(f"no claims for {section!r}: the paper's RL sections are {sorted(SECTIONS)}")
    fn = SECTIONS[section]
    return fn(results) if threshold is None or section == "halfcheetah" else fn(results, threshold)


def rows(claims: Sequence[Claim]) -> list[dict[str, Any]]:
    return [c.row() for c in claims]


def table(claims: Sequence[Claim], section: bool = False) -> "report.FullTable":
    """The claims as a table whose text is never cut (HTML and plain text alike)."""
    from .report import FullTable

    import pandas as pd

    frame = pd.DataFrame(rows(claims))
    if frame.empty:
        return FullTable(frame)
    return FullTable(frame if section else frame.drop(columns="section"))


def counts(claims: Sequence[Claim]) -> "pd.DataFrame":
    """Per section (and, for several, all sections), how many claims have each verdict."""
    import pandas as pd

    frame = pd.DataFrame([{"section": c.section, "verdict": c.verdict} for c in claims])
    out = frame.groupby(["section", "verdict"], sort=False).size().unstack(fill_value=0)
    out = out.reindex(columns=[v for v in VERDICTS if v in out.columns])
    if len(out) > 1:
        out.loc["all sections"] = out.sum()
    return out


def seeds_needed_table(claims: Sequence[Claim]) -> "pd.DataFrame":
    """Every claim not decided at its seeds (inconclusive, or partly with an inconclusive part):
    how many seeds would decide it at the observed effect (``verdicts.seeds_needed``)."""
    import pandas as pd

    out = []
    for c in claims:
        if any(p.verdict == INCONCLUSIVE for p in c.parts):
            out.append({"section": c.section, "claim": c.claim, "verdict": c.verdict, "seeds": c.seeds,
                        "seeds needed": c.seeds_needed_text()})
    return pd.DataFrame(out, columns=["section", "claim", "verdict", "seeds", "seeds needed"])


def compare_protocols(section: str, ours: summaries.Results, published: summaries.Results,
                      threshold: float | None = None) -> "report.FullTable":
    """``side_by_side`` of RL section ``section``'s claims (a key of ``SECTIONS``) on our sweep and
    the as-published one, as a table (empty while the as-published sweep has no finished seed)."""
    import pandas as pd

    from .report import FullTable

    if not published:
        return FullTable(pd.DataFrame())
    return FullTable(pd.DataFrame(side_by_side(score(section, ours, threshold), score(section, published, threshold))))


def side_by_side(ours: Sequence[Claim], published: Sequence[Claim]) -> list[dict[str, Any]]:
    """The same claims scored on two sweeps (our protocol, the paper's own: ``tasks.as_published``):
    per claim, both statistics and verdicts, and whether the verdict changes."""
    by_claim = {c.claim: c for c in published}
    out = []
    for c in ours:
        p = by_claim.get(c.claim)
        out.append({"claim": c.claim, "paper": c.paper, "ours: verdict": c.verdict, "ours": c.ours,
                    "as published: verdict": "—" if p is None else p.verdict, "as published": "—" if p is None else p.ours,
                    "verdict changes": p is not None and p.verdict != c.verdict})
    return out


__all__ = ["ABOUT", "CONTRADICTED", "Claim", "INCONCLUSIVE", "PARTLY", "REPRODUCED", "SECTIONS", "STAYS", "VERDICTS", "summary",
           "compare_protocols", "counts", "fetchreach", "for_task", "halfcheetah", "halfcheetah_kinematics", "mnist", "reacher",
           "rows", "score", "seeds_needed_table", "side_by_side", "table", "walker2d"]


def summary(claims: Sequence[Claim]) -> str:
    """One Markdown sentence counting the verdicts of ``claims`` and the seeds they rest on."""
    if not claims:
        return "No claims scored yet (no finished seeds)."
    seeds = sorted({c.seeds for c in claims})
    n = {v: sum(c.verdict == v for c in claims) for v in VERDICTS}
    counted = ", ".join(f"{k} {v}" for v, k in n.items() if k)
    return (f"**{len(claims)} claims** scored at {' or '.join(map(str, seeds))} seeds: {counted}. "
            f"Each verdict is the rule of `renaissance.verdicts` (paired one-sided t-tests over seeds with "
            f"Holm's correction at a one-sided level of {verdicts.ALPHA}, or an exact binomial test on the "
            f"share of seeds); *inconclusive* means these seeds cannot tell, not that the claim fails.")
