"""The paper's claims under the one verdict rule, on made-up per-seed results: every outcome of each
kind of claim is reachable, and the tables show their text whole."""
import dataclasses

import numpy as np
import pytest

from renaissance.analysis import claim, claim_tables, stat_tests, summaries, verdicts
from renaissance.paper import claims, sections
from renaissance.paper.configs import ARMS, PARENTS
from renaissance.rl.results import results_from_json

SEEDS = 5
GRID = [5_000 * k for k in range(1, 41)]  # FetchReach's 5k grid up to 200k


def fake(curves, after, before=None, seeds=SEEDS, grid=None):
    """``{seed: {job: result}}``. ``curves[arm]``/``after[arm]``: one list, or one per seed (callable of the seed)."""
    def pick(v, s):
        return v(s) if callable(v) else v

    out = {}
    for s in range(seeds):
        jobs = {p: {"eval_own": [1.0], "eval_new": [1.0]} for p in PARENTS}
        for a in ARMS:
            c = pick(curves[a], s)
            jobs[a] = {"curve": c, "grid": grid or list(range(1, len(c) + 1)),
                       "eval_before": pick((before or {}).get(a, [0.0]), s), "eval_after": pick(after[a], s)}
        out[s] = jobs
    return results_from_json(out)


def by_claim(rows):
    return {c.claim: c for c in rows}


def noisy(base, scale=1.0):
    """Per seed, ``base`` plus a seed-dependent offset: paired arms differ by a steady amount."""
    return lambda s: list(np.asarray(base, dtype=float) + scale * np.sin(3.1 * s + 1))


def test_table_v_is_a_paired_test_against_every_rival():
    curves = {a: [0.0] * 5 for a in ARMS}
    ahead = {a: noisy([100.0, 110.0]) for a in ARMS} | {"fused": noisy([300.0, 320.0], 1.3)}
    c = by_claim(claims.walker2d(fake(curves, ahead)))
    best = c["Table V: the fused agent has the highest mean reward after retraining"]
    assert best.verdict == verdicts.REPRODUCED and best.seeds == SEEDS
    assert "fused - new: +" in best.ours and "fused: " in best.per_seed
    behind = dict(ahead, **{"original 1": noisy([900.0, 950.0])})
    assert by_claim(claims.walker2d(fake(curves, behind)))[best.claim].verdict == verdicts.CONTRADICTED
    # fused above new in some seeds and below in others: five seeds cannot order them, but they do
    # rule out the paper's Table V margin over the new agent (+548.57)
    tied = dict(ahead, new=lambda s: [300.0 + (40.0 if s % 2 else -40.0) + 3 * s] * 2)
    tied_claim = by_claim(claims.walker2d(fake(curves, tied)))[best.claim]
    assert tied_claim.registered == verdicts.MARGIN_RULED_OUT
    assert tied_claim.verdict == claim.REFUTED and "undecided: new (above)" in tied_claim.label.why
    wide = dict(tied, new=lambda s: [300.0 + (900.0 if s % 2 else -900.0) + 3 * s] * 2)
    assert "new +548.57: not ruled out" in by_claim(claims.walker2d(fake(curves, wide)))[best.claim].margin_text()


def test_a_claim_of_parts_that_split_is_partly():
    curves = {a: [0.0] * 5 for a in ARMS}
    # fused has the highest max and mean, but its worst episode is the lowest of all
    after = {a: noisy([100.0, 110.0]) for a in ARMS} | {"fused": noisy([10.0, 900.0], 0.5)}
    c = by_claim(claims.walker2d(fake(curves, after)))[
        "the fused agent has the highest minimum and maximum evaluation reward (the mean: claim 1)"]
    assert c.part_verdicts == [verdicts.CONTRADICTED, verdicts.REPRODUCED]
    assert c.verdict == verdicts.CONTRADICTED and "min (contradicted): " in c.ours  # a contradicted part contradicts
    lows = dict(after, fused=noisy([100.0, 900.0], 0.5))  # min level with the rest, max above: partly
    c = by_claim(claims.walker2d(fake(curves, lows)))[c.claim]
    assert c.part_verdicts[1] == verdicts.REPRODUCED and c.registered == verdicts.PARTLY
    # amended: a part that does not hold fails the conjunction, and the label says which holds
    assert c.verdict == verdicts.INCONCLUSIVE and "holds: max: " in c.label.why


def test_only_one_above_the_threshold_is_decided_per_seed():
    curves = {a: [0.0] * 5 for a in ARMS} | {"fused": [1200.0] * 5}
    after = {a: [0.0] for a in ARMS}
    text = "the fused agent is the only one surpassing 1000 per episode by the end of retraining"
    assert by_claim(claims.walker2d(fake(curves, after)))[text].verdict == verdicts.REPRODUCED
    others_too = dict(curves, new=[1100.0] * 5)
    c = by_claim(claims.walker2d(fake(others_too, after)))[text]
    assert c.verdict == verdicts.CONTRADICTED and "new+fused" in c.per_seed
    some = dict(curves, new=lambda s: [1100.0 if s < 2 else 0.0] * 5)  # 3 of 5 seeds: undecided
    assert by_claim(claims.walker2d(fake(some, after)))[text].verdict == verdicts.INCONCLUSIVE


def passing_at(steps):
    """A FetchReach-like curve that passes -2.5 at ``steps`` (None: never)."""
    return [-1.0 if steps is not None and g >= steps else -10.0 for g in GRID]


def test_next_best_needs_about_the_papers_steps_and_never_is_not_about():
    def claim(others_at):
        curves = {a: passing_at(others_at) for a in ARMS} | {"fused": passing_at(25_000)}
        rows = claims.fetchreach(fake(curves, {a: [0.0] for a in ARMS}, grid=GRID))
        return by_claim(rows)["the next best agent needs about 100,000 timesteps (50k-200k)"]

    assert claim(100_000).verdict == verdicts.REPRODUCED
    assert claim(30_000).verdict == verdicts.CONTRADICTED  # nearly as fast as the fused agent: not "about 100k"
    never = claim(None)
    assert never.verdict == verdicts.CONTRADICTED and "never" in never.per_seed


def test_consistency_asks_the_curve_to_stay_above_once_past():
    def claim(fused):
        curves = {a: passing_at(None) for a in ARMS} | {"fused": fused}
        return by_claim(claims.fetchreach(fake(curves, {a: [0.0] for a in ARMS}, grid=GRID)))[
            "the fused agent's performance is consistent: once past -2.5, it stays there (at or above it at 90% of the later points)"]

    assert claim(passing_at(25_000)).verdict == verdicts.REPRODUCED
    dips = passing_at(25_000)
    dips[10::2] = [-10.0] * len(dips[10::2])  # passes, then falls below at every other point
    assert claim(dips).verdict == verdicts.CONTRADICTED and "% of points after passing" in claim(dips).per_seed
    one_dip = passing_at(25_000)
    one_dip[20] = -10.0  # one point in 36: still consistent
    assert claim(one_dip).verdict == verdicts.REPRODUCED


def test_less_compute_compares_steps_to_each_rivals_final_return():
    ramp = [float(k) for k in range(40)]  # every arm climbs one unit per point, to 39
    curves = {a: ramp for a in ARMS}
    curves["fused"] = [min(39.0, 3.0 * k) for k in range(40)]  # three times faster, same end
    c = by_claim(claims.reacher(fake(curves, {a: [0.0] for a in ARMS}, grid=GRID)))
    compute = next(x for x in c.values() if x.claim.startswith("the fused start reaches"))
    assert compute.verdict == verdicts.REPRODUCED and len(compute.parts) == 3
    assert "vs new: 37%" in compute.per_seed  # the rival's final 37 (its last 5 points): fused at 70k, it at 190k
    slow = dict(curves, fused=[k / 2 for k in range(40)])  # half as fast: never reaches their end
    compute = next(x for x in claims.reacher(fake(slow, {a: [0.0] for a in ARMS}, grid=GRID))
                   if x.claim.startswith("the fused start reaches"))
    # 0 of 5 in each of three parts: p = 1/32 each, 3/32 after Holm over the three: undecided at 5 seeds
    assert compute.verdict == verdicts.INCONCLUSIVE and "never" in compute.per_seed
    compute = next(x for x in claims.reacher(fake(slow, {a: [0.0] for a in ARMS}, grid=GRID, seeds=8))
                   if x.claim.startswith("the fused start reaches"))
    assert compute.verdict == verdicts.CONTRADICTED


def test_ot_against_naive_averaging_before_and_after_retraining():
    curves = {a: [0.0] * 5 for a in ARMS}
    after = {a: noisy([5.0]) for a in ARMS}
    before = {"fused": noisy([50.0], 2.0), "naive averaging": noisy([-10.0])}
    c = by_claim(claims.walker2d(fake(curves, after, before)))
    assert c["OT fusion starts above naive averaging on the new domain (before retraining)"].verdict == verdicts.REPRODUCED
    # every arm ends at the same values in every seed: the arms are identical, no seeds can order them
    ends = c["the OT-fused agent ends above the naive-averaging agent after retraining"]
    assert ends.registered == verdicts.NOT_TESTABLE
    assert ends.verdict == claim.REFUTED and ends.label.why.startswith("OT fusion is naive averaging here")


def test_kinematics_claims_compare_joint_motion_profiles():
    def profile(*v):
        return dict(zip(("a", "b", "c"), v))

    kept = {"parent 1": profile(1, 0, 0), "parent 2": profile(0, 1, 0), "original 1": profile(0.9, 0, 0),
            "original 2": profile(0, 0.9, 0), "new": profile(0, 0, 1), "fused": profile(0, 0.1, 0.9)}
    assert [c.verdict for c in claims.halfcheetah_kinematics(dict.fromkeys(range(5), kept))] == [verdicts.REPRODUCED] * 2
    lost = dict(kept, **{"original 1": profile(0, 0, 1), "fused": profile(0.9, 0.05, 0)})  # forgot parent 1; fused like it
    assert [c.verdict for c in claims.halfcheetah_kinematics(dict.fromkeys(range(5), lost))] == [verdicts.CONTRADICTED] * 2
    mixed = {0: kept, 1: kept, 2: lost, 3: lost, 4: kept}
    assert [c.verdict for c in claims.halfcheetah_kinematics(mixed)] == [verdicts.INCONCLUSIVE] * 2
    assert summaries.profile_distances(kept)["fused - new"] == pytest.approx(np.sqrt(0.01 + 0.01))


def test_tables_show_every_claims_text_whole():
    curves = {a: [0.0] * 5 for a in ARMS}
    rows = claims.walker2d(fake(curves, {a: noisy([1.0, 2.0]) for a in ARMS}))
    table = claim_tables.table(rows)
    text, html = repr(table), table._repr_html_()
    for c in rows:
        assert c.claim in text and c.claim in html
        assert c.ours in text and c.per_seed in text
    assert "..." not in text and list(table.frame.columns) == ["claim", "status", "paper", "verdict", "registered", "ours",
                                                                "per seed", "seeds"]
    assert all(line.lstrip("- ").split(":")[0] in text for line in claim_tables.legend().replace("**", "").splitlines())
    assert list(table.frame["status"][:4]) == [f"primary ({k})" for k in (1, 2, 3, 4)]  # primary claims first
    counts = claim_tables.counts(rows)
    assert counts.loc["Walker2d"].values.sum() == len(rows)
    assert counts.loc[("Walker2d", "primary")].sum() == 4


def test_no_claims_count_to_an_empty_table_and_the_pilots_power_to_an_empty_one():
    # 06 run on its own at smoke scale, before any section's notebook: nothing scored, nothing to pool
    from renaissance.paper import across

    counts = claim_tables.counts([])
    assert counts.empty and counts.index.names == ["section", "status"]
    assert list(counts.rename_axis(["ours", None]).index.names) == ["ours", None]
    table = across.power_table({("Walker2d", "ours"): [], ("Walker2d", "published"): []})
    assert table.frame.empty and "run the sections' notebooks first" in table.caption
    assert across.iqm_table({"Walker2d": {}}).empty


def test_each_section_declares_four_primary_claims_decided_as_one_family():
    curves = {a: [0.0] * 5 for a in ARMS}
    rows = claims.walker2d(fake(curves, {a: noisy([1.0, 2.0]) for a in ARMS}))
    primary = sorted(c.primary for c in rows if c.primary)
    assert primary == [1, 2, 3, 4] and all(c.levels.claimed < stat_tests.ALPHA for c in rows if c.primary)
    assert all(c.levels == verdicts.Levels() for c in rows if not c.primary)
    # no exploratory claim repeats claim 1's test (the mean after retraining against every rival)
    assert not any("mean" in lbl for c in rows for lbl in c.labels)


def test_design_power_uses_the_spread_not_the_observed_effect():
    curves = {a: [0.0] * 5 for a in ARMS}
    after = {a: noisy([1.0]) for a in ARMS} | {"fused": lambda s: [1.0 + 0.4 * np.sin(3.1 * s + 1) + 0.3 + 0.5 * (-1) ** s]}
    rows = claims.walker2d(fake(curves, after))
    table = claim_tables.power_table(rows)
    assert set(table["claim"]) == {1, 2, 3, 4}
    row = table[(table["claim"] == 1) & (table["test"] == "fused - new")].iloc[0]
    assert row["paper's margin"] == claims.paper_margins("Walker2d")["new"] and row["sd"] > 0
    # the paper's Walker2d margins are hundreds of times this spread: a handful of seeds detects them
    assert int(row["seeds at the paper's margin"]) <= 5
    # shifting every fused value moves the observed effect, not the spread: the design is unchanged
    shifted = dict(after, fused=lambda s: [x + 50.0 for x in after["fused"](s)])
    again = claim_tables.power_table(claims.walker2d(fake(curves, shifted)))
    assert again["seeds at the paper's margin"].equals(table["seeds at the paper's margin"])


@pytest.mark.parametrize("key", list(sections.SECTIONS))
def test_every_section_scores_its_committed_full_results(key):
    """Each section's claims run on the committed full-scale results (the notebooks' and 06's path,
    ``Section.score``), and every primary row carries the amended label beside the registered one."""
    section = sections.section(key)
    config = section.config("full")
    results = section.results(config, "full")
    assert len(results) == 5, f"the committed full results of {key} are missing (the pilot's five seeds)"
    rows = section.score(results, config)
    primary = sorted(r.primary for r in rows if r.primary)
    assert primary == [1, 2, 3, 4] and {r.seeds for r in rows} == {5}  # the pilot's five seeds, every primary claim
    assert all(r.amended_parts is not None and r.amended_levels is not None for r in rows if r.primary)


def test_fetchreach_failure_and_the_reaching_tables_share_one_boundary():
    # A seed whose fused agent succeeds in exactly half its episodes reaches its goal in the reaching
    # table, so the behaviour claims must not count it as a failure.
    def seed(s, fused_success):
        return {**{p: {"eval_own": [0.0], "eval_own_success": [1.0, 1.0]} for p in PARENTS},
                **{a: {"eval_before": [0.0], "eval_after": [-3.0 + 0.1 * s + 0.01 * i],
                       "eval_after_success": fused_success if a == "fused" else [1.0, 1.0]}
                   for i, a in enumerate(ARMS)}}

    def failures(results):
        scored = claims.fetchreach_behaviour(results)
        fails = next(c for c in scored if c.claim.startswith("the fused agent fails in fewer seeds"))
        return {p.per_seed.split(",")[0] for p in fails.parts}, [c.claim for c in scored]

    results = results_from_json({0: seed(0, [1.0, 0.0]), 1: seed(1, [1.0, 1.0]), 2: seed(2, [1.0, 1.0])})
    assert summaries.reaching_table(results)["fused"]["seeds not reaching"] == "none"
    fails, names = failures(results)
    assert fails == {"fused fails in 0 of 3 seeds"}
    assert any(name.startswith("given success (the 3 seeds where every arm succeeds)") for name in names)
    # a third: below the boundary, a failure
    results[0]["fused"] = dataclasses.replace(results[0]["fused"], eval_after_success=[1.0, 0.0, 0.0])
    assert summaries.reaching_table(results)["fused"]["seeds not reaching"] == "0"
    assert failures(results)[0] == {"fused fails in 1 of 3 seeds"}


def test_a_claims_table_of_one_seed_says_nothing_can_be_decided():
    one = fake({a: [0.0, 1.0] for a in ARMS}, {a: [float(i)] for i, a in enumerate(ARMS)}, seeds=1)
    caption = claim_tables.table(claims.reacher(one)).caption
    assert caption.startswith("**One seed: nothing can be decided.**")
    assert not claim_tables.table(claims.reacher(fake({a: [0.0, 1.0] for a in ARMS},
                                                      {a: [float(i)] for i, a in enumerate(ARMS)}))).caption.startswith("**One")
