"""The labels amendment (2026-12-22) against the committed confirmatory results: it scores the same
seeds, tests and margins as the registered analysis, its file lists exactly the labels it changes,
and README's answer is what the analysis gives."""
import pytest

from renaissance.analysis import verdicts
from renaissance.paper import amendment, preregistration
from renaissance.sweeps import cache


@pytest.fixture(scope="module")
def confirmed():
    plan = preregistration.read()
    scored = preregistration.confirmatory_all(plan)
    assert sum(len(cs) for cs in scored.values()) > 0, "no confirmatory results are committed"
    return scored


def _key(t):
    return (t.a, t.b, t.differences, t.equivalence) if isinstance(t, verdicts.Comparison) else (t.k, t.n)


def test_the_amended_analysis_scores_the_same_seeds_tests_and_margins(confirmed):
    plan = preregistration.read()
    for (section, protocol), claims in confirmed.items():
        primary = [c for c in claims if c.primary]
        assert len(primary) == 4, f"{section} {protocol}"
        for c in primary:
            assert c.seeds == len(plan["sections"][section][protocol]["seeds"])
        registered = sorted((_key(t) for c in primary for p in c.parts for t in p.tests), key=repr)
        amended = [t for c in primary for p in c.amended_parts for t in p.tests]
        # every amended test is a registered one; what left a claim is another claim's test, once
        assert all(_key(t) in registered for t in amended)
        assert sorted(set(map(_key, amended)), key=repr) == sorted(set(registered), key=repr)
        assert len(amended) == len(registered) - sum(len(c.repeats) for c in primary)
        # the paper's margins are the registered ones, none lost
        margins = lambda tests: sorted({(t.b, t.margin) for t in tests if getattr(t, "margin", None) is not None})  # noqa: E731
        assert margins(amended) == margins([t for c in primary for p in c.parts for t in p.tests])


def test_the_registered_labels_are_as_registered(confirmed):
    """The registered rule's labels are computed exactly as before the amendment (verdicts.decide at
    the registered family's levels): the counts README's logbook gave when the run ended."""
    labels = [c.registered for cs in confirmed.values() for c in cs if c.primary]
    assert {v: labels.count(v) for v in set(labels)} == {
        "paper's margin ruled out": 8, "contradicted": 8, "equivalent": 5, "reproduced": 5, "not testable": 3,
        "inconclusive": 10, "partly": 1}


def test_the_committed_amendment_lists_every_changed_label(confirmed):
    assert amendment.AMENDMENT.exists()
    assert amendment.check(confirmed) == []
    document = cache.read_json(amendment.AMENDMENT)
    assert document["post hoc"] is True and "no test, seed or margin" in document["unchanged"]
    changed = document["labels changed"]
    every = [c for cs in confirmed.values() for c in cs if c.primary]
    assert len(changed) == sum(c.registered != c.verdict for c in every) > 0


def test_readme_opens_with_the_generated_answer(confirmed):
    text = amendment.README.read_text()
    assert amendment.readme_now(text) == amendment.readme_block(confirmed), \
        "README's answer is stale: run python -m renaissance.paper.amendment readme"
    assert text.index(amendment.BEGIN) < text.index("## Two commands")


def test_the_answer_has_every_confirmatory_primary_row(confirmed):
    table = amendment.answer_table(confirmed)
    assert len(table) == 20 and list(table.columns) == ["section", "claim", "ours", "as published", "seeds"]
    counts = amendment.counts(confirmed)
    assert counts.loc["all"].tolist() == [20, 20, 20, 20]
    rows = amendment.per_rival(confirmed)
    # a per-rival row for every amended test of every primary claim
    assert len(rows) == sum(len(c.label.outcomes) for cs in confirmed.values() for c in cs if c.primary)


def test_the_pilots_reading_names_each_claim_and_counts_its_sections():
    """``answer.reading`` says, per primary claim, how many sections give which verdict under each
    protocol; each line names its own claim (a shadowed loop name once put "as published" there)."""
    import pandas as pd

    from renaissance.paper import answer

    frame = pd.DataFrame([
        {"section": "Reacher", "claim": "(1) the fused agent ends highest", "ours": "refuted", "as published": "inconclusive"},
        {"section": "Walker2d", "claim": "(1) the fused agent ends highest", "ours": "refuted", "as published": "refuted"},
        {"section": "Reacher", "claim": "(2) OT fusion starts above naive averaging", "ours": "reproduced",
         "as published": "inconclusive"},
    ])
    lines = answer.reading(frame).splitlines()
    assert lines[0] == ("- **(1) the fused agent ends highest**: under ours, refuted in 2 of 2 (Reacher, Walker2d); "
                        "under as published, inconclusive in 1 of 2 (Reacher); refuted in 1 of 2 (Walker2d).")
    assert lines[1].startswith("- **(2) OT fusion starts above naive averaging**: under ours, reproduced in 1 of 1 (Reacher)")
    assert lines[2] == ("- Of the 3 primary rows over 2 sections, the pilot decides 3 under ours and 1 as published "
                        "(any verdict but inconclusive).")
