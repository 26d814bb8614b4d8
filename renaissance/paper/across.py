"""The cross-task notebook's (06) tables and figures: the paper's four RL sections side by side.

Each function is one of 06's cells, so that the notebook holds narrative and calls:

    configs = across.rl_configs(SCALE)           # {title: config}, our protocol
    results = across.rl_results(configs, SCALE)  # {title: {seed: {job: result}}}, read from disk
    across.tables_iv_v(results)                  # Tables IV and V: paper | ours [95 % t-interval]
    across.iqm_table(results)                    # normalised finals: IQM and P(fused > arm)
"""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import display

from renaissance.analysis import claim_tables, section, stat_tests, summaries
from renaissance.analysis.claim import Claim
from renaissance.analysis.plots import job_colors
from renaissance.analysis.report import FullTable, architecture_table
from renaissance.fusion.policies import actor_layers
from renaissance.paper import answer, figures, mnist, numbers, preregistration, sections
from renaissance.paper.configs import ARMS, PARENTS
from renaissance.rl import episodes
from renaissance.rl.results import Results
from renaissance.rl.taskconfig import FUSED, NEW, TaskConfig, arms_of, kw, parents_of
from renaissance.sweeps import jobs

Pilot = Mapping[tuple[str, str], Sequence[Claim]]
"""``preregistration.pilot``: ``{(section title, protocol): claims}``"""


def rl_configs(scale: str, protocol: str = "ours") -> dict[str, TaskConfig]:
    """Each RL section's config at ``scale`` under ``protocol``, by its title."""
    return {s.title: s.config(scale, protocol) for s in sections.RL_SECTIONS}


def rl_results(configs: Mapping[str, TaskConfig], scale: str) -> dict[str, Results]:
    """The finished seeds of each config, read from disk (nothing is trained here)."""
    return {title: jobs.load_results(c, scale) for title, c in configs.items()}


def committed_configs(scale: str, protocol: str = "ours", plan: Mapping[str, Any] | None = None) -> dict[str, TaskConfig]:
    """Each RL section's config with every seed it has: the pilot's and the plan's confirmatory ones
    (for the tables that show everything committed, not only the pilot)."""
    plan = preregistration.read() if plan is None else plan
    out = {}
    for title, config in rl_configs(scale, protocol).items():
        planned = plan["sections"].get(title, {}).get(protocol, {}).get("seeds", [])
        out[title] = dataclasses.replace(config, seeds=tuple(sorted({*config.seeds, *planned})))
    return out


def seeds_status(scale: str, plan: Mapping[str, Any] | None = None) -> pd.DataFrame:
    """Per section and protocol, the committed seeds: the pilot's and the confirmatory run's planned ones."""
    plan = preregistration.read() if plan is None else plan
    rows = {}
    for protocol, name in (("ours", "ours"), ("published", "as published")):
        pilots, everything = rl_configs(scale, protocol), committed_configs(scale, protocol, plan)
        for title, config in everything.items():
            pilot = pilots[title].seeds
            done = set(jobs.load_results(config, scale))
            fresh = [s for s in config.seeds if s not in pilot]
            rows[(title, name)] = {"pilot seeds": f"{len(done & set(pilot))} of {len(pilot)}",
                                   "confirmatory seeds": f"{len(done & set(fresh))} of {len(fresh)}" if fresh else "—",
                                   "seeds committed": len(done)}
    return pd.DataFrame(rows).T.rename_axis(["section", "protocol"])


def architectures(configs: Mapping[str, TaskConfig]) -> pd.DataFrame:
    """Table I: the paper's layer widths beside ours (the actor's, input to output), MNIST's included."""
    widths = {"MNIST": [784] + [m.out_features for m in mnist.make_mlp() if hasattr(m, "out_features")],
              **{t: architecture_table(c)["ours, actor"].tolist() for t, c in configs.items()}}
    return pd.DataFrame({t: {"paper": numbers.ARCHITECTURE[t], "ours (actor)": widths.get(t, "—")}
                         for t in numbers.ARCHITECTURE if t in widths}).T


def method_figures(config: TaskConfig, results: Results, scale: str) -> None:
    """Figs. 1 and 2 from real trained models of the median seed: the concept (returns of each
    step), then the OT technique, its coupling and the matching distances of the first actor layer."""
    if not results:
        return
    seed = figures.median_seed(results)
    # constrained layout leaves room for the two-line suptitle, which tight_layout lets the y-label overlap
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8), layout="constrained")
    figures.plot_concept(axes, results[seed], job_colors(PARENTS + ARMS), parents_of(config), arms_of(config), seed=seed)
    plt.show()
    first = {job: actor_layers(jobs.load_job_model(config, scale, seed, job)[0])[0] for job in (*parents_of(config), NEW)}
    parents = [first[p] for p in parents_of(config)]
    fig, axes = plt.subplots(1, 3, figsize=(20, 5.8))
    figures.plot_ot_technique(axes[0], *parents)
    figures.plot_coupling(axes[1], *parents)
    distances = figures.matching_distances(*parents, first[NEW])
    figures.plot_matching_distances(axes[2], distances, third="the new agent")
    fig.tight_layout()
    plt.show()
    print("; ".join(f"{k}: mean distance {v.mean():.3f}" for k, v in distances.items()))


def new_domains_figure(configs: Mapping[str, TaskConfig]) -> None:
    """One frame of each section's new domain (its first reset at seed 0)."""
    fig, axes = plt.subplots(1, len(configs), figsize=(16, 3.6))
    for ax, (title, c) in zip(axes, configs.items()):
        env = episodes.make_env(c.env_id, kw(c.new_kwargs), render_mode="rgb_array")
        env.reset(seed=0)
        ax.imshow(env.render())
        ax.set_title(title)
        ax.axis("off")
        env.close()
    plt.show()


def _paper_and_ours(r: Results, job: str, key: str, paper_value: tuple[float, float]) -> str:
    """"paper | ours": the paper's mean, then ours with its 95 % t-interval over seeds."""
    ours = "pending"
    if r:
        v = summaries.seed_means(r, job, key)
        lo, hi = stat_tests.t_interval(v, 0.95)
        ours = f"{v.mean():.2f} [{lo:.2f}, {hi:.2f}]" if len(v) > 1 else f"{v.mean():.2f}"
    return f"{paper_value[0]:.2f} | {ours}"


def tables_iv_v(results: Mapping[str, Results]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Table IV (each parent on its own variant) and Table V (each arm after retraining), one
    column per section, each cell "paper | ours [95 % t-interval]" over the seeds of ``results``
    (06 passes every committed seed, pilot and confirmatory); rows by ``numbers``' one map."""
    table_iv = pd.DataFrame({t: {p: _paper_and_ours(results[t], p, "eval_own", numbers.PARENTS[t][row])
                                 for p, row in numbers.PARENT_ROWS.items()} for t in results})
    table_v = pd.DataFrame({t: {a: _paper_and_ours(results[t], a, "eval_after", numbers.RETRAINED[t][row])
                                for a, row in numbers.ARM_ROWS.items()} for t in results})
    return table_iv.rename_axis("Table IV: paper | ours"), table_v.rename_axis("Table V: paper | ours")


def power_table(pilot: Pilot) -> FullTable:
    """Every pilot claim's design-stage power (``claim_tables.power_table``), with its protocol; the
    standard deviations shown to three significant digits (the plan used them whole)."""
    frames = [claim_tables.power_table(c).assign(protocol=p) for (_, p), c in pilot.items() if c]
    if not frames:  # no section's pilot is on disk (06 run on its own before 01-05 at smoke scale)
        return FullTable(pd.DataFrame(), caption="no pilot claim is on disk yet: run the sections' notebooks first")
    frame = pd.concat(frames, ignore_index=True)
    frame["sd"] = [float(f"{x:.3g}") if pd.notna(x) else x for x in frame["sd"]]
    return FullTable(frame)


def protocol_changes(pilot: Pilot, published: Mapping[str, Results]) -> pd.DataFrame:
    """Every claim scored under both protocols, side by side, with the fields in which the two
    protocols differ; prints how many as-published seeds each section has and how many verdicts
    change, and shows the claims whose verdict changes. An empty frame while no section has both."""
    both = []
    for title in (s.title for s in sections.SECTIONS.values()):
        ours, theirs = pilot[(title, "ours")], pilot[(title, "published")]
        if ours and theirs:
            fields = answer.differing_fields(title)
            for row in claim_tables.side_by_side(ours, theirs):
                both.append({"section": title, **row, "seeds (ours / as published)": f"{ours[0].seeds} / {theirs[0].seeds}",
                             "fields that differ": ", ".join(fields)})
    print("as published: " + ", ".join(f"{t} {len(r)} seeds" if r else f"{t} pending" for t, r in published.items()))
    frame = pd.DataFrame(both)
    if len(frame):
        changed = frame[frame["verdict changes"]]
        per_section = frame.groupby("section", sort=False)["verdict changes"].sum()
        print(f"verdicts that change: {len(changed)} of {len(frame)} claims; "
              + ", ".join(f"{t} {n} of {(frame['section'] == t).sum()}" for t, n in per_section.items()))
        display(FullTable(changed[["section", "claim", "ours: verdict", "as published: verdict", "fields that differ"]])
                if len(changed) else "no verdict changes")
    return frame


def protocol_table(both: pd.DataFrame) -> FullTable | str:
    """``protocol_changes``' frame in full (every claim, both protocols), or a line while it is empty."""
    return FullTable(both.drop(columns="fields that differ")) if len(both) else "no section has both protocols yet"


def alignment(scale: str) -> pd.DataFrame:
    """How far OT moves the neurons, per RL section under both protocols (``section.alignment_summary``)."""
    return section.alignment_summary({f"{s.title}, {label}": s.config(scale, protocol)
                                      for s in sections.RL_SECTIONS
                                      for label, protocol in (("ours", "ours"), ("as published", "published"))}, scale)


def iqm_table(results: Mapping[str, Results]) -> pd.DataFrame:
    """The arms' normalised final returns pooled over the sections with results: the IQM with its
    stratified-bootstrap 95 % interval, and P(fused > arm); prints which sections are pooled."""
    done = {t: r for t, r in results.items() if r}
    print(f"tasks pooled: {list(done)}")
    if not done:  # nothing to pool yet (06 run before the sections' notebooks at smoke scale)
        return pd.DataFrame(columns=["IQM", "low", "high", "P(fused > arm)"])
    scores = summaries.normalized_finals(done, ARMS)
    aggregate = pd.DataFrame({a: dict(zip(("IQM", "low", "high"), summaries.aggregate_iqm(scores, a))) for a in ARMS}).T
    aggregate["P(fused > arm)"] = [summaries.probability_of_improvement(scores, FUSED, a) if a != FUSED else np.nan
                                   for a in ARMS]
    return aggregate.round(3)


def claims_under(pilot: Pilot, protocol: str) -> list[Claim]:
    """Every pilot claim under ``protocol``, the sections in order."""
    return [c for (_, p), cs in pilot.items() if p == protocol for c in cs]


def with_model_claims(scored: Sequence[Claim], configs: Mapping[str, TaskConfig], results: Mapping[str, Results],
                      scale: str) -> list[Claim]:
    """``scored`` and the claims read from the models themselves (HalfCheetah's kinematics; cached),
    which are scored under our protocol alone."""
    out = list(scored)
    for s in sections.RL_SECTIONS:
        if s.model_claims is not None and results[s.title]:
            out += s.model_claims(configs[s.title], scale, results[s.title])
    return out


__all__ = ["Pilot", "alignment", "architectures", "claims_under", "iqm_table", "method_figures",
           "new_domains_figure", "power_table", "protocol_changes", "protocol_table", "rl_configs", "rl_results",
           "seeds_status", "tables_iv_v", "with_model_claims"]
