"""The committed results, scored through today's code, give the numbers they gave when the
snapshots were written: ``tests/data/committed_scores.json`` (before the paper's wing moved out of
the generic modules: every section's and protocol's Tables IV and V and every claim's registered
verdict, statistic, per-seed values and margins, on the pilot's seeds 0-4) and
``tests/data/confirmatory_scores.json`` (every confirmatory primary claim on the plan's fresh seeds:
both labels, the levels of both families, every test's p-values). A refactor that moves a number
fails here, and a missing snapshot fails too. ``python tests/test_committed_scores.py`` rewrites
both, on purpose only, and prints what changed."""
import difflib
import json
import math
from pathlib import Path

import pytest

from renaissance.analysis import summaries, verdicts
from renaissance.paper import claims, configs, mnist, preregistration, sections
from renaissance.rl.taskconfig import arms_of, parents_of
from renaissance.sweeps import jobs

SNAPSHOT = Path(__file__).parent / "data" / "committed_scores.json"
CONFIRMATORY = Path(__file__).parent / "data" / "confirmatory_scores.json"
RL = ("reacher", "walker2d", "halfcheetah", "fetchreach")


def score_sweep(name: str, protocol: str) -> dict:
    config = configs.section_config(name, "full", protocol=protocol)
    results = jobs.load_results(config, "full")
    out = {"seeds": sorted(results)}
    for key, names in (("eval_own", parents_of(config)), ("eval_before", arms_of(config)),
                       ("eval_after", arms_of(config))):
        out[key] = summaries.eval_table(results, tuple(names), key)
    out["claims"] = [_registered(c) for c in sections.section(name).score(results, config)]
    return out


def _registered(c) -> dict:
    """A claim's row as the snapshot holds it: the registered verdict (the amended label is not in it)."""
    row = {**c.row(), "margins": c.margin_text()}
    row["verdict"] = row.pop("registered")
    return row


def score_mnist() -> dict:
    config = mnist.MnistConfig.at_scale("full")
    results = mnist.train_or_read(config, "full")
    return {"claims": [_registered(c) for c in claims.mnist(results, config)]}


def snapshot() -> dict:
    return {**{f"{n}/{p}": score_sweep(n, p) for n in RL for p in ("ours", "published")}, "mnist": score_mnist()}


def _same(a, b, path="") -> None:
    if isinstance(a, dict):
        assert set(a) == set(b), f"{path}: keys {sorted(set(a) ^ set(b))} differ"
        for k in a:
            _same(a[k], b[k], f"{path}/{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), f"{path}: {len(a)} items against {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{path}[{i}]")
    elif isinstance(a, float) and math.isnan(a):
        assert isinstance(b, float) and math.isnan(b), f"{path}: nan against {b!r}"
    else:
        assert a == b, f"{path}: {a!r} now, {b!r} in the snapshot"


def _p(x):
    return None if x is None else float(f"{x:.12g}")


def confirmatory_snapshot() -> dict:
    """Every confirmatory primary claim: its registered verdict and amended label, the levels each
    family decides it at, and per test (registered structure) its p-values."""
    out = {}
    for (section, protocol), scored in preregistration.confirmatory_all().items():
        rows = []
        for c in sorted((c for c in scored if c.primary), key=lambda c: c.primary):
            tests = []
            for part in c.parts:
                for t in part.tests:
                    if isinstance(t, verdicts.Comparison):
                        tests.append({"test": f"{t.a} - {t.b}", "claimed": _p(t.p_claimed), "reverse": _p(t.p_reverse),
                                      "margin": _p(t.p_margin), "equivalent": _p(t.p_equivalent)})
                    else:
                        tests.append({"test": f"{t.k} of {t.n}", "claimed": _p(t.p_claimed), "reverse": _p(t.p_reverse)})
            rows.append({"claim": c.primary, "seeds": c.seeds, "registered": c.registered, "amended": c.label.text,
                         "levels": {k: _p(v) for k, v in vars(c.levels).items()},
                         "amended levels": {k: _p(v) for k, v in vars(c.amended_levels).items()}, "tests": tests})
        out[f"{section}/{protocol}"] = rows
    return out


PILOT = [f"{n}/{p}" for n in RL for p in ("ours", "published")] + ["mnist"]


@pytest.mark.parametrize("sweep_name", PILOT)
def test_committed_results_score_as_they_did(sweep_name):
    assert SNAPSHOT.exists(), f"{SNAPSHOT} is missing: python tests/test_committed_scores.py writes it"
    expected = json.loads(SNAPSHOT.read_text())[sweep_name]
    now = json.loads(json.dumps(score_mnist() if sweep_name == "mnist" else score_sweep(*sweep_name.split("/"))))
    _same(now, expected, sweep_name)


@pytest.fixture(scope="module")
def confirmatory_now():
    return json.loads(json.dumps(confirmatory_snapshot()))


def test_the_confirmatory_verdicts_and_their_levels_score_as_they_did(confirmatory_now):
    assert CONFIRMATORY.exists(), f"{CONFIRMATORY} is missing: python tests/test_committed_scores.py writes it"
    expected = json.loads(CONFIRMATORY.read_text())
    assert len(expected) == 10 and sum(len(rows) for rows in expected.values()) == 40
    _same(confirmatory_now, expected, "confirmatory")


def _write(path: Path, data: dict) -> None:
    new = json.dumps(data, indent=1, sort_keys=True) + "\n"
    old = path.read_text() if path.exists() else ""
    diff = list(difflib.unified_diff(old.splitlines(), new.splitlines(), str(path), "now", lineterm="", n=1))
    print("\n".join(diff) if diff else f"{path}: unchanged")
    path.write_text(new)


if __name__ == "__main__":
    _write(SNAPSHOT, snapshot())
    _write(CONFIRMATORY, confirmatory_snapshot())
