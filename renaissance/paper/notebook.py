"""The standard cells of an RL section's notebook, from its ``Section`` record.

Notebooks 02-05 narrate their section and keep only the cells that are theirs; every cell they
share is a method here, so that a table or a reading is made in one place for all four:

    nb = SectionNotebook("walker2d", SCALE, TRAIN_MISSING)
    nb.config_table(); nb.architecture_table(); nb.coefficients_table()
    results = nb.run()
    nb.parents_table(); nb.before_table(); nb.curves(); nb.after_table()
    nb.verdicts(); nb.reading(); nb.confirmatory()
    nb.published_tables(); nb.compare_protocols(); nb.alignment(); nb.protocol_reading()
    nb.what_the_agents_do(); nb.throughput()

Each method displays what its cell shows, or returns it as the cell's last value.
"""
from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import pandas as pd
from IPython.display import Markdown, display

from renaissance.analysis import behaviour, claim, report, section, summaries
from renaissance.analysis.plots import show_renders
from renaissance.analysis.summaries import Results
from renaissance.paper import answer, claims, fetchreach, published, sections
from renaissance.rl.taskconfig import TaskConfig, arms_of, parents_of
from renaissance.sweeps.folder import SweepFolder
from renaissance.sweeps.scale import SCALES


class SectionNotebook:
    """One RL section's notebook at ``scale``: its record, its two sweeps (ours and the paper's own
    protocol) and their results, read or trained (``train_missing``) once and kept."""

    def __init__(self, key: str, scale: str, train_missing: bool = True):
        if scale not in SCALES:
            raise ValueError(f"RENAISSANCE_SCALE must be one of {SCALES}, got {scale!r}")
        self.section, self.scale, self.train_missing = sections.section(key), scale, train_missing
        self.config = self.section.config(scale)
        self.published_config = self.section.config(scale, "published")
        self.ours, self.theirs = SweepFolder(self.config, scale), SweepFolder(self.published_config, scale)
        self.parents, self.arms = parents_of(self.config), arms_of(self.config)
        self._results: dict[str, Any] | None = None
        self._published: tuple[Any, Any] | None = None

    # --- setup ------------------------------------------------------------------------------------
    def config_table(self) -> Any:
        return report.config_table(self.config)

    def architecture_table(self) -> Any:
        """Table I's column beside our actor's and critic's widths."""
        return report.architecture_table(self.config, self.section.architecture)

    def coefficients_table(self) -> Any:
        return report.coefficients_table(self.config)

    # --- our sweep --------------------------------------------------------------------------------
    def run(self) -> dict[int, dict[str, dict[str, Any]]]:
        """Our sweep's finished seeds, trained first where missing (``section.train_or_read``)."""
        if self._results is None:
            self._results = section.train_or_read(self.config, self.scale, train_missing=self.train_missing)
        return self._results

    @property
    def results(self) -> dict[int, dict[str, dict[str, Any]]]:
        return self.run()

    def parents_table(self) -> Any:
        """Table IV, the paper's column beside ours, with what the parents do."""
        return section.parents_table(self.config, self.results, self.section.paper_parents, scale=self.scale)

    def before_table(self, digits: int = 1) -> Any:
        return section.before_table(self.config, self.results, digits=digits)

    def curves(self, title: str | None = None) -> None:
        """The retraining curves with the section's threshold, shown."""
        section.plot_curves(self.config, self.results, title, threshold_label="the paper's threshold")
        plt.show()

    def steps_table(self) -> Any:
        """First grid timestep at which each arm's training curve reaches the section's threshold,
        per seed (None: not within the budget)."""
        reach = summaries.threshold_table(self.results, self.section.threshold, arms_of(self.config))
        return pd.DataFrame(reach, index=[f"seed {s}" for s in self.results], dtype=object).T

    def extremes(self) -> Any:
        """Each arm's minimum, maximum and mean evaluation return after retraining, means over seeds."""
        return pd.DataFrame(summaries.episode_extremes(self.results, arms_of(self.config), "eval_after")).T.round(1)

    def after_table(self) -> Any:
        """Table V, the paper's column beside ours, with what the arms do."""
        return section.after_table(self.config, self.results, self.section.paper_arms, scale=self.scale)

    def renders(self, by_gait: bool = False, **options: Any) -> None:
        """The fused agent's representative episodes after retraining (``plots.show_renders``);
        ``by_gait``: one that walks and one that stands, where its episodes do both."""
        moves = behaviour.of_jobs(self.config, self.scale, ["fused"]) if by_gait else None
        show_renders(self.config, self.scale, self.results, moves=moves, verb=behaviour.verb(self.config), **options)

    # --- verdicts ---------------------------------------------------------------------------------
    def evidence(self, digits: int = 0) -> None:
        print(evidence(self.section, self.config, self.results, self.scale, digits))

    def starts_reading(self, digits: int = 0) -> Markdown:
        return Markdown(starts_reading(self.section, self.config, self.results, digits))

    def scored(self) -> list:
        """The section's claims on our sweep (with those read from its models)."""
        return self.section.score(self.results, self.config, self.scale)

    def verdicts(self) -> Markdown:
        """The claims table, then its summary (the cell's value)."""
        scored = self.scored()
        display(claim.table(scored))
        return Markdown(claim.summary(scored))

    def reading(self) -> Markdown:
        return Markdown(claim.reading(self.scored()))

    def confirmatory(self) -> None:
        """The pre-registered confirmatory verdicts beside the pilot's, and where a protocol's planned
        seeds are all scored, the plan against them (``answer.confirmatory_cells``)."""
        for cell in answer.confirmatory_cells(self.section.title, self.scale):
            display(cell)

    # --- the paper's own protocol -----------------------------------------------------------------
    def published(self) -> tuple[Any, Any]:
        """The as-published sweep's finished seeds and the seeds whose parents are finished."""
        if self._published is None:
            _, results, parents = published.run_published(self.section.key, self.scale, self.train_missing)
            self._published = results, parents
        return self._published

    def published_tables(self) -> None:
        results, parents = self.published()
        for caption, table in published.protocol_tables(self.section.title, self.results, results, parents).items():
            print(caption)
            display(table)

    def compare_protocols(self) -> None:
        results, _ = self.published()
        if results:
            display(claims.compare_protocols(self.section.score(self.results, self.config),
                                             self.section.score(results, self.published_config)))

    def alignment(self) -> None:
        """How far OT moves the neurons under each protocol (``section.alignment_table``)."""
        for name, c in {"ours": self.config, "as published": self.published_config}.items():
            print(name)
            display(section.alignment_table(c, self.scale).round(2))

    def protocol_reading(self) -> None:
        results, parents = self.published()
        display(Markdown(published.protocol_reading(self.section.title, self.results, results, parents)))

    # --- behaviour and appendix ---------------------------------------------------------------------
    def what_the_agents_do(self) -> None:
        """The section's behaviour under both protocols: the pilot's seeds, then a protocol's
        confirmatory seeds once every planned one is finished (the behaviour claims stay exploratory
        there: the plan registers none). Locomotion: gaits (``answer.what_the_agents_do``);
        FetchReach: the goals reached (``fetchreach.what_the_agents_do``)."""
        configs = answer.behaviour_configs(self.section.title, self.config, self.published_config, self.scale)
        if self.section.key == "fetchreach":
            return fetchreach.what_the_agents_do(configs, self.scale)
        for out in answer.what_the_agents_do(self.section.title, configs, self.scale, behaviour.verb(self.config)):
            display(out)

    def throughput(self) -> None:
        job_rates, bench = report.throughput_tables(self.results, self.config)
        display(job_rates)
        if bench is not None:
            display(bench)


def evidence(record: sections.Section, config: TaskConfig, results: Results, scale: str, digits: int = 0) -> str:
    """The numbers the verdicts rest on: scale, seeds, trainer, the parents beside the paper's,
    every arm's start on the new domain."""
    own = summaries.eval_table(results, parents_of(config), "eval_own")
    before = summaries.eval_table(results, arms_of(config), "eval_before")
    trainers = sorted({r.get("trainer", "sb3") for s in results.values() for r in s.values()})
    paper = record.paper_parents
    return (f"Scale: {scale}, {len(results)} seeds, trainer {trainers}.\n"
            f"Parents (Table IV): ours " + " / ".join(f"{own[p]['mean']:.{digits}f}" for p in own)
            + " vs the paper's " + " / ".join(f"{paper[p][0]}" for p in own if p in paper)
            + "; before retraining: " + ", ".join(f"{a} {v['mean']:.{digits}f}" for a, v in before.items()) + ".")


def starts_reading(record: sections.Section, config: TaskConfig, results: Results, digits: int = 0) -> str:
    """The parents beside the paper's, and where each start stands on the new domain (Markdown, computed)."""
    own = summaries.eval_table(results, parents_of(config), "eval_own")
    new = summaries.eval_table(results, parents_of(config), "eval_new")
    before = summaries.eval_table(results, arms_of(config), "eval_before")
    paper, f = record.paper_parents, lambda x: f"{x:.{digits}f}"  # noqa: E731
    return (f"- *Parents (Table IV)*: ours {' and '.join(f(own[p]['mean']) for p in own)} against the paper's "
            f"{' and '.join(str(paper[p][0]) for p in own if p in paper)}, with the {config.trainer} trainer and "
            f"SB3's default PPO.\n"
            f"- *Before retraining*: the OT-fused start scores {f(before['fused']['mean'])} on average on the new domain, "
            f"naive averaging {f(before['naive averaging']['mean'])} and a fresh network {f(before['new']['mean'])}; the "
            f"parents' own starts there are {' and '.join(f(new[p]['mean']) for p in new)}. Whether a better start made "
            "a better end is claims (2) and (3) above.")


__all__ = ["SectionNotebook", "evidence", "starts_reading"]
