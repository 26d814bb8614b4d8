"""The pre-registration: the confirmatory plan, derived from the pilot, and the analysis that reads it.

``derive`` turns the pilot's claims (seeds 0-4) into a plan: per section and protocol, the primary
claims, their tests, margins and level, and a seed count from design-stage power
(``claim_tables.power_table``: the between-seed spread of the pilot's paired differences, never its
observed effects). ``write`` commits it as ``data/preregistration/plan.json``; once confirmatory
results exist it changes only by a dated amendment file beside it (``amendments``).

``planned_results`` is the confirmatory analysis' one door to the results: exactly the seeds the
plan names, no more (a pilot seed or a seed beyond the plan never enters) and no fewer (a planned
seed not finished yet is named in the error, or left out only when asked, and then said).

The seed count, per section and protocol: for each primary claim's tests (a not-testable one
needs none), the seeds for ``power.POWER`` at the paper's margin where the paper prints one, else
at the declared practical margin, else (a share) at ``power.SHARE_ALTERNATIVE``, at the level
Holm's first step gives the family; the plan takes the largest need that ``power.MAX_SEEDS``
seeds can meet, at least ``MIN_SEEDS``. A test that needs more than the cap does not drive the
count (more seeds would not make it decide): it runs underpowered, and the plan records every
test's power at the planned count.

Length: one registered procedure (derive the plan, write it once, read it back with its amendments,
score the fresh seeds against it); its parts change only together.
"""
from __future__ import annotations

import dataclasses
import datetime
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from renaissance.analysis import claim_tables, power, stat_tests, verdicts
from renaissance.analysis.claim import Claim
from renaissance.paper import sections
from renaissance.paper.configs import PRACTICAL_SHARE
from renaissance.sweeps import cache

PLAN = cache.REPO_ROOT / "data" / "preregistration" / "plan.json"
"""the committed plan"""
FIRST_FRESH_SEED = 5
"""seeds 0-4 are the pilot; the confirmatory seeds start here"""
MIN_SEEDS = 5
"""no plan runs fewer confirmatory seeds than the pilot had"""
POOLING = ("fresh only: the confirmatory analysis scores the fresh seeds alone. Seeds 0-4 are the pilot: "
           "their spread set the seed counts and their effects were read before this plan was written, so "
           "they do not enter a confirmatory test")
PROTOCOLS = {"ours": "ours", "as published": "published"}


def config_of(section: str, protocol: str, scale: str = "full") -> Any:
    """The config the section titled ``section`` (the plan's key: "Walker2d") runs under ``protocol``."""
    if protocol not in PROTOCOLS.values():
        raise ValueError(f"unknown protocol {protocol!r}: expected one of {list(PROTOCOLS.values())}")
    return sections.by_title(section).config(scale, protocol)


def _key(section: str, config: Any) -> str:
    return config.key()


def _need(row: Mapping[str, Any]) -> tuple[str, int | None] | None:
    """The seeds one test of ``claim_tables.power_table`` asks for, and at what effect; None: not testable."""
    for column, what in (("seeds at the paper's margin", "the paper's margin"),
                         ("seeds at the practical margin", "the practical margin"),
                         ("seeds at the share alternative", f"a share of {power.SHARE_ALTERNATIVE:g}")):
        value = row.get(column)
        if isinstance(value, str):
            if value == "not testable":
                return None
            return what, None if value.startswith("more than") else int(value)
    return None


def _power_at(n: int, test: Mapping[str, Any], alpha: float) -> float:
    """The power one test has at ``n`` seeds, at the effect it was planned for."""
    if test["at"].startswith("a share"):
        return power.share_power(n, power.SHARE_ALTERNATIVE, alpha)
    effect = test["paper's margin"] if test["at"] == "the paper's margin" else test["practical margin"]
    return power.paired_t_power(n, test["sd"], effect, alpha)


def derive(pilots: Mapping[tuple[str, str], Sequence[Claim]], registered: str | None = None,
           configs: Mapping[tuple[str, str], Any] | None = None, rule: str = "amended",
           max_seeds: int = power.MAX_SEEDS, first_seed: int = FIRST_FRESH_SEED) -> dict[str, Any]:
    """The plan from the pilot's claims, ``{(section, protocol): claims}`` (module docstring);
    ``configs[(section, protocol)]``: the config each ran, whose cache key and margin the plan records.

    ``rule``: "amended" (every plan after 2026-12-22, Verdicts v3): the seeds come from the upper
    80 % bound of the pilot's SD over the family's distinct hypotheses (``claim_tables.power_table``), and
    a primary claim any of whose tests has planned power below ``power.EXPLORATORY_BELOW`` is
    declared exploratory in the plan (``"role"``), before any data. "registered": the rule of the
    2026-12-18 plan (the pilot's point SD), kept to reproduce it. ``max_seeds``: the cap;
    ``first_seed``: the first fresh seed."""
    plan: dict[str, Any] = {
        "registered": registered or datetime.date.today().isoformat(),
        "alpha": stat_tests.ALPHA, "power": power.POWER, "max_seeds": max_seeds, "min_seeds": MIN_SEEDS,
        "share_alternative": power.SHARE_ALTERNATIVE, "practical_share": PRACTICAL_SHARE,
        "rule": "renaissance.verdicts: one-sided paired t-tests at alpha; intersection-union for every-rival claims; "
                "Holm on the reverse side, over equivalence (TOST) and margin tests, and over each section's primary "
                "family (kind by kind); exact binomial tests on shares",
        "pooling": POOLING, "first_fresh_seed": first_seed, "planning rule": rule, "sections": {},
    }
    if rule == "amended":
        plan["sd bound"] = f"one-sided upper {power.SD_CONFIDENCE:.0%} chi-square bound of the pilot's SD"
        plan["exploratory below"] = power.EXPLORATORY_BELOW
    for (section, protocol), scored in pilots.items():
        primary = sorted((c for c in scored if c.primary), key=lambda c: c.primary)
        table = claim_tables.power_table(primary, capped=max_seeds, rule=rule)
        family = len(primary)
        alpha = stat_tests.ALPHA / max(1, family)
        needs, tests = [], []
        for row in table.to_dict("records"):
            need = _need(row)
            tests.append({"claim": int(row["claim"]), "test": row["test"],
                          "sd": None if row["sd"] != row["sd"] else round(float(row["sd"]), 4),
                          "paper's margin": row["paper's margin"] if row["paper's margin"] == row["paper's margin"] else None,
                          "practical margin": row["practical margin"] if row["practical margin"] == row["practical margin"]
                          else None, "seeds needed": None if need is None else need[1],
                          "at": "not testable" if need is None else need[0]})
            if need is not None:
                needs.append(need[1])
        reachable = [x for x in needs if x is not None]
        n = min(max_seeds, max([MIN_SEEDS, *reachable]))
        for t in tests:
            if t["at"] != "not testable":
                t["power at the plan's seeds"] = round(_power_at(n, t, alpha), 3)
        beyond = len(needs) - len(reachable)
        entry = plan["sections"].setdefault(section, {})
        config = (configs or {}).get((section, protocol))
        entry[protocol] = {
            "config key": None if config is None else _key(section, config),
            "equivalence margin": None if config is None else config.equivalence_margin,
            "seeds": list(range(first_seed, first_seed + n)), "pilot seeds": scored[0].seeds if scored else 0,
            "family": family, "first-step level": alpha,
            "primary": [{"number": c.primary, "claim": c.claim, "paper": c.paper, "where": c.where,
                         "tests": [t["test"] for t in tests if t["claim"] == c.primary],
                         **({"role": _role(tests, c.primary)} if rule == "amended" else {})} for c in primary],
            "power": tests,
            "why this count": (f"the largest need of a primary test that {max_seeds} seeds can power "
                               f"({max(reachable) if reachable else 0}), at least {MIN_SEEDS}; {beyond} test(s) need more "
                               f"than {max_seeds} and run underpowered (their power at this count is recorded)"),
        }
    return plan


def _role(tests: Sequence[Mapping[str, Any]], number: int) -> str:
    """"primary", or "exploratory" when a test of claim ``number`` has planned power below ``power.EXPLORATORY_BELOW``."""
    powers = [t["power at the plan's seeds"] for t in tests if t["claim"] == number and "power at the plan's seeds" in t]
    return "exploratory" if any(p < power.EXPLORATORY_BELOW for p in powers) else "primary"


def write(plan: Mapping[str, Any], path: Path = PLAN, force: bool = False) -> Path:
    """Commit ``plan`` to ``path``; refuses to replace an existing plan unless ``force`` (the plan
    is fixed once results exist: change it by an amendment)."""
    path = Path(path)
    if path.exists() and not force:
        raise FileExistsError(f"{cache.shown_path(path)} exists: a registered plan changes only by a dated amendment")
    cache.atomic_write_bytes(path, (json.dumps(plan, indent=1, default=_json) + "\n").encode())
    return path


def _json(x: Any) -> Any:
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"{type(x).__name__} is not JSON")


def read(path: Path = PLAN) -> dict[str, Any]:
    """The committed plan as amended: its amendments listed under ``"amendments"``, and those
    that move a config key (``"config keys"``: ``{section: {protocol: {"from", "to"}}}``) applied."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no pre-registration at {cache.shown_path(path)}")
    plan = json.loads(path.read_text())
    plan["amendments"] = [json.loads(p.read_text()) for p in amendments(path)]
    for amendment in plan["amendments"]:  # bookkeeping amendments: the folders' keys moved, nothing else
        for section, entries in amendment.get("config keys", {}).items():
            for protocol, move in entries.items():
                entry = plan["sections"][section][protocol]
                if entry["config key"] != move["from"]:
                    raise ValueError(f"amendment of {amendment['date']}: {section} {protocol}'s key is "
                                     f"{entry['config key']}, not {move['from']}")
                entry["config key"] = move["to"]
    return plan


def amendments(path: Path = PLAN) -> list[Path]:
    """The dated amendment files beside the plan (``amendment-YYYY-MM-DD*.json``), oldest first."""
    return sorted(Path(path).parent.glob("amendment-*.json"))


def planned_seeds(plan: Mapping[str, Any], section: str, protocol: str) -> list[int]:
    """The confirmatory seeds the plan names for ``section`` under ``protocol``."""
    try:
        return list(plan["sections"][section][protocol]["seeds"])
    except KeyError:
        raise ValueError(f"the plan names no seeds for {section} under {protocol!r}") from None


def planned_results(results: Any, seeds: Sequence[int], allow_missing: bool = False) -> tuple[Any, list[int]]:
    """Exactly the results of ``seeds``: ``(results, missing)``. ``results``: ``{seed: jobs}`` (RL)
    or a list of seed results carrying ``"seed"`` (MNIST). A planned seed not finished raises,
    unless ``allow_missing`` (then it is returned in ``missing``)."""
    by_seed = dict(results) if isinstance(results, Mapping) else {r.seed: r for r in results}
    missing = [s for s in seeds if s not in by_seed]
    if missing and not allow_missing:
        raise ValueError(f"the confirmatory analysis needs seeds {missing}, which are not finished")
    kept = [s for s in seeds if s in by_seed]
    return ({s: by_seed[s] for s in kept} if isinstance(results, Mapping) else [by_seed[s] for s in kept]), missing


def confirmatory(section: str, protocol: str, plan: Mapping[str, Any] | None = None, scale: str = "full",
                 allow_missing: bool = True) -> tuple[list[Claim], list[int]]:
    """The section's claims on the plan's confirmatory seeds under ``protocol``, and the planned seeds
    still missing. Scores exactly the planned seeds (``planned_results``)."""
    plan = plan if plan is not None else read()
    seeds = planned_seeds(plan, section, protocol)
    config = dataclasses.replace(config_of(section, protocol, scale), seeds=tuple(seeds))
    results, missing = planned_results(sections.by_title(section).results(config, scale), seeds, allow_missing)
    return (sections.by_title(section).score(results, config) if len(results) >= 2 else []), missing


def pilot(scale: str = "full") -> dict[tuple[str, str], list[Claim]]:
    """Every section's claims on its finished pilot seeds, under both protocols: ``{(section, protocol): claims}``."""
    out = {}
    for section in sections.SECTIONS.values():
        for protocol in PROTOCOLS.values():
            config = section.config(scale, protocol)
            results = section.results(config, scale)
            out[(section.title, protocol)] = section.score(results, config) if len(results) else []
    return out


def confirmatory_all(plan: Mapping[str, Any] | None = None, scale: str = "full") -> dict[tuple[str, str], list[Claim]]:
    """Every section's claims on the plan's confirmatory seeds finished so far (empty until two are)."""
    plan = plan if plan is not None else read()
    titles = [s.title for s in sections.SECTIONS.values()]
    return {(s, p): confirmatory(s, p, plan, scale)[0] for s in titles for p in PROTOCOLS.values()
            if p in plan["sections"].get(s, {})}


def _tests(c: Claim) -> list[Any]:
    return [t for p in c.parts for t in p.tests]


def against_plan(section: str, protocol: str, plan: Mapping[str, Any] | None = None,
                 scale: str = "full") -> pd.DataFrame:
    """What the plan expected of each primary test beside what its fresh seeds gave, once every
    planned seed is finished (empty before): per test the claim's verdict, the fresh effect with its
    interval (a share: its count), the effect the plan powered it for, the pilot's spread the plan
    assumed and the fresh seeds' spread, the power the plan recorded, and that power recomputed at
    the fresh spread (same seeds, same planned effect: never the observed effect, so it says
    whether the plan's spread was right, not whether more seeds would flip the verdict), and the
    test's one-sided p for the claimed order beside the level the claim is decided at (Holm over
    the section's primary family)."""
    plan = plan if plan is not None else read()
    confirmed, missing = confirmatory(section, protocol, plan, scale)
    if missing or not confirmed:
        return pd.DataFrame()
    return beside_the_plan(plan["sections"][section][protocol], confirmed)


def beside_the_plan(entry: Mapping[str, Any], confirmed: Sequence[Claim]) -> pd.DataFrame:
    """``against_plan``'s table from a plan ``entry`` (one section and protocol) and the claims
    scored on its seeds. A claim whose tests do not match the plan's one for one raises."""
    by_number = {c.primary: c for c in confirmed if c.primary}
    rows = []
    for number in sorted(by_number):
        c = by_number[number]
        planned = [t for t in entry["power"] if t["claim"] == number]
        tests = _tests(c)
        if len(planned) != len(tests):
            raise ValueError(f"{c.section}: claim {number} has {len(tests)} tests, the plan {len(planned)}")
        labels = c.labels or ("",) * len(c.parts)
        placed = [(p.digits, lb) for p, lb in zip(c.parts, labels) for _ in p.tests]  # each test's part, in order
        for plan_test, t, (digits, label) in zip(planned, tests, placed):
            name = f"share: {label}" if isinstance(t, verdicts.ShareTest) and label else plan_test["test"]
            row = {"claim": number, "verdict": c.verdict, "seeds": c.seeds, "planned test": name,
                   "planned at": plan_test["at"] + ("" if plan_test["at"] not in ("the paper's margin", "the practical margin")
                                                    else f" {_planned_effect(plan_test):+g}"),
                   "planned power": plan_test.get("power at the plan's seeds", np.nan),
                   # the interval is at ALPHA; Holm over the primary family may decide the test at a lower level
                   "p, claimed order": np.nan if t.identical else float(t.p_claimed),
                   "level, claimed order": float(c.levels.claimed)}
            if isinstance(t, verdicts.ShareTest):
                row |= {"fresh": f"{label + ': ' if label else ''}{t.k} of {t.n} seeds", "sd, pilot": np.nan,
                        "sd, fresh": np.nan, "power at the fresh spread": np.nan}
            elif t.identical:
                row |= {"fresh": f"{t.a} - {t.b}: 0 in every seed (identical)", "sd, pilot": plan_test["sd"],
                        "sd, fresh": 0.0, "power at the fresh spread": np.nan}
            else:
                lo, hi = t.interval
                sd = float(np.std(t.differences, ddof=1))
                row |= {"fresh": f"{t.a} - {t.b}: {t.mean:+.{digits}f} [{lo:+.{digits}f}, {hi:+.{digits}f}]",
                        "sd, pilot": plan_test["sd"], "sd, fresh": round(sd, 4),
                        "power at the fresh spread": np.nan if plan_test["at"] == "not testable" else round(
                            _power_at(len(t.differences), {**plan_test, "sd": sd}, entry["first-step level"]), 3)}
            rows.append(row)
    return pd.DataFrame(rows)


def _planned_effect(test: Mapping[str, Any]) -> float:
    return test["paper's margin"] if test["at"] == "the paper's margin" else test["practical margin"]


def against_plan_reading(frame: pd.DataFrame) -> str:
    """An ``against_plan`` table in sentences (Markdown), per primary claim: its verdict, and per
    test the fresh effect, the power the plan recorded for it, the spread it assumed and the one the
    fresh seeds show; and where a test's p passes ``ALPHA`` (its interval clears 0) but not the
    family's Holm level it is decided at, both. Every number is read from the table; empty for an
    empty table."""
    if frame.empty:
        return ""
    lines = []
    decided = frame.drop_duplicates("claim")
    undecided = decided[decided["verdict"].isin([verdicts.INCONCLUSIVE, "partly"])]
    tally = ", ".join(f"{v} {n}" for v, n in decided["verdict"].value_counts(sort=False).items())
    lines.append(f"- All {int(decided['seeds'].iloc[0])} planned seeds are scored. Of the {len(decided)} primary "
                 f"claims ({tally}), {len(undecided)} stay undecided (inconclusive or partly).")
    for number, rows in frame.groupby("claim", sort=True):
        verdict = rows["verdict"].iloc[0]
        bits = []
        for r in rows.to_dict("records"):
            if r["planned at"] == "not testable":
                bits.append(f"{r['fresh']} (planned as not testable)")
                continue
            text = f"{r['fresh']}, planned at power {r['planned power']:.2f} for {r['planned at']}"
            if r["power at the fresh spread"] == r["power at the fresh spread"]:  # a comparison: the spread it assumed
                text += (f" with the pilot's spread {r['sd, pilot']:.3g}; the fresh seeds spread {r['sd, fresh']:.3g}"
                         f" (power {r['power at the fresh spread']:.2f} at that spread)")
            p, level = r["p, claimed order"], r["level, claimed order"]
            if level <= p < stat_tests.ALPHA:
                text += (f"; its one-sided p, {p:.3f}, is below {stat_tests.ALPHA:g} but not below the family's"
                         f" Holm level for it, {level:.3g}")
            bits.append(text)
        lines.append(f"- ({number}) **{verdict}**: " + "; ".join(bits) + ".")
    if len(undecided):
        lines.append("- An undecided claim stays undecided: seeds added after its effect has been read would "
                     "make its level meaningless, so the plan gets no amendment for it.")
    return "\n".join(lines)


def seeds_table(plan: Mapping[str, Any]) -> pd.DataFrame:
    """The plan's confirmatory seeds per section and protocol, and why that many."""
    return pd.DataFrame([{"section": s, "protocol": p, "seeds": f"{e['seeds'][0]}-{e['seeds'][-1]} ({len(e['seeds'])})",
                          "why this count": e["why this count"]}
                         for s, entries in plan["sections"].items() for p, e in entries.items()])


__all__ = ["against_plan", "against_plan_reading", "beside_the_plan", "confirmatory_all", "pilot", "seeds_table", "FIRST_FRESH_SEED", "MIN_SEEDS", "PLAN", "POOLING", "PROTOCOLS", "amendments", "config_of",
           "confirmatory", "derive", "planned_results", "planned_seeds", "read", "write"]
