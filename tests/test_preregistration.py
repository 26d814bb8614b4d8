"""The pre-registration: the committed plan names fresh seeds only, a registered plan is never
overwritten, and the confirmatory analysis scores exactly the seeds the plan names."""
import numpy as np
import pytest
from scipy import stats

from renaissance.analysis import power
from renaissance.paper import claims, sections
from renaissance.paper import preregistration as pr
from renaissance.paper.configs import ARMS, PARENTS
from renaissance.paper.mnist import MnistResult
from renaissance.rl.results import results_from_json


def fake(seeds):
    """``{seed: jobs}`` whose fused arm is ahead by a seed-dependent amount (the seed is readable back)."""
    out = {}
    for s in seeds:
        jobs = {p: {"eval_own": [1.0], "eval_new": [1.0]} for p in PARENTS}
        for a in ARMS:
            after = [100.0 + s] if a == "fused" else [10.0 + ARMS.index(a)]  # fixed: not hash(), which PYTHONHASHSEED moves
            jobs[a] = {"curve": [0.0] * 5, "grid": list(range(1, 6)), "eval_before": [float(s)], "eval_after": after}
        out[s] = jobs
    return results_from_json(out)


def test_the_confirmatory_analysis_scores_exactly_the_planned_seeds():
    results = fake(range(12))  # the pilot's 0-4, the planned 5-9, and two seeds beyond the plan
    plan = {"sections": {"Walker2d": {"ours": {"seeds": [5, 6, 7, 8, 9]}}}}
    planned, missing = pr.planned_results(results, pr.planned_seeds(plan, "Walker2d", "ours"))
    assert list(planned) == [5, 6, 7, 8, 9] and missing == []
    best = claims.walker2d(planned)[0]
    assert best.seeds == 5
    assert best.parts[0].per_seed.startswith("fused: 105.00, 106.00, 107.00, 108.00, 109.00;")  # seeds 5-9, in order
    with pytest.raises(ValueError, match=r"needs seeds \[10, 11\]"):
        pr.planned_results(fake(range(10)), [8, 9, 10, 11])
    partial, missing = pr.planned_results(fake(range(10)), [8, 9, 10, 11], allow_missing=True)
    assert list(partial) == [8, 9] and missing == [10, 11]
    # MNIST's results are a list of seed results
    listed, _ = pr.planned_results([MnistResult(s, "full", {}, {}, {}, {}, 0.0, {}) for s in range(8)], [6, 7])
    assert [r.seed for r in listed] == [6, 7]
    with pytest.raises(ValueError, match="names no seeds for Reacher"):
        pr.planned_seeds(plan, "Reacher", "ours")


def test_the_count_comes_from_power_within_the_cap():
    pilot = claims.walker2d(fake(range(5)))
    plan = pr.derive({("Walker2d", "ours"): pilot}, registered="2026-12-18")
    entry = plan["sections"]["Walker2d"]["ours"]
    assert pr.MIN_SEEDS <= len(entry["seeds"]) <= power.MAX_SEEDS and entry["seeds"][0] == pr.FIRST_FRESH_SEED
    assert {t["claim"] for t in entry["power"]} == {1, 2, 3, 4} and entry["family"] == 4
    n, alpha = len(entry["seeds"]), entry["first-step level"]
    for t in entry["power"]:
        if t["at"] in ("the paper's margin", "the practical margin"):  # the noncentral t, computed here by hand
            effect = t["paper's margin"] if t["at"] == "the paper's margin" else t["practical margin"]
            expected = stats.nct.sf(stats.t.ppf(1 - alpha, n - 1), n - 1, effect * np.sqrt(n) / t["sd"])
            assert t["power at the plan's seeds"] == pytest.approx(expected, abs=5e-4)
        elif t["at"].startswith("a share"):  # the exact binomial: P(X >= the first k that rejects at one half)
            k = next(k for k in range(n + 1) if stats.binom.sf(k - 1, n, 0.5) < alpha)
            assert t["power at the plan's seeds"] == pytest.approx(stats.binom.sf(k - 1, n, power.SHARE_ALTERNATIVE), abs=5e-4)


def test_the_committed_plan_names_fresh_seeds_for_every_section_and_protocol():
    plan = pr.read()
    assert plan["registered"] == "2026-12-18" and plan["pooling"].startswith("fresh only")
    for section in (s.title for s in sections.SECTIONS.values()):
        for protocol in pr.PROTOCOLS.values():
            seeds = pr.planned_seeds(plan, section, protocol)
            assert seeds == list(range(pr.FIRST_FRESH_SEED, pr.FIRST_FRESH_SEED + len(seeds)))
            assert pr.MIN_SEEDS <= len(seeds) <= power.MAX_SEEDS
            entry = plan["sections"][section][protocol]
            config = pr.config_of(section, protocol)
            assert entry["config key"] == config.key()
            assert entry["equivalence margin"] == config.equivalence_margin


def test_a_registered_plan_is_not_overwritten(tmp_path):
    path = pr.write({"registered": "2026-12-18", "sections": {}}, tmp_path / "plan.json")
    with pytest.raises(FileExistsError, match="changes only by a dated amendment"):
        pr.write({"registered": "2026-12-19", "sections": {}}, path)
    (tmp_path / "amendment-2026-12-20.json").write_text('{"why": "a test"}')
    assert pr.read(path)["amendments"] == [{"why": "a test"}] and pr.read(path)["registered"] == "2026-12-18"
    assert np.isclose(pr.read()["alpha"], 0.05)


def test_the_plan_is_set_beside_the_fresh_seeds_test_by_test():
    """Each primary test of the confirmatory seeds sits beside the plan's record of it: the spread
    the plan assumed (the pilot's), the fresh spread, and the power at that spread for the planned effect."""
    plan = pr.derive({("Walker2d", "ours"): claims.walker2d(fake(range(5)))}, registered="2026-12-18", rule="registered")
    entry = plan["sections"]["Walker2d"]["ours"]
    fresh = fake(entry["seeds"])
    frame = pr.beside_the_plan(entry, claims.walker2d(fresh))
    assert list(frame["planned power"].fillna(-1)) == [t.get("power at the plan's seeds", -1) for t in entry["power"]]
    assert list(frame["sd, pilot"].fillna(-1)) == [-1 if t["sd"] is None else t["sd"] for t in entry["power"]]
    row = frame[frame["planned test"] == "fused - new"].iloc[0]
    differences = [fresh[s]["fused"].eval_after[0] - fresh[s]["new"].eval_after[0] for s in entry["seeds"]]
    assert row["sd, fresh"] == pytest.approx(np.std(differences, ddof=1), abs=1e-4)
    assert row["fresh"].startswith(f"fused - new: {np.mean(differences):+.2f} [")
    # the recomputed power is the plan's own formula at the fresh spread (same seeds, effect and level)
    compared = frame["power at the fresh spread"].notna()
    assert compared.any()
    expected = [pr._power_at(len(entry["seeds"]), {**t, "sd": sd}, entry["first-step level"])
                for t, sd, c in zip(entry["power"], frame["sd, fresh"], compared) if c]
    assert np.allclose(frame.loc[compared, "power at the fresh spread"], expected, atol=1e-3)
    shares = frame[frame["planned test"].str.startswith("share")]
    assert len(set(shares["planned test"])) == len(shares)  # each share named by its own part
    # each test's p beside the level its claim is decided at (Holm over the primary family)
    scored = {c.primary: c for c in claims.walker2d(fresh) if c.primary}
    assert list(frame["level, claimed order"]) == [scored[n].levels.claimed for n in frame["claim"]]
    assert row["p, claimed order"] == next(t.p_claimed for p in scored[1].parts for t in p.tests if t.b == "new")
    text = pr.against_plan_reading(frame)
    assert f"All {len(entry['seeds'])} planned seeds are scored" in text and "(1) **" in text
    with pytest.raises(ValueError, match="claim 1 has 4 tests, the plan 1"):
        pr.beside_the_plan({**entry, "power": [t for t in entry["power"] if t["claim"] != 1][:0]
                            + [next(t for t in entry["power"] if t["claim"] == 1)]}, claims.walker2d(fresh))
    assert pr.against_plan_reading(pr.beside_the_plan(entry, [])) == ""


def test_the_reading_says_where_holm_and_not_the_interval_decides():
    """A test whose p is below ALPHA (its 90 % interval clears 0) but not below the family's Holm
    level reads as both; one that passes the level, or fails ALPHA too, reads as before."""
    frame = pr.against_plan("Reacher", "ours")
    one = frame[frame["claim"] == 2].copy()
    for p, said in ((0.018, True), (0.01, False), (0.2, False)):
        one["p, claimed order"], one["level, claimed order"] = p, 0.0125
        text = pr.against_plan_reading(one)
        assert (f"its one-sided p, {p:.3f}, is below 0.05 but not below the family's Holm level for it, 0.0125"
                in text) == said


def test_a_sweep_is_set_beside_the_plan_only_once_every_planned_seed_is_scored():
    """Reacher as published has all 16 of its planned seeds committed; one planned seed more that
    no run has made keeps the whole table back."""
    plan = pr.read()
    frame = pr.against_plan("Reacher", "published", plan)
    assert set(frame["seeds"]) == {16} and len(frame) == len(plan["sections"]["Reacher"]["published"]["power"])
    entry = plan["sections"]["Reacher"]["published"]
    longer = {**plan, "sections": {"Reacher": {"published": {**entry, "seeds": [*entry["seeds"], 1000]}}}}
    assert pr.against_plan("Reacher", "published", longer).empty


def test_the_confirmatory_reading_counts_only_sweeps_whose_planned_seeds_are_all_scored():
    from renaissance.paper import answer

    plan = pr.derive({("Walker2d", "ours"): claims.walker2d(fake(range(5))),
                      ("Walker2d", "published"): claims.walker2d(fake(range(5)))}, registered="2026-12-18", rule="registered")
    seeds = plan["sections"]["Walker2d"]["ours"]["seeds"]
    done = claims.walker2d(fake(seeds))
    partial = claims.walker2d(fake(seeds[:3]))
    text = answer.confirmatory_reading({("Walker2d", "ours"): done, ("Walker2d", "published"): partial}, plan)
    primary = [c for c in done if c.primary]
    assert "1 of 2 sweeps" in text and "Walker2d ours." in text and "as published" not in text
    assert f"Of their {len(primary)} primary claims" in text
    for c in primary:
        assert c.verdict in text
    none = answer.confirmatory_reading({("Walker2d", "published"): partial}, plan)
    assert none.startswith("- No section has all of its planned confirmatory seeds")


def test_the_confirmatory_reading_gives_an_undecided_claims_power_at_the_fresh_spread():
    """Reacher under ours has all its planned seeds: its claim (3), planned at power 1.00 from the
    pilot's spread, reads with the power its test has at the fresh seeds' spread, as the section's
    table against the plan computes it."""
    from renaissance.paper import answer

    plan = pr.read()
    scored = pr.confirmatory("Reacher", "ours", plan)[0]
    frame = pr.against_plan("Reacher", "ours", plan)
    fresh = frame.loc[frame["claim"] == 3, "power at the fresh spread"].iloc[0]
    planned = answer.planned_power(plan, "Reacher", "ours", 3)
    text = answer.confirmatory_reading({("Reacher", "ours"): scored}, plan)
    assert f"Reacher ours (3) at 16 seeds, weakest planned power {planned:.2f} ({fresh:.2f} at the fresh seeds' spread)" in text
    # a share has no spread: claim (4) reads with the planned power alone
    share = answer.planned_power(plan, "Reacher", "ours", 4)
    assert text.endswith(f"Reacher ours (4) at 16 seeds, weakest planned power {share:.2f}.")
