"""How claims are shown: a claims table that prints whole, its legend, the verdicts counted, the
design-stage power of each test, two protocols side by side, and readings in sentences (every
count computed here). The claims themselves are ``renaissance.analysis.claim``."""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from renaissance.analysis import labels as amended
from renaissance.analysis import power, stat_tests, verdicts
from renaissance.analysis.claim import VERDICTS, Claim
from renaissance.analysis.report import FullTable
from renaissance.analysis.verdicts import Comparison, ShareTest


def rows(claims: Sequence[Claim]) -> list[dict[str, Any]]:
    return [c.row() for c in claims]


def legend(paper: bool = True) -> str:
    """The verdicts' one-line legend, as Markdown (shown above every claims table); ``paper=False``
    for a task with no paper, whose claims have no paper's margin to rule out."""
    text = dict(amended.LEGEND)
    if not paper:
        text[amended.REFUTED] = text[amended.REFUTED].replace(", or the paper's own margin ruled out", "").replace(
            ", a rival tied", " or a rival tied")
    return "\n".join(f"- **{v}**: {text[v]}" for v in VERDICTS)


def reading(claims: Sequence[Claim]) -> str:
    """The claims in sentences, generated from their decisions (Markdown): per claim its status, its
    amended label (``Claim.label``, with the registered verdict where it differs), and per test its
    own outcome, the effect with its 90 % interval and its interval at the level that decides, and
    the seeds where the claimed order holds, so that no count in a reading is typed by hand."""
    out = []
    for c in sorted(claims, key=lambda c: (c.primary is None, c.primary or 0)):
        bits = []
        digits = c.parts[0].digits if c.parts else 2
        for o in c.label.outcomes:
            head = f"{o.part}: " if o.part else ""
            t = o.test
            if isinstance(t, verdicts.ShareTest):
                bits.append(f"{head}it holds in {t.k} of {t.n} seeds ({o.word})")
            elif o.identical:
                bits.append(f"{head}{t.a} and {t.b} are identical in all {len(t.differences)} seeds")
            else:
                lo, hi = t.interval
                dlo, dhi = o.decision_interval
                k = sum(x > 0 for x in t.differences)
                flags = "".join(f", {f}" for f in o.flags)
                bits.append(f"{head}{t.a} - {t.b} {t.mean:+.{digits}f} (90 %: [{lo:+.{digits}f}, {hi:+.{digits}f}]; "
                            f"at its level: [{dlo:+.{digits}f}, {dhi:+.{digits}f}]), {o.word}, the claimed order in "
                            f"{k} of {len(t.differences)} seeds{flags}")
        registered = f" (registered: {c.registered})" if c.registered != c.verdict else ""
        repeats = f" Counted under another claim: {', '.join(c.repeats)}." if c.repeats else ""
        out.append(f"- *{c.status}*: {c.claim}: **{c.label.text}**{registered}. " + " | ".join(bits) + "." + repeats)
    return "\n".join(out)


def table(claims: Sequence[Claim], section: bool = False) -> FullTable:
    """The claims as a table whose text is never cut (HTML and plain text alike), primary claims first,
    with the verdicts' legend above it."""
    ordered = sorted(claims, key=lambda c: (c.primary is None, c.primary or 0))
    frame = pd.DataFrame(rows(ordered))
    if frame.empty:
        return FullTable(frame)
    paper = any(getattr(t, "margin", None) is not None for c in claims for p in c.parts for t in p.tests)
    caption = legend(paper)
    if max(c.seeds for c in claims) < 2:
        caption = ("**One seed: nothing can be decided.** Every test below needs at least two seeds' "
                   "differences; run more seeds (the config's seeds field).\n" + caption)
    return FullTable(frame if section else frame.drop(columns="section"), caption=caption)


def counts(claims: Sequence[Claim]) -> pd.DataFrame:
    """Per section (and, for several, all sections), how many claims have each verdict, primary and
    exploratory apart. No claims: an empty table with the same two index levels."""
    if not claims:
        return pd.DataFrame(index=pd.MultiIndex.from_tuples([], names=["section", "status"]), dtype=int)
    frame = pd.DataFrame([{"section": c.section, "status": "primary" if c.primary else "exploratory",
                           "verdict": c.verdict} for c in claims])
    out = frame.groupby(["section", "status", "verdict"], sort=False).size().unstack(fill_value=0)
    out = out.reindex(columns=[v for v in VERDICTS if v in out.columns])
    if len(out) > 2:
        for status in ("primary", "exploratory"):
            rows_ = out.xs(status, level="status", drop_level=False)
            out.loc[("all sections", status), :] = rows_.sum()
    return out.astype(int)


def power_table(claims: Sequence[Claim], capped: int = power.MAX_SEEDS, rule: str = "registered") -> pd.DataFrame:
    """Design-stage power of every primary claim: per test, the between-seed standard deviation of
    its paired differences, and the seeds for ``power.POWER`` to detect (a) the paper's margin and
    (b) the declared practical margin, at the level a family of the section's primary claims
    gives its first step (Bonferroni: ``ALPHA / k``) and with each of a claim's r tests at power
    ``1 - (1 - POWER) / r``, so the claim as a whole has ``POWER``. A share's alternative is
    ``power.SHARE_ALTERNATIVE`` ("seeds at the share alternative"). "more than N": beyond the cap.

    ``rule``: "registered", the 2026-12-18 plan's (the pilot's point SD, every claim with all its
    tests); "amended", every later plan's (Verdicts v3): the one-sided upper ``power.SD_CONFIDENCE``
    bound of the pilot's SD (``power.sd_upper``; column "sd, planned" beside "sd"), and the family's
    distinct hypotheses (``Claim.amended_parts``)."""
    if rule not in ("registered", "amended"):
        raise ValueError(f"unknown planning rule {rule!r}: expected 'registered' or 'amended'")
    out = []
    for section in dict.fromkeys(c.section for c in claims):
        family = [c for c in claims if c.section == section and c.primary]
        alpha = stat_tests.ALPHA / max(1, len(family))
        for c in family:
            parts = c.amended_parts if rule == "amended" and c.amended_parts is not None else c.parts
            tests = [t for p in parts for t in p.tests]
            each = 1 - (1 - power.POWER) / max(1, len(tests))
            for t in tests:
                row = {"section": section, "claim": c.primary, "verdict": c.verdict, "seeds": c.seeds}
                if isinstance(t, verdicts.ShareTest):
                    n = power.share_seeds(power.SHARE_ALTERNATIVE, alpha, each, capped)
                    row |= {"test": f"share ({t.k} of {t.n})", "sd": np.nan, "paper's margin": np.nan,
                            "seeds at the paper's margin": np.nan, "practical margin": np.nan,
                            "seeds at the practical margin": np.nan,
                            "seeds at the share alternative": _seeds_text(n, capped)}
                else:
                    sd = float(np.std(t.differences, ddof=1)) if len(t.differences) > 1 else np.nan
                    if rule == "amended":
                        row["sd, point"] = sd
                        sd = power.sd_upper(sd, len(t.differences)) if len(t.differences) > 1 else np.nan
                    row |= {"test": f"{t.a} - {t.b}", "sd": sd, "paper's margin": t.margin,
                            "seeds at the paper's margin": np.nan if t.margin is None else
                            _seeds_text(power.paired_t_seeds(sd, t.margin, alpha, each, capped), capped, t.identical),
                            "practical margin": t.equivalence,
                            "seeds at the practical margin": np.nan if t.equivalence is None else
                            _seeds_text(power.paired_t_seeds(sd, t.equivalence, alpha, each, capped), capped,
                                        t.identical), "seeds at the share alternative": np.nan}
                out.append(row)
    return pd.DataFrame(out)


def _seeds_text(n: int | None, capped: int, identical: bool = False) -> str:
    return "not testable" if identical else f"more than {capped}" if n is None else str(n)


def side_by_side(ours: Sequence[Claim], published: Sequence[Claim]) -> list[dict[str, Any]]:
    """The same claims scored on two sweeps (our protocol, the paper's own: ``renaissance.paper.configs.as_published``):
    per claim, both statistics and verdicts, and whether the verdict changes."""
    by_claim = {c.claim: c for c in published}
    out = []
    for c in ours:
        p = by_claim.get(c.claim)
        out.append({"claim": c.claim, "status": c.status, "paper": c.paper, "ours: verdict": c.verdict, "ours": c.ours,
                    "as published: verdict": "—" if p is None else p.verdict, "as published": "—" if p is None else p.ours,
                    "verdict changes": p is not None and p.verdict != c.verdict})
    return out


def summary(claims: Sequence[Claim]) -> str:
    """One Markdown sentence counting the verdicts of ``claims`` (primary apart) and the seeds they rest on."""
    if not claims:
        return "No claims scored yet (no finished seeds)."
    seeds = sorted({c.seeds for c in claims})

    def counted(cs: Sequence[Claim]) -> str:
        n = {v: sum(c.verdict == v for c in cs) for v in VERDICTS}
        return ", ".join(f"{k} {v}" for v, k in n.items() if k) or "none"

    primary = [c for c in claims if c.primary]
    return (f"**{len(claims)} claims** scored at {' or '.join(map(str, seeds))} seeds. "
            f"Primary ({len(primary)}): {counted(primary)}. Exploratory ({len(claims) - len(primary)}): "
            f"{counted([c for c in claims if not c.primary])}. Each verdict is the rule of `renaissance.analysis.verdicts` "
            f"(one-sided paired t-tests over seeds at {stat_tests.ALPHA}, intersection-union for \"every rival\", "
            f"Holm on the reverse side and over each section's primary claims; exact binomial tests on shares); "
            f"*inconclusive* means these seeds cannot tell, not that the claim fails.")


def binding(c: Claim, at_its_level: bool = False) -> str:
    """The effect that binds ``c``'s verdict, with its interval: for comparisons the one with the
    largest claimed-order p (an intersection-union claim stands or falls by it), for shares each part's count.
    Over the amended label's parts where it has them (a test counted under another claim left out).
    The interval is the 90 % t-interval, or with ``at_its_level`` the interval at the level that
    decides it (``labels.Outcome.decision_interval``: above 0 exactly when it holds, below 0 exactly
    when it is reversed)."""
    parts = c.parts if c.amended_parts is None else c.amended_parts
    tests = [t for p in parts for t in p.tests]
    if not tests:
        return "—"
    if all(isinstance(t, ShareTest) for t in tests):
        labels = c.labels or ("",) * len(parts)
        return "; ".join(f"{label + ': ' if label else ''}{p.share[0]} of {p.share[1]} seeds"
                         for label, p in zip(labels, parts) if p.tests)
    comparisons = [t for t in tests if isinstance(t, Comparison)]
    t = max(comparisons, key=lambda x: (x.p_claimed, -x.mean))
    digits = next(p.digits for p in parts if t in p.tests)
    if t.identical:
        return f"{t.a} - {t.b}: 0 in every seed (identical)"
    lo, hi = t.interval
    if at_its_level:
        lo, hi = next(o for o in c.label.outcomes if o.test is t).decision_interval
    flag = " (bimodal)" if stat_tests.bimodal(t.differences) else ""
    return f"{t.a} - {t.b}: {t.mean:+.{digits}f} [{lo:+.{digits}f}, {hi:+.{digits}f}]{flag}"


__all__ = ["binding", "counts", "legend", "power_table", "reading", "rows", "side_by_side", "summary", "table"]
