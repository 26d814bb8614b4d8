"""The paper's five sections (the MNIST proof of concept and the four RL sections), one record each:
what a section is, in one place.

A ``Section`` holds the section's one name (its task, results folder and command-line argument),
its title in the paper's tables, its notebook, its config under either protocol, its finished
results, the paper's numbers for it, its threshold (the config's), its claims (``score``: the one
way a section's claims are scored) and the module of its own cells. Notebooks, the cross-task
notebook and the pre-registration read a section from here and nowhere else, so there is one
spelling and one threshold, and no code asks for a section by name to treat it specially. MNIST
is a section like the others; only its config (``MnistConfig``, not an RL ``TaskConfig``) and its
results (a list of seed results) have their own shape, which its record's functions know.
``RL_SECTIONS`` are the four whose agents are SB3 policies.

    walker = SECTIONS["walker2d"]
    walker.title, walker.threshold       # "Walker2d", 1000.0
    walker.config("smoke", "published")  # the paper's own protocol at smoke scale
    walker.paper_arms["fused"]           # Table V: (1520.59, 232.58)
"""
from __future__ import annotations

from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from types import ModuleType
from typing import Any

from renaissance.analysis.claim import Claim
from renaissance.paper import claims, configs, fetchreach, halfcheetah, mnist, numbers, published, reacher
from renaissance.rl.results import Results
from renaissance.rl.taskconfig import TaskConfig
from renaissance.sweeps import jobs, sweep


@dataclass(frozen=True)
class Section:
    """One section of the paper."""

    key: str
    """its one name: the task's ``name``, its results folder, the command line's argument ("walker2d")"""
    title: str
    """its column title in the paper's Tables I, IV and V ("Walker2d"), where its numbers are read"""
    notebook: str
    """its notebook, ``notebooks/<notebook>.py``"""
    claims: Callable[[Any, Any], list[Claim]]
    """the paper's claims of the section on ``(results, config)``, scored by the verdict rule (``renaissance.paper.claims``)"""
    make_config: Callable[[str, str, Collection[str] | None], Any]
    """``(scale, protocol, only)`` -> the section's config (``configs.section_config``; MNIST's ``mnist.config_at``)"""
    read_results: Callable[[Any, str], Any]
    """``(config, scale)`` -> the finished results on disk, nothing trained (``jobs.load_results``; ``mnist.read_results``)"""
    train: Callable[..., Any]
    """``(config, scale, **options)`` -> the results, trained where missing (``sweep.run_sweep``; ``mnist.train_or_read``)"""
    differences: Callable[[], Sequence[str]]
    """the ways the paper's own protocol differs from ours (``configs.published_differences``; ``mnist.MNIST_PUBLISHED``)"""
    model_claims: Callable[[TaskConfig, str, Results], list[Claim]] | None = None
    """claims read from the trained models rather than the results (HalfCheetah's kinematics), or None"""
    cells: ModuleType | None = None
    """the module of the section's own notebook cells (``renaissance.paper.reacher``, ...), or None"""

    def config(self, scale: str = "full", protocol: str = "ours", only: Collection[str] | None = None) -> Any:
        """The section's config at ``scale`` under ``protocol`` ("ours" or "published"; ``only``: just
        those of the paper's differences, RL sections only)."""
        return self.make_config(scale, protocol, only)

    def train_or_read(self, config: Any, scale: str = "full", **options: Any) -> Any:
        """The results of ``config``'s seeds: what is missing is trained first (resumable), the rest read;
        ``options`` go to the RL sweep (``max_workers``, ``log``, ``max_population``; MNIST takes none)."""
        return self.train(config, scale, **options)

    def results(self, config: Any, scale: str = "full") -> Any:
        """The finished results of ``config``'s seeds, read from the cache; nothing is trained
        (RL: ``{seed: {job: result}}``; MNIST: a list of seed results)."""
        return self.read_results(config, scale)

    @property
    def rl(self) -> bool:
        """Whether the section's agents are SB3 policies (every section but MNIST)."""
        return self.key in configs.CONFIGS

    @property
    def threshold(self) -> float | None:
        """The return the section's claims are held to: its config's ``threshold`` (one place; None for MNIST)."""
        return getattr(self.config(), "threshold", None)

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

    def score(self, results: Any, config: Any, scale: str | None = None) -> list[Claim]:
        """The section's claims on ``results`` of ``config`` (either protocol), with ``config``'s
        threshold and practical margin; with ``scale``, the claims read from its models too
        (``model_claims``). The one way any section's claims are scored."""
        scored = self.claims(results, config)
        if scale is not None and self.model_claims is not None and results:
            scored += self.model_claims(config, scale, results)
        return scored


def _halfcheetah_kinematics(config: TaskConfig, scale: str, results: Results) -> list[Claim]:
    return claims.halfcheetah_kinematics(halfcheetah.motion(config, scale, results))


def _rl_config(key: str) -> Callable[[str, str, Collection[str] | None], TaskConfig]:
    return lambda scale, protocol, only: configs.section_config(key, scale, protocol=protocol, only=only)


def _rl(key: str, title: str, notebook: str, scored: Callable[[Results, TaskConfig], list[Claim]], **more: Any) -> Section:
    return Section(key, title, notebook, scored, _rl_config(key), jobs.load_results, sweep.run_sweep,
                   lambda: configs.published_differences(key), **more)


def _mnist_train(config: Any, scale: str, **options: Any) -> list[dict[str, Any]]:
    return mnist.train_or_read(config, scale)  # one process, seed after seed: no sweep options


#: Every section of the paper, in the paper's order (the pre-registration's too).
SECTIONS: dict[str, Section] = {s.key: s for s in (
    Section("mnist", "MNIST", "01_mnist", claims.mnist, mnist.config_at, mnist.read_results, _mnist_train,
            lambda: sorted(mnist.MNIST_PUBLISHED)),
    _rl("reacher", "Reacher", "02_reacher", claims.reacher, cells=reacher),
    _rl("walker2d", "Walker2d", "03_walker2d", claims.walker2d),
    _rl("halfcheetah", "HalfCheetah", "04_halfcheetah", claims.halfcheetah, model_claims=_halfcheetah_kinematics, cells=halfcheetah),
    _rl("fetchreach", "FetchReach", "05_fetchreach", claims.fetchreach, cells=fetchreach),
)}
#: The four RL sections (SB3 agents), drawn from ``SECTIONS``.
RL_SECTIONS: tuple[Section, ...] = tuple(s for s in SECTIONS.values() if s.rl)
assert {s.title: s.key for s in RL_SECTIONS} == configs.SECTION_TITLES


def section(key: str) -> Section:
    """The section named ``key`` ("walker2d"), with an error that lists the names."""
    if key not in SECTIONS:
        raise ValueError(f"unknown section {key!r}: the paper's sections are {sorted(SECTIONS)}")
    return SECTIONS[key]


def by_title(title: str) -> Section:
    """The section whose title in the paper's tables (and the plan's files) is ``title`` ("Walker2d")."""
    found = [s for s in SECTIONS.values() if s.title == title]
    if not found:
        raise ValueError(f"unknown section {title!r}: the paper's sections are {[s.title for s in SECTIONS.values()]}")
    return found[0]


__all__ = ["RL_SECTIONS", "SECTIONS", "Section", "by_title", "section"]

