"""The one-screen answer: one row per primary claim per section, under both protocols.

``one_screen`` puts, for each section's primary claims (``claim.PRIMARY``), the paper's words and
where they stand, our verdict under each protocol, the effect that binds the verdict with its
interval, whether the paper's margin is ruled out, the planned confirmatory seeds, and a "why"
(``why``) generated from the decisions: not testable, the protocol (which fields), the paper,
our reconstruction, or underpowered. ``reading`` turns the same rows into sentences, so that no
count in 06's reading is typed by hand.

Length: 06's one-screen answer and the confirmatory cells every section notebook shows, which read
the same rows.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from IPython.display import Markdown

from renaissance.analysis import behaviour, claim_tables, labels
from renaissance.analysis.claim import PRIMARY, Claim
from renaissance.analysis.report import FullTable
from renaissance.analysis.verdicts import CONTRADICTED, EQUIVALENT, INCONCLUSIVE, REPRODUCED
from renaissance.paper import amendment, claims, numbers, preregistration, sections
from renaissance.rl.taskconfig import FUSED, arms_of
from renaissance.sweeps.folder import SweepFolder

RECONSTRUCTED = {"HalfCheetah": "our reconstruction: the paper gives no coefficients, the ones here are ours"}
"""sections whose variants we had to reconstruct, and how"""


def differing_fields(section: str) -> list[str]:
    """The ways the paper's protocol differs from ours in ``section`` (``docs/published-protocol.md``)."""
    return list(sections.by_title(section).differences())


def margins(c: Claim) -> str:
    """Which of the paper's margins these seeds rule out, at the claim's level."""
    found = c.paper_margins()
    out = [f"{x.b} ({x.margin:+g})" for x, _, ruled in found if ruled]
    kept = [f"{x.b} ({x.margin:+g})" for x, _, ruled in found if not ruled]
    if not found:
        return "— (the paper prints none here)"
    return "; ".join(([f"ruled out: {', '.join(out)}"] if out else []) + ([f"not ruled out: {', '.join(kept)}"] if kept else []))


def behaviour_configs(title: str, ours: Any, published: Any, scale: str) -> dict[str, Any]:
    """The configs whose behaviour a section shows, by label: the pilot's seeds under each protocol,
    then a protocol's confirmatory seeds once every planned one is finished (their behaviour claims
    stay exploratory: the plan registers none)."""
    out = {"ours": ours, "as published": published}
    plan = preregistration.read()
    for protocol, label, config in (("ours", "ours", ours), ("published", "as published", published)):
        seeds = preregistration.planned_seeds(plan, title, protocol)
        fresh = dataclasses.replace(config, seeds=tuple(seeds))
        if seeds and all(SweepFolder(fresh, scale).done(s) for s in seeds):
            out[f"{label}, the confirmatory seeds {seeds[0]}-{seeds[-1]}"] = fresh
    return out


def behaviour_reading(title: str, configs: Mapping[str, Any], scale: str, verb: str = "walk") -> Markdown:
    """Per config (``behaviour_configs``), the counted reading of what the arms do and what the
    paper's single run means beside it (Markdown): the short form of ``what_the_agents_do``."""
    parts = []
    for label, c in configs.items():
        moves = behaviour.of_jobs(c, scale, arms_of(c))
        if moves:
            parts.append(f"**{label}**\n\n" + "\n\n".join(_counted(title, moves, verb)))
    return Markdown("\n\n".join(parts))


def _counted(title: str, moves: Any, verb: str) -> tuple[str, str]:
    """What the arms do, counted, and what the paper's single fused run means beside it."""
    return (behaviour.reading(moves, verb),
            behaviour.against_a_single_run(moves, numbers.RETRAINED[title][FUSED][0], verb))


def what_the_agents_do(title: str, configs: Mapping[str, Any], scale: str, verb: str = "walk") -> list[Any]:
    """A locomotion section's behaviour, per protocol (``configs``: label to config): the replay
    drift, the gait table, the counted reading, what the paper's single run means here, and the
    behaviour claims. A list of things to ``display``."""
    out: list[Any] = [f"gait rule: {verb}s at {behaviour.WALKS_METRES:g} m or more"]
    for label, c in configs.items():
        moves = behaviour.of_jobs(c, scale, arms_of(c))
        if not moves:
            out.append(f"{label}: no finished seed")
            continue
        drift = pd.DataFrame([behaviour.drift(moves)], index=[f"{label}: replay drift"])
        out += [drift.round(2), behaviour.table(moves).round(2),
                *(Markdown(text) for text in _counted(title, moves, verb)),
                claim_tables.table(claims.locomotion_behaviour(title, moves))]
    return out


def why(section: str, ours: Claim | None, published: Claim | None, plan: Mapping[str, Any] | None) -> str:
    """Why the verdicts are what they are, from the decisions alone."""
    v = {"ours": ours.verdict if ours else None, "published": published.verdict if published else None}
    reasons = []
    for name, c in (("ours", ours), ("as published", published)):
        same = [f"{x.a} and {x.b}" for x in c.comparisons if x.identical] if c is not None else []
        if same:
            reasons.append(f"{', '.join(same)} are identical in every seed ({name})")
    if v["ours"] and v["published"] and v["ours"] != v["published"]:
        reasons.append(f"the protocol: {', '.join(differing_fields(section))} differ together")
    decided = {REPRODUCED: None, CONTRADICTED: "the paper: the reverse order holds",
               labels.REFUTED: "the paper: the claim as stated fails (the label names why)",
               EQUIVALENT: "the paper: no difference that matters"}
    for name, verdict in v.items():
        if verdict in decided and decided[verdict] and (v["ours"] == v["published"] or name == "ours"):
            reasons.append(decided[verdict] + ("" if v["ours"] == v["published"] else f" ({name})"))
            break
    if INCONCLUSIVE in v.values() or "partly" in v.values():
        counts = []
        for name, protocol in (("ours", "ours"), ("as published", "published")):
            entry = (plan or {}).get("sections", {}).get(section, {}).get(protocol)
            c = ours if protocol == "ours" else published
            if entry and c is not None and c.verdict in (INCONCLUSIVE, "partly"):
                tests = [t for t in entry["power"] if t["claim"] == c.primary and "power at the plan's seeds" in t]
                low = min((t["power at the plan's seeds"] for t in tests), default=None)
                counts.append(f"{name}: {len(entry['seeds'])} seeds planned"
                              + ("" if low is None else f", its weakest test at power {low:.2f}"))
        reasons.append("underpowered at 5 seeds" + (f" ({'; '.join(counts)})" if counts else ""))
    if section in RECONSTRUCTED:
        reasons.append(RECONSTRUCTED[section])
    return "; ".join(reasons) if reasons else "—"


def one_screen(scored: Mapping[tuple[str, str], Sequence[Claim]], plan: Mapping[str, Any] | None = None,
               confirmatory: Mapping[tuple[str, str], Sequence[Claim]] | None = None) -> pd.DataFrame:
    """One row per primary claim per section. ``scored[(section, protocol)]``: that sweep's claims
    (protocol "ours" or "published"); ``plan``: the pre-registration (its seeds per section);
    ``confirmatory``: the planned seeds' claims, where some are scored."""
    rows = []
    for section in dict.fromkeys(s for s, _ in scored):
        by = {p: {c.primary: c for c in scored.get((section, p), ()) if c.primary} for p in ("ours", "published")}
        conf = {p: {c.primary: c for c in (confirmatory or {}).get((section, p), ()) if c.primary}
                for p in ("ours", "published")}
        for number in PRIMARY:
            o, p = by["ours"].get(number), by["published"].get(number)
            if o is None and p is None:
                continue
            c = o or p
            planned = {q: len((plan or {}).get("sections", {}).get(section, {}).get(q, {}).get("seeds", ()))
                       for q in ("ours", "published")}
            rows.append({
                "section": section, "claim": f"({number}) {PRIMARY[number]}", "the paper": f"{c.paper} ({c.where})",
                "ours": o.verdict if o else "pending", "as published": p.verdict if p else "pending",
                "effect, ours [90 % t]": claim_tables.binding(o) if o else "—",
                "effect, as published [90 % t]": claim_tables.binding(p) if p else "—",
                "paper's margin, ours": margins(o) if o else "—",
                "paper's margin, as published": margins(p) if p else "—",
                "why": why(section, o, p, plan),
                "confirmatory (seeds)": " / ".join(
                    _confirmed(conf[q][number], planned[q], plan, section, q) if number in conf[q] else
                    f"pending ({planned[q]} planned)" if planned[q] else "—" for q in ("ours", "published")),
            })
    return pd.DataFrame(rows)


def planned_power(plan: Mapping[str, Any] | None, section: str, protocol: str, number: int) -> float | None:
    """The plan's recorded power of claim ``number``'s weakest powered test (None: no powered test)."""
    entry = (plan or {}).get("sections", {}).get(section, {}).get(protocol, {})
    powers = [t["power at the plan's seeds"] for t in entry.get("power", ())
              if t["claim"] == number and "power at the plan's seeds" in t]
    return min(powers) if powers else None


def _confirmed(c: Claim, planned: int, plan: Mapping[str, Any] | None, section: str, protocol: str) -> str:
    """A confirmatory cell: the verdict and its seeds; an undecided one with the power the plan had."""
    low = planned_power(plan, section, protocol, c.primary)
    if c.verdict in (INCONCLUSIVE, "partly") and low is not None and c.seeds == planned:
        return f"{c.verdict} ({c.seeds}; weakest planned power {low:.2f})"
    return f"{c.verdict} ({c.seeds})" if c.seeds == planned else f"{c.verdict} so far ({c.seeds} of {planned})"


def confirmatory_reading(confirmatory: Mapping[tuple[str, str], Sequence[Claim]], plan: Mapping[str, Any]) -> str:
    """What the confirmatory run has decided so far, in sentences (Markdown): over the sweeps whose
    planned seeds are all scored, the primary claims per verdict, and each undecided one with the
    power the plan gave its weakest test, and that test's power at the fresh seeds' spread (same
    seeds and planned effect: whether the plan's spread held). Every count is counted here."""
    names = {"ours": "ours", "published": "as published"}
    done, pending = [], []
    for (section, protocol), scored in confirmatory.items():
        planned = len(plan["sections"][section][protocol]["seeds"])
        primary = [c for c in scored if c.primary]
        (done if primary and all(c.seeds == planned for c in primary) else pending).append((section, protocol, primary))
    claims_done = [(s, p, c) for s, p, cs in done for c in cs]
    if not claims_done:
        return "- No section has all of its planned confirmatory seeds yet."
    tally = {}
    for _, _, c in claims_done:
        tally[c.verdict] = tally.get(c.verdict, 0) + 1
    lines = [f"- {len(done)} of {len(done) + len(pending)} sweeps (a section under one protocol) have all their planned "
             f"seeds: " + ", ".join(f"{s} {names[p]}" for s, p, _ in done) + ".",
             f"- Of their {len(claims_done)} primary claims: " + "; ".join(f"{v} {n}" for v, n in tally.items()) + "."]
    undecided = [(s, p, c) for s, p, c in claims_done if c.verdict in (INCONCLUSIVE, "partly")]
    if undecided:
        beside = {(s, p): preregistration.beside_the_plan(plan["sections"][s][p], cs) for s, p, cs in done}
        parts = []
        for s, p, c in undecided:
            low = planned_power(plan, s, p, c.primary)
            parts.append(f"{s} {names[p]} ({c.primary}) at {c.seeds} seeds"
                         + ("" if low is None else f", weakest planned power {low:.2f}"
                            + _at_fresh_spread(beside[(s, p)], c.primary)))
        lines.append(f"- Undecided at the planned seeds ({len(undecided)}): " + "; ".join(parts) + ".")
    return "\n".join(lines)


def _at_fresh_spread(frame: pd.DataFrame, number: int) -> str:
    """The power of claim ``number``'s weakest planned test recomputed at the fresh seeds' spread
    (``preregistration.beside_the_plan``), as a parenthesis; empty for a share, which has no spread."""
    rows = frame[(frame["claim"] == number) & frame["planned power"].notna()]
    if rows.empty:
        return ""
    fresh = rows.loc[rows["planned power"].idxmin(), "power at the fresh spread"]
    return "" if pd.isna(fresh) else f" ({fresh:.2f} at the fresh seeds' spread)"


def section_answer(section: str, scale: str = "full") -> pd.DataFrame:
    """A section's confirmatory answer in short columns (claim, ours, as published, seeds), the rows of
    ``amendment.answer_table`` for ``section``: the registered label → the amended one where they differ.
    A protocol whose planned seeds are not all scored yet reads "pending (k of n planned seeds)"."""
    plan = preregistration.read()
    confirmed, pending = {}, {}
    for protocol in preregistration.PROTOCOLS.values():
        if protocol not in plan["sections"].get(section, {}):
            continue
        claims_, missing = preregistration.confirmatory(section, protocol, plan, scale)
        planned = len(preregistration.planned_seeds(plan, section, protocol))
        if missing or not claims_:
            pending[protocol] = f"pending ({planned - len(missing)} of {planned} planned seeds)"
        else:
            confirmed[(section, protocol)] = claims_
    frame = amendment.answer_table(confirmed)
    if frame.empty:
        frame = pd.DataFrame({"claim": [f"({n}) {t}" for n, t in PRIMARY.items()], "ours": "—", "as published": "—",
                              "seeds": "—"})
    for protocol, text in pending.items():
        frame[amendment.PROTOCOL_NAMES[protocol]] = text
    return frame.drop(columns=["section"], errors="ignore").reset_index(drop=True)


def confirmatory_cells(section: str, scale: str = "full") -> list[Any]:
    """A section's "The confirmatory run" cells, things to ``display``: the verdicts beside the
    pilot's (``beside_pilot``), then for each protocol whose planned seeds are all scored the plan
    against the fresh seeds (``preregistration.against_plan``) and its reading."""
    out: list[Any] = [FullTable(beside_pilot(section, scale))]
    plan = preregistration.read()
    for protocol, label in (("ours", "ours"), ("published", "as published")):
        confirmed, missing = preregistration.confirmatory(section, protocol, plan, scale)
        if confirmed and not missing:
            one = {(section, protocol): confirmed}
            out += [Markdown(f"**The amended labels, {label}** (Verdicts v3: each from all of its comparisons; "
                             "then each comparison's own outcome at the level that decides it)"),
                    FullTable(amendment.label_table(one).drop(columns=["section", "protocol"])),
                    FullTable(amendment.per_rival(one).drop(columns=["section", "protocol"]))]
        frame = preregistration.against_plan(section, protocol, scale=scale)
        if not frame.empty:
            out += [Markdown(f"**The plan against the fresh seeds, {label}**"), FullTable(frame),
                    Markdown(preregistration.against_plan_reading(frame))]
    return out


def _both(c: Claim) -> str:
    """The registered verdict → the amended label, or the one word where they agree."""
    return c.verdict if c.registered == c.verdict else f"{c.registered} → {c.verdict}"


def beside_pilot(section: str, scale: str = "full") -> pd.DataFrame:
    """A section's primary claims: the pilot's verdict (seeds 0-4) beside the confirmatory run's
    (registered → amended where they differ),
    (the plan's fresh seeds, scored alone), under both protocols; "pending (k of n)" while the
    planned seeds are not all finished, with the verdict the finished ones give so far."""
    plan = preregistration.read()
    rows: dict[int, dict[str, str]] = {}
    for protocol, label in (("ours", "ours"), ("published", "as published")):
        config = preregistration.config_of(section, protocol, scale)
        results = sections.by_title(section).results(config, scale)
        pilot = sections.by_title(section).score(results, config) if len(results) else []
        planned = preregistration.planned_seeds(plan, section, protocol)
        confirmed, missing = preregistration.confirmatory(section, protocol, plan, scale)
        for c in pilot:
            if c.primary:
                rows.setdefault(c.primary, {"claim": f"({c.primary}) {c.claim}"})[f"pilot, {label}"] = f"{_both(c)} ({c.seeds})"
        for c in confirmed:
            if c.primary:
                done = len(planned) - len(missing)
                rows.setdefault(c.primary, {"claim": f"({c.primary}) {c.claim}"})[f"confirmatory, {label}"] = (
                    f"{_both(c)} ({c.seeds})" if not missing else f"pending ({done} of {len(planned)}): {_both(c)} so far")
        for number in rows:
            rows[number].setdefault(f"confirmatory, {label}", f"pending (0 of {len(planned)})" if not confirmed
                                    else "—")
    return pd.DataFrame([rows[k] for k in sorted(rows)])


def reading(frame: pd.DataFrame) -> str:
    """The one-screen table in sentences: per primary claim, how many sections reproduce it, and
    which, under each protocol (Markdown). Every count is counted here."""
    if frame.empty:
        return "No section has a scored seed yet."
    lines = []
    sections = list(dict.fromkeys(frame["section"]))
    for claim_text in dict.fromkeys(frame["claim"]):
        rows = frame[frame["claim"] == claim_text]
        parts = []
        for column, name in (("ours", "ours"), ("as published", "as published")):
            by = {v: list(rows.loc[rows[column] == v, "section"]) for v in dict.fromkeys(rows[column])}
            parts.append(f"under {name}, " + "; ".join(f"{v} in {len(s)} of {len(rows)} ({', '.join(s)})"
                                                       for v, s in by.items()))
        lines.append(f"- **{claim_text}**: " + "; ".join(parts) + ".")
    n = len(frame)
    decided = {q: int(np.sum(~frame[q].isin([INCONCLUSIVE, "pending"]))) for q in ("ours", "as published")}
    lines.append(f"- Of the {n} primary rows over {len(sections)} sections, the pilot decides {decided['ours']} under "
                 f"ours and {decided['as published']} as published (any verdict but inconclusive).")
    return "\n".join(lines)


__all__ = ["RECONSTRUCTED", "beside_pilot", "section_answer", "confirmatory_cells", "confirmatory_reading", "planned_power", "differing_fields", "margins", "what_the_agents_do", "one_screen", "reading", "why"]
