"""The amended labels ("Verdicts v3", ``renaissance.analysis.labels``): a claim's label follows from every
one of its comparisons, on synthetic per-seed data whose outcome is known."""
import numpy as np
import pytest

from renaissance.analysis import claim, stat_tests
from renaissance.analysis import labels as lb
from renaissance.analysis import verdicts as v

BASE = np.array([10.0, 11.0, 12.0, 10.5, 11.5, 10.2, 11.8, 12.4])


def _values(**offsets):
    """``fused`` and each rival at ``BASE + offset + small seed noise`` (the noise differs per rival)."""
    rng = np.random.default_rng(1)
    out = {"fused": BASE}
    for name, off in offsets.items():
        out[name.replace("_", " ")] = BASE - off + rng.normal(0, 0.05, len(BASE))
    return out


def test_one_tie_and_one_clear_loss_is_refuted_naming_both():
    # tied with original 1 (within ±1), far below original 2 but not decided at a Holm level
    values = _values(original_1=0.0)
    values["original 2"] = BASE + np.array([30.0, 0.0, 25.0, 0.0, 28.0, 1.0, 0.0, 2.0])
    d = v.compare(values, "fused", ["original 1", "original 2"], equivalence=1.0)
    got = lb.label([d], v.Levels(reverse=0.01))
    assert got.outcome == lb.REFUTED
    assert "tied within the practical margin: original 1" in got.why and "undecided: original 2 (below)" in got.why
    assert v.decide([d], v.Levels(reverse=0.01))[0] == v.EQUIVALENT  # the registered rule's any()


def test_every_rival_within_the_margin_is_equivalent():
    d = v.compare(_values(new=0.0, original_1=0.01), "fused", ["new", "original 1"], equivalence=1.0)
    got = lb.label([d])
    assert got.outcome == lb.EQUIVALENT and got.why == "every rival within the practical margin (2 of 2)"


def test_two_of_four_margins_ruled_out_say_two_of_four():
    values = _values(new=0.5, original_1=0.5, original_2=-0.2, naive_averaging=0.5)
    values["original 2"] = BASE + np.array([3.0, -4.0, 2.0, -2.5, 4.0, -3.0, 2.5, -1.5])  # too noisy to rule out +1
    margins = {"new": 5.0, "original 1": 0.5, "original 2": 1.0, "naive averaging": 6.0}
    d = v.compare(values, "fused", list(margins), margins=margins)
    got = lb.label([d])
    assert got.outcome == lb.REFUTED
    assert "the paper's margin ruled out over 2 of 4: new (+5), naive averaging (+6)" in got.why
    rows = {r["rival"]: r for r in lb.table_rows(got.outcomes)}
    assert rows["original 1"]["paper's margin"].startswith("+0.5: not ruled out")


def test_ot_against_naive_on_identical_arms_is_refuted():
    same = {"fused": list(BASE), "naive averaging": list(BASE)}
    got = lb.label([v.compare(same, "fused", ["naive averaging"], equivalence=1.0)])
    assert got.outcome == lb.REFUTED and got.why == "OT fusion is naive averaging here"
    assert v.compare(same, "fused", ["naive averaging"]).verdict == v.NOT_TESTABLE  # registered


def test_an_all_rival_claim_with_one_identical_rival_still_tests_the_others():
    values = {**_values(new=-3.0), "naive averaging": BASE.copy()}
    got = lb.label([v.compare(values, "fused", ["new", "naive averaging"])])
    assert got.outcome == lb.CONTRADICTED and got.why.startswith("reversed: new (1 of 2)")
    words = {o.rival: o.word for o in got.outcomes}
    assert words == {"new": "reversed", "naive averaging": "identical"}


def test_a_part_that_fails_is_not_partly():
    shares = [v.share([True] * 8), v.share([False, True, False, False, True, False, False, False])]
    got = lb.label(shares, names=("vs new", "vs original 1"))
    assert got.outcome == lb.INCONCLUSIVE and got.why.startswith("1 of 2 hold; holds: vs new; undecided: vs original 1")
    assert v.decide(shares)[0] == v.PARTLY  # the registered rule


def test_all_hold_is_reproduced_and_a_tie_inside_it_is_said():
    values = _values(new=0.2, original_1=3.0)
    d = v.compare(values, "fused", ["new", "original 1"], equivalence=1.0)
    got = lb.label([d])
    assert got.outcome == lb.REPRODUCED and got.why == "by less than the practical margin: new"


def test_a_duplicated_hypothesis_enters_holm_once():
    values = _values(new=3.0, original_1=0.2, original_2=3.0, naive_averaging=0.35)
    results = None  # the claims are built from values directly
    one = claim.make("T", "highest", "-", v.compare(values, "fused", ["new", "original 1", "original 2",
                                                                       "naive averaging"], measure="eval_after",
                                                   margins={"naive averaging": 2.0}), primary=1)
    three = claim.make("T", "ends above naive", "-", v.compare(values, "fused", ["naive averaging"], measure="eval_after"),
                       primary=3)
    two = claim.make("T", "starts above naive", "-", v.compare(values, "fused", ["naive averaging"], measure="eval_before"),
                     primary=2)
    decided = claim.decide_family([one, two, three])
    assert results is None and decided[0].repeats == ("naive averaging: claim (3)",)
    kept = [t.b for p in decided[0].amended_parts for t in p.tests]
    assert kept == ["new", "original 1", "original 2"]
    assert decided[1].repeats == () and [t.b for p in decided[1].amended_parts for t in p.tests] == ["naive averaging"]
    assert decided[2].amended_parts[0].tests[0].margin == 2.0  # the margin went with the test
    # Holm over three distinct hypotheses, by hand: each kind's p per claim, the levels 0.05/3, 0.05/2, 0.05
    ps = [v.claim_p(c.amended_parts) for c in decided]
    order = np.argsort([p["claimed"] for p in ps], kind="stable")
    expected = {}
    for rank, i in enumerate(order):
        expected[i] = stat_tests.ALPHA / (3 - rank)
        if not ps[i]["claimed"] < expected[i]:
            for j in order[rank:]:
                expected[j] = expected[i]
            break
    assert [c.amended_levels.claimed for c in decided] == [expected[i] for i in range(3)]
    # the registered family still counts the repeat: claim (1) keeps all four of its tests
    assert [t.b for p in decided[0].parts for t in p.tests][-1] == "naive averaging"


@pytest.mark.parametrize("seed", range(20))
def test_every_decision_interval_agrees_with_its_decision(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 20))
    values = {"fused": rng.normal(0, 1, n)}
    rivals = [f"r{k}" for k in range(int(rng.integers(1, 5)))]
    for r in rivals:
        values[r] = values["fused"] - rng.normal(rng.normal(0, 1), rng.uniform(0.2, 2), n)
    levels = v.Levels(claimed=float(rng.choice([0.05, 0.025, 0.0125])), reverse=float(rng.choice([0.05, 0.0167, 0.0125])))
    for o in lb.outcomes([v.compare(values, "fused", rivals)], levels):
        lo, hi = o.decision_interval
        assert (lo > 0) == o.holds and (hi < 0) == o.reversed


def test_the_sign_flip_check_is_flagged_on_the_reverse_side_too():
    # 15 of 16 seeds below 0 and one above: at a reverse level of 0.021 the sign-flip test (p 0.0197)
    # rejects the reverse side, the t-test (p 0.0227) does not
    d = np.append(-np.linspace(0.75, 1.25, 15), 4.0)
    values = {"fused": d, "naive averaging": np.zeros(16)}
    (o,) = lb.outcomes([v.compare(values, "fused", ["naive averaging"])], v.Levels(reverse=0.021))
    assert not o.reversed and o.sign_flip_disagrees is not None and o.sign_flip_disagrees.startswith("reverse side")
    assert o.robust_disagrees  # the IQM sets the one high seed aside: clearly below 0
    (same,) = lb.outcomes([v.compare(values, "fused", ["naive averaging"])], v.Levels(reverse=0.05))
    assert same.reversed and same.sign_flip_disagrees is None


def test_zero_inflated_differences_are_flagged():
    values = {"fused": np.array([0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 1.5, 0.5]), "new": np.zeros(8)}
    (o,) = lb.outcomes([v.compare(values, "fused", ["new"])])
    assert o.flags == ["zero-inflated (4 of 8 seeds 0)"]
