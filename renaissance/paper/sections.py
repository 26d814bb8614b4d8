"""The paper's four RL sections, one record each: what a section is, in one place.

A ``Section`` holds the section's one name (its task, results folder and command-line argument),
its title in the paper's tables, its notebook, its config under either protocol, the paper's
numbers for it, its threshold (the config's), its claims and the module of its own cells. Notebooks, the cross-task notebook
and the pre-registration read a section from here and nowhere else, so there is one spelling and
one threshold, and no code asks for a section by name to treat it specially.

    walker = SECTIONS["walker2d"]
    walker.title, walker.threshold       # "Walker2d", 1000.0
    walker.config("smoke", "published")  # the paper's own protocol at smoke scale
    walker.paper_arms["fused"]           # Table V: (1520.59, 232.58)
"""
from __future__ import annotations

from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass
from types import ModuleType

from renaissance.analysis.claim import Claim
from renaissance.analysis.summaries import Results
from renaissance.paper import claims, configs, fetchreach, halfcheetah, numbers, published, reacher
from renaissance.rl.taskconfig import TaskConfig


@dataclass(frozen=True)
class Section:
    """One RL section of the paper."""

    key: str
    """its one name: the task's ``name``, its results folder, the command line's argument ("walker2d")"""
    title: str
    """its column title in the paper's Tables I, IV and V ("Walker2d"), where its numbers are read"""
    notebook: str
    """its notebook, ``notebooks/<notebook>.py``"""
    claims: Callable[[Results, TaskConfig], list[Claim]]
    """the paper's claims of the section, scored by the verdict rule (``renaissance.paper.claims``)"""
    model_claims: Callable[[TaskConfig, str, Results], list[Claim]] | None = None
    """claims read from the trained models rather than the results (HalfCheetah's kinematics), or None"""
    cells: ModuleType | None = None
    """the module of the section's own notebook cells (``renaissance.paper.reacher``, ...), or None"""

    def config(self, scale: str = "full", protocol: str = "ours", only: Collection[str] | None = None) -> TaskConfig:
        """The section's config at ``scale`` under ``protocol`` ("ours" or "published", ``configs.task_config``)."""
        return configs.task_config(self.key, scale, protocol=protocol, only=only)

    @property
    def threshold(self) -> float | None:
        """The return the section's claims are held to: its config's ``threshold`` (one place)."""
        return configs.CONFIGS[self.key]().threshold

    @property
    def architecture(self) -> tuple[int, ...]:
        """Table I's layer widths (input, hidden..., output)."""
        return numbers.ARCHITECTURE[self.title]

    @property
    def paper_parents(self) -> dict[str, tuple[float, float]]:
        """Table IV's "(mean, std)" by our parents' job names."""
        return published.parents_rows(self.title)

    @property
    def paper_arms(self) -> dict[str, tuple[float, float]]:
        """Table V's "(mean, std)" by our arms' job names."""
        return published.arms_rows(self.title)

    @property
    def speed_claim(self) -> Mapping[str, int] | None:
        """The text's speed claim (the fused agent's steps to the threshold, the next best's), or None."""
        return numbers.SPEED_CLAIMS.get(self.title)

    def score(self, results: Results, config: TaskConfig, scale: str | None = None) -> list[Claim]:
        """The section's claims on ``results`` of ``config`` (either protocol); with ``scale``, the
        claims read from its models too (``model_claims``)."""
        scored = self.claims(results, config)
        if scale is not None and self.model_claims is not None and results:
            scored += self.model_claims(config, scale, results)
        return scored


def _halfcheetah_kinematics(config: TaskConfig, scale: str, results: Results) -> list[Claim]:
    return claims.halfcheetah_kinematics(halfcheetah.motion(config, scale, results))


SECTIONS: dict[str, Section] = {s.key: s for s in (
    Section("reacher", "Reacher", "02_reacher", claims.reacher, cells=reacher),
    Section("walker2d", "Walker2d", "03_walker2d", claims.walker2d),
    Section("halfcheetah", "HalfCheetah", "04_halfcheetah", claims.halfcheetah, _halfcheetah_kinematics, halfcheetah),
    Section("fetchreach", "FetchReach", "05_fetchreach", claims.fetchreach, cells=fetchreach),
)}
assert {s.title: s.key for s in SECTIONS.values()} == configs.SECTION_TITLES


def section(key: str) -> Section:
    """The section named ``key`` ("walker2d"), with an error that lists the names."""
    if key not in SECTIONS:
        raise ValueError(f"unknown section {key!r}: the paper's RL sections are {sorted(SECTIONS)}")
    return SECTIONS[key]


def by_title(title: str) -> Section:
    """The section whose title in the paper's tables is ``title`` ("Walker2d")."""
    return section(configs.SECTION_TITLES.get(title, title))


__all__ = ["SECTIONS", "Section", "by_title", "section"]

