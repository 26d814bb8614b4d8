"""Summaries over seeds of a sweep's results: evaluation tables, learning curves, speed claims.

``results`` is ``jobs.load_results``' ``{seed: {job name: JobResult}}`` (``renaissance.rl.results``).
"""
from __future__ import annotations

from typing import Any

import numpy as np
from scipy import stats

from renaissance.rl.results import Results
from renaissance.rl.taskconfig import FUSED, NEW

REACHES_AT = 0.5
"""The success share (of a seed's evaluation episodes) at or above which a job *reaches* its goals."""


def eval_table(results: Results, names: tuple[str, ...], key: str) -> dict[str, dict[str, float]]:
    """Per job name: mean and spread of the ``key`` evaluation returns over seeds.

    ``mean``: mean over seeds of each seed's 10-episode mean; ``seed_std``: std (ddof=1)
    of those means across seeds; ``episode_std``: mean over seeds of the within-seed
    10-episode std (the paper's "±" is this, for its single seed).
    """
    out = {}
    for name in names:
        per_seed = [np.asarray(r[name].returns(key), dtype=float) for r in results.values()]
        means = np.array([e.mean() for e in per_seed])
        out[name] = {
            "mean": float(means.mean()),
            "seed_std": float(means.std(ddof=1)) if len(means) > 1 else float("nan"),
            "episode_std": float(np.mean([e.std() for e in per_seed])),
            "n_seeds": len(means),
        }
    return out


def parents_in(results: Results) -> tuple[str, ...]:
    """The parents among ``results``' jobs (those evaluated on their own variant), in their order."""
    return tuple(n for n, r in next(iter(results.values()), {}).items() if r.has("eval_own"))


def arms_in(results: Results) -> tuple[str, ...]:
    """The retraining arms among ``results``' jobs (those evaluated on the new domain before retraining), in their order."""
    return tuple(n for n, r in next(iter(results.values()), {}).items() if r.has("eval_before"))


def curves_by_arm(results: Results, names: tuple[str, ...]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The timestep grid and ``{name: (n_seeds, len(grid))}`` training-episode return curves of jobs ``names``."""
    first = next(iter(results.values()))
    grid = np.array(first[names[0]].grid)
    return grid, {n: np.array([r[n].curve for r in results.values()], dtype=float) for n in names}


def steps_to_threshold(grid: list[int], curve: list[float], threshold: float) -> int | None:
    """First grid timestep whose curve value is >= ``threshold`` (None: never)."""
    for g, v in zip(grid, curve):
        if np.isfinite(v) and v >= threshold:
            return g
    return None


def threshold_table(results: Results, threshold: float, names: tuple[str, ...]) -> dict[str, list[int | None]]:
    """Per arm, per seed: first grid timestep at which the training curve reaches ``threshold``."""
    return {arm: [steps_to_threshold(r[arm].grid, r[arm].curve, threshold) for r in results.values()]
            for arm in names}





def threshold_summary(reach: dict[str, list[int | None]]) -> dict[str, dict[str, float]]:
    """Per arm of ``threshold_table``'s output: the seeds reaching the threshold, and the median
    step at which they did (NaN when none did)."""
    out = {}
    for arm, steps in reach.items():
        hit = [s for s in steps if s is not None]
        out[arm] = {"seeds reaching": len(hit), "of seeds": len(steps),
                    "median steps (those reaching)": float(np.median(hit)) if hit else float("nan")}
    return out


def curve_end(results: Results, name: str, windows: int = 5) -> np.ndarray:
    """Per seed, the mean of the last ``windows`` points of job ``name``'s training curve
    ("by the end of the retraining period"): ``(n_seeds,)``."""
    return np.array([np.nanmean(np.asarray(r[name].curve, dtype=float)[-windows:]) for r in results.values()])


def curve_mean(results: Results, name: str, until: int | None = None) -> np.ndarray:
    """Per seed, the mean of job ``name``'s training curve (the area under it over its length:
    higher means it learned sooner or better), over the grid points up to ``until`` timesteps if
    given, else over the whole curve: ``(n_seeds,)``."""
    out = []
    for r in results.values():
        curve, grid = np.asarray(r[name].curve, dtype=float), np.asarray(r[name].grid)
        if until is not None:
            if until < grid[0]:
                raise ValueError(f"until={until} is before the curve's first point ({grid[0]} timesteps)")
            curve = curve[grid <= until]
        out.append(np.nanmean(curve))
    return np.array(out)


def episode_extremes(results: Results, names: tuple[str, ...], key: str) -> dict[str, dict[str, float]]:
    """Per job: the mean over seeds of the minimum, maximum and mean of its ``key`` episodes
    (the paper's "highest minimum, maximum and mean reward ... over 10 evaluation episodes")."""
    out = {}
    for name in names:
        eps = [np.asarray(r[name].returns(key), dtype=float) for r in results.values()]
        out[name] = {"min": float(np.mean([e.min() for e in eps])), "max": float(np.mean([e.max() for e in eps])),
                     "mean": float(np.mean([e.mean() for e in eps])), "std": float(np.mean([e.std() for e in eps]))}
    return out


def success_table(results: Results) -> dict[str, dict[str, float]]:
    """Per job, the mean over seeds of the share of evaluation episodes ending in success
    (``<key>_success``, where the env reports ``is_success``; NaN where it does not)."""
    keys = {p: ("eval_own", "eval_new") for p in parents_in(results)} | {a: ("eval_before", "eval_after") for a in arms_in(results)}
    names = {"eval_own": "own variant", "eval_new": "new domain", "eval_before": "before retraining",
             "eval_after": "after retraining"}
    return {job: {names[k]: float(np.mean([r[job].success_share(k) for r in results.values()]))
                  for k in ks} for job, ks in keys.items()}


def reaching_table(results: Results, success_at: float = REACHES_AT) -> dict[str, dict[str, Any]]:
    """Per job, from the success each evaluation recorded (``<key>_success``): the mean share of
    episodes ending in success over seeds, the seeds *reaching* (a share of at least ``success_at``)
    and the seeds that do not. Parents are read on their own variant, arms after retraining."""
    keys = {p: "eval_own" for p in parents_in(results)} | {a: "eval_after" for a in arms_in(results)}
    out = {}
    for job, key in keys.items():
        share = {s: r[job].success_share(key) for s, r in results.items()}
        missing = [s for s, v in share.items() if not np.isfinite(v)]
        if missing:
            raise ValueError(f"{job}: seeds {missing} recorded no success for {key} (only envs that report "
                             "is_success record it)")
        failing = [s for s, v in share.items() if v < success_at]
        out[job] = {"measured on": "own variant" if key == "eval_own" else "after retraining",
                    "success": float(np.mean(list(share.values()))),
                    "seeds reaching": f"{len(share) - len(failing)} of {len(share)}",
                    "seeds not reaching": ", ".join(map(str, failing)) or "none"}
    return out


def population_rates(results: Results) -> dict[int, float]:
    """Mean agent-steps/s of the population trainer's units, by population size (K)."""
    rates: dict[int, list[float]] = {}
    for jobs in results.values():
        for r in jobs.values():
            if r.population_size is not None:
                rates.setdefault(r.population_size, []).append(r.population_steps_per_second)
    return {k: float(np.mean(v)) for k, v in sorted(rates.items())}


def seed_means(results: Results, name: str, key: str) -> np.ndarray:
    """Each seed's mean over its evaluation episodes of job ``name``'s ``key`` returns: ``(n_seeds,)``."""
    return np.array([np.mean(r[name].returns(key)) for r in results.values()], dtype=float)


def compare_runs(a: Results, b: Results, rows: list[tuple[str, str]], alpha: float = 0.05,
                 equivalence: float | None = None) -> dict[str, dict[str, Any]]:
    """Do two sweeps of one protocol (say, two trainers) differ? Per ``(job name, result key)`` row:
    both means over seeds, their difference, Welch's t-test and the Mann-Whitney U test on the
    per-seed means, and ``agrees``: Welch's test does not reject equality at ``alpha`` divided by
    the number of rows (Bonferroni). That is the absence of a detected difference, not evidence of
    agreement: with few seeds only large differences are detectable. The Mann-Whitney p is reported
    beside it only (5 runs against 5 cannot reach a two-sided p below 0.0079).

    ``equivalence``: a stated margin ``e``; then each row also gets Welch's TOST p of
    ``|mean b - mean a| >= e`` and ``equivalent`` (TOST rejects at ``alpha``; all rows equivalent
    together is an intersection-union test, so no correction): agreement shown, not assumed."""
    level = alpha / len(rows)
    out = {}
    for name, key in rows:
        x, y = seed_means(a, name, key), seed_means(b, name, key)
        enough = len(x) > 1 and len(y) > 1
        welch = stats.ttest_ind(x, y, equal_var=False).pvalue if enough else float("nan")
        mwu = stats.mannwhitneyu(x, y, alternative="two-sided").pvalue
        row = {
            "mean a": float(x.mean()), "mean b": float(y.mean()), "difference (b - a)": float(y.mean() - x.mean()),
            "std a": float(x.std(ddof=1)) if len(x) > 1 else float("nan"),
            "std b": float(y.std(ddof=1)) if len(y) > 1 else float("nan"),
            "welch p": float(welch), "mann-whitney p": float(mwu), "level": level,
            "agrees": bool(not (welch < level)),
        }
        if equivalence is not None:
            if not equivalence > 0:
                raise ValueError(f"an equivalence margin must be positive, got {equivalence!r}")
            tost = float("nan")
            if enough:
                tost = max(float(stats.ttest_ind(y + equivalence, x, equal_var=False, alternative="greater").pvalue),
                           float(stats.ttest_ind(y - equivalence, x, equal_var=False, alternative="less").pvalue))
            row |= {"tost p": tost, "equivalent": bool(tost < alpha)}
        out[f"{name}: {key}"] = row
    return out



# ---------------------------------------------------------------------------
# Statistics across seeds and tasks (the cross-task notebook)
# ---------------------------------------------------------------------------

def bootstrap_ci(values: np.ndarray, confidence: float = 0.95, resamples: int = 10_000, seed: int = 0) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of ``values`` (one per seed); NaN for fewer than 2."""
    values = np.asarray(values, dtype=float)
    if len(values) < 2 or np.all(values == values[0]):
        return (float("nan"), float("nan")) if len(values) < 2 else (float(values[0]), float(values[0]))
    ci = stats.bootstrap((values,), np.mean, confidence_level=confidence, n_resamples=resamples, method="percentile",
                         random_state=np.random.default_rng(seed)).confidence_interval
    return float(ci.low), float(ci.high)


def normalized_finals(results_by_task: dict[str, Results], names: tuple[str, ...], key: str = "eval_after") -> dict[str, dict[str, np.ndarray]]:
    """Per task, per arm, each seed's mean ``key`` return scaled to [0, 1] by the task's range: 0 is
    the lowest per-seed mean of any arm on that task, 1 the highest (so tasks weigh alike)."""
    out = {}
    for task, results in results_by_task.items():
        raw = {n: seed_means(results, n, key) for n in names}
        lo, hi = min(v.min() for v in raw.values()), max(v.max() for v in raw.values())
        out[task] = {n: (v - lo) / (hi - lo) if hi > lo else np.zeros_like(v) for n, v in raw.items()}
    return out


def iqm(x: np.ndarray) -> float:
    """Interquartile mean: the mean of the middle 50 % (robust, and efficient with few runs)."""
    return float(stats.trim_mean(np.asarray(x, dtype=float), 0.25))


def aggregate_iqm(scores: dict[str, dict[str, np.ndarray]], name: str, resamples: int = 5_000, seed: int = 0,
                  confidence: float = 0.95) -> tuple[float, float, float]:
    """IQM of arm ``name``'s normalised scores pooled over tasks, with a stratified bootstrap interval
    (seeds resampled within each task)."""
    rng = np.random.default_rng(seed)
    pooled = np.concatenate([s[name] for s in scores.values()])
    boots = [iqm(np.concatenate([rng.choice(s[name], len(s[name])) for s in scores.values()])) for _ in range(resamples)]
    a = (1 - confidence) / 2
    return iqm(pooled), float(np.quantile(boots, a)), float(np.quantile(boots, 1 - a))


def probability_of_improvement(scores: dict[str, dict[str, np.ndarray]], x: str, y: str) -> float:
    """P(a run of ``x`` beats a run of ``y``) on a random task: per task the Mann-Whitney U
    statistic over all seed pairs (ties count half), averaged over tasks."""
    per_task = []
    for s in scores.values():
        a, b = s[x][:, None], s[y][None, :]
        per_task.append(float(((a > b) + 0.5 * (a == b)).mean()))
    return float(np.mean(per_task))


def profile_distances(motion: dict[str, dict[str, float]]) -> dict[str, float]:
    """The distances (Euclidean, between joint-motion profiles ``{job: {joint: std}}``, see
    ``renaissance.paper.kinematics``) the kinematics claims compare, in one seed: each retrained original to its parent and the new agent to that parent; the fused
    agent to the new agent and to each retrained original."""
    v = {k: np.array(list(p.values())) for k, p in motion.items()}

    def d(a: str, b: str) -> float:
        return float(np.linalg.norm(v[a] - v[b]))

    return {"original 1 - parent 1": d("original 1", "parent 1"), "new - parent 1": d(NEW, "parent 1"),
            "original 2 - parent 2": d("original 2", "parent 2"), "new - parent 2": d(NEW, "parent 2"),
            "fused - new": d(FUSED, NEW), "fused - original 1": d(FUSED, "original 1"),
            "fused - original 2": d(FUSED, "original 2")}


def reach_summary(reach: dict[int, dict[str, dict[str, float]]], success_at: float = REACHES_AT) -> dict[str, dict[str, float]]:
    """Per job, the mean over seeds of each reach measure (``{seed: {job: {measure: mean}}}`` from
    ``kinematics.seed_reach``), and ``seeds reaching``: the seeds whose success share is at least
    ``success_at``."""
    first = next(iter(reach.values()))
    out = {}
    for job, measures in first.items():
        out[job] = {m: float(np.mean([r[job][m] for r in reach.values()])) for m in measures}
        out[job]["seeds reaching"] = sum(r[job]["success"] >= success_at for r in reach.values())
        out[job]["seeds"] = len(reach)
    return out


def seeds_with_parents_reaching(reach: dict[int, dict[str, dict[str, float]]], parents: tuple[str, ...],
                                success_at: float = REACHES_AT) -> list[int]:
    """The seeds of ``reach`` (``kinematics.seed_reach`` per seed) in which every one of ``parents``
    succeeds in at least ``success_at`` of its own-region episodes."""
    return [s for s, r in reach.items() if all(r[p]["success"] >= success_at for p in parents)]


def by_parents_reaching(results: Results, reach: dict[int, dict[str, dict[str, float]]], parents: tuple[str, ...],
                        success_at: float = REACHES_AT) -> dict[str, Results]:
    """``results`` split into ``"both parents reach"`` (``seeds_with_parents_reaching``) and ``"a
    parent does not"``, each group's seeds in order; empty groups are left out."""
    both = set(seeds_with_parents_reaching(reach, parents, success_at))
    groups = {"both parents reach": {s: r for s, r in results.items() if s in both},
              "a parent does not": {s: r for s, r in results.items() if s not in both}}
    return {label: g for label, g in groups.items() if g}


__all__ = ["REACHES_AT", "arms_in", "parents_in", "aggregate_iqm", "bootstrap_ci", "by_parents_reaching", "compare_runs", "curve_end", "curve_mean", "curves_by_arm",
           "episode_extremes", "eval_table", "iqm", "normalized_finals", "population_rates", "probability_of_improvement", "profile_distances", "reach_summary", "reaching_table", "seed_means", "seeds_with_parents_reaching",
           "steps_to_threshold", "success_table", "threshold_summary", "threshold_table"]
