"""The plan of "Parents that have the skill" (issue 50), committed before any arm: the section's
config at the pilot's budget B, its claims (1)-(5) and how they are scored, the seed count derived
from a spread the project could defend before any arm, and its blinded re-estimation half-way.

The pilot that chooses B is ``renaissance.paper.skill``; the run that trains the arms in the plan's
two stages is ``renaissance.paper.skill_run``.
"""
from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from renaissance.analysis import behaviour, claim, power, verdicts
from renaissance.analysis.claim import Claim
from renaissance.paper import configs, preregistration, sections
from renaissance.rl.taskconfig import FUSED, NAIVE, NEW, TaskConfig, arms_of
from renaissance.sweeps import cache

PLAN_FILE = cache.REPO_ROOT / "data" / "preregistration" / "skill-plan.json"
"""the section's pre-registration, beside the first plan"""
NORMALIZE_AMENDMENT = cache.REPO_ROOT / "data" / "preregistration" / "skill-amendment-2026-12-24-normalize.json"
"""the plan's one amendment: the fallback pilot's parents trained with VecNormalize, so the
section's parents and arms do too when that pilot chooses B"""
FIRST_SEED = 100
"""the section's fresh seeds start here: no sweep of this project has used seeds 100 and up (the
first plan's pilot took 0-4, its confirmatory run 5-23), so no parent here shares its first steps with
a parent whose results were read"""
MAX_SEEDS = 24
"""the cap of issue 50"""
WALK_MARGIN = 0.1
"""the behaviour claim's practical margin: one more walking episode in ten (declared here, before
any arm; the walk share of an arm is the share of its 10 evaluation episodes that walk)"""
RETRAIN_STEPS = 500_000
"""the paper's retraining budget, unchanged: the only change from the paper's section is B"""
SMOKE_SEEDS = (0, 1)
"""the section's seeds at smoke scale: one for each of the plan's two stages"""


def section_config(budget: int, scale: str = "full", normalize: bool = False) -> TaskConfig:
    """Walker2d (ours) with parents trained to ``budget`` and the plan's fresh seeds. Deviations from
    the paper: ``parent_steps`` (500k there), chosen by the pilot's rule, and, when the fallback
    pilot chose it (``normalize``), VecNormalize for parents and arms alike, as that pilot's
    parents trained (the amendment ``NORMALIZE_AMENDMENT``)."""
    config = configs.section_config("walker2d", scale)
    if normalize:
        config = dataclasses.replace(config, ppo=dataclasses.replace(config.ppo, normalize_obs=True))
    if scale != "full":  # two seeds, so that a smoke run has both of the plan's stages
        return dataclasses.replace(config, seeds=SMOKE_SEEDS)
    return dataclasses.replace(config, parent_steps=int(budget), retrain_steps=RETRAIN_STEPS, seeds=tuple(plan_seeds()))


def behaviour_claim(section: str, moves: Mapping[int, Mapping[str, list[dict[str, Any]]]],
                    margin: float = WALK_MARGIN) -> Claim:
    """Primary claim (5): the fused agent walks in more of its evaluation episodes than the new
    agent and than naive averaging (per seed, the share of episodes that walk; paired by seed)."""
    shares = behaviour.per_seed(dict(moves), "walks")
    rivals = [NEW, NAIVE]
    return claim.make(section, "the fused agent walks in more evaluation episodes than the new agent and naive "
                      "averaging (share of its 10 episodes, paired by seed)", "walks forward (Sec. IV-C)",
                      verdicts.compare(shares, FUSED, rivals, equivalence=margin, measure="walks",
                                       same_agents={r: behaviour.same_agents(dict(moves), FUSED, r) for r in rivals}),
                      where="Sec. IV-C", primary=5)


def walker2d_with_walks(config: TaskConfig, results: Any, moves: Mapping[int, Any],
                        section: str = "Walker2d, skilled parents") -> list[Claim]:
    """The section's claims: Walker2d's (1)-(4) and exploratory claims, scored as the Walker2d section
    scores them (``Section.score``, the one scoring path), with (5), the walks, decided as one family."""
    walker = sections.section("walker2d").score(results, config)
    scored = [dataclasses.replace(c, section=section, levels=verdicts.Levels(), amended_parts=None,
                                  amended_levels=None, repeats=()) for c in walker]
    return claim.decide_family([*scored, behaviour_claim(section, moves)])


def derive_plan(registered: str | None = None) -> dict[str, Any]:
    """The plan from the spread the project can defend before any arm: the Walker2d confirmatory
    seeds under ours (19 fresh seeds at the paper's budgets, parents that stand), their claims
    (1)-(4) and the walk shares for (5), by the amended planning rule (the SD's upper 80 % bound,
    distinct hypotheses, claims below power 0.5 exploratory), capped at ``MAX_SEEDS``."""
    plan = preregistration.read()
    seeds = preregistration.planned_seeds(plan, "Walker2d", "ours")
    config = dataclasses.replace(preregistration.config_of("Walker2d", "ours"), seeds=tuple(seeds))
    results = sections.section("walker2d").results(config)
    moves = behaviour.of_jobs(config, "full", arms_of(config))
    scored = walker2d_with_walks(config, results, moves, "Walker2d, skilled parents")
    out = preregistration.derive({("Walker2d, skilled parents", "ours"): scored}, registered=registered, rule="amended",
                                 max_seeds=MAX_SEEDS, first_seed=FIRST_SEED)
    out["pooling"] = ("fresh only: seeds from 100 on, never used before; the budget pilot's seeds (0-4) train parents "
                      "only and are not scored")
    out["spread from"] = (f"the Walker2d confirmatory seeds under ours ({seeds[0]}-{seeds[-1]}, {len(seeds)} seeds, "
                          "parents at 500k steps): the only spread of these claims measured before any arm of this section")
    out["parents' budget"] = ("B, the smallest budget that passes the pilot's rule (skill-pilot-rule.json); if no budget "
                              "passes, even with VecNormalize, no arm is trained and the section reports why")
    out["retraining"] = f"{RETRAIN_STEPS:,} steps on the paper's new domain (equal feet, 30 / 30), the paper's budget"
    out["behaviour margin"] = WALK_MARGIN
    out["re-estimation"] = (f"blinded: once the first half of the planned seeds is scored, each primary comparison's SD "
                            f"is re-estimated without its mean (the root mean square of the paired differences, which "
                            f"includes any effect and so errs high), and the count is raised, never lowered, to what "
                            f"that SD needs, at most {MAX_SEEDS}; no test is read before the count is final")
    out["protocol"] = "ours only: the paper's protocol does not fit in the compute after ours"
    out["rule"] = ("the tests of renaissance.verdicts and the labels of renaissance.labels (Verdicts v3: each claim "
                   "from all of its comparisons), Holm over the family's distinct hypotheses, claims (1)-(5)")
    entry = next(iter(out["sections"].values()))["ours"]
    low = min(t["power at the plan's seeds"] for t in entry["power"] if t["claim"] == 5)
    for c in entry["primary"]:
        if c["number"] == 5:  # issue 50 registers it primary; its spread at 500k (agents that stand) says little
            c["role"] = ("primary; fixed at the blinded re-estimation: exploratory if its power there, at the re-estimated "
                         "count and the blinded SD, is below 0.5 (at the 500k spread it is "
                         f"{low:.2f})")
    entry["config"] = (f"Walker2dConfig (ours) with parent_steps = B and retrain_steps = {RETRAIN_STEPS:,}; its cache key "
                       "follows from B")
    return out


def write_plan() -> None:
    if PLAN_FILE.exists():
        raise FileExistsError(f"{cache.shown_path(PLAN_FILE)} exists: a registered plan changes only by a dated amendment")
    cache.atomic_write_json(PLAN_FILE, derive_plan())


def blinded_sd(differences: Any) -> float:
    """The blinded spread of paired differences: their root mean square about 0, not about their
    mean, so that it can be read without reading the effect (it includes any effect, so it errs high)."""
    d = np.asarray(differences, dtype=float)
    return float(np.sqrt(np.mean(d ** 2)))


def reestimated_count(entry: Mapping[str, Any], first_half: Sequence[Claim]) -> tuple[int, list[dict[str, Any]]]:
    """The plan's blinded re-estimation (``plan["re-estimation"]``): from the claims scored on the
    first half of the planned seeds, each primary comparison's blinded SD and the seeds it needs
    at its planned effect and the family's first-step level; the count is the largest of the plan's
    and those needs, at most ``MAX_SEEDS``. Returns (count, one row per comparison).

    Primary as the plan says (its ``role``): a claim the plan declares exploratory (claim (2), whose
    planned power was below 0.5) raises no count, as in the plan's own derivation."""
    planned = len(entry["seeds"])
    primary = {c["number"] for c in entry["primary"] if c["role"].startswith("primary")}
    by_number = {c.primary: c for c in first_half if c.primary in primary}
    rows = []
    for t in entry["power"]:
        c = by_number.get(t["claim"])
        if c is None or t["at"] not in ("the paper's margin", "the practical margin"):
            continue
        name = t["test"]
        test = next((x for p in c.parts for x in p.tests if isinstance(x, verdicts.Comparison) and f"{x.a} - {x.b}" == name),
                    None)
        if test is None:
            continue
        effect = t["paper's margin"] if t["at"] == "the paper's margin" else t["practical margin"]
        sd = blinded_sd(test.differences)
        need = power.paired_t_seeds(sd, effect, entry["first-step level"], max_seeds=MAX_SEEDS)
        rows.append({"claim": t["claim"], "test": name, "blinded sd": round(sd, 4), "planned sd": t["sd"],
                     "seeds needed": need if need is not None else f"more than {MAX_SEEDS}"})
    needs = [r["seeds needed"] if isinstance(r["seeds needed"], int) else MAX_SEEDS for r in rows]  # beyond: the cap
    return min(MAX_SEEDS, max([planned, *needs])), rows


def plan_seeds() -> list[int]:
    """The plan's fresh seeds (empty before the plan is committed)."""
    if not PLAN_FILE.exists():
        return []
    plan = json.loads(PLAN_FILE.read_text())
    return list(next(iter(plan["sections"].values()))["ours"]["seeds"])


__all__ = ["FIRST_SEED", "MAX_SEEDS", "NORMALIZE_AMENDMENT", "PLAN_FILE", "RETRAIN_STEPS", "SMOKE_SEEDS", "WALK_MARGIN",
           "behaviour_claim", "blinded_sd", "derive_plan", "plan_seeds", "reestimated_count", "section_config",
           "walker2d_with_walks", "write_plan"]
