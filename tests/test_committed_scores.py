"""The committed results, scored through today's code, give the numbers they gave when the
snapshot ``tests/data/committed_scores.json`` was written (before the paper's wing moved out of
the generic modules): every section's and protocol's Tables IV and V and every claim's verdict,
statistic, per-seed values and margins, on the pilot's seeds 0-4. A refactor that moves a number
fails here. ``python tests/test_committed_scores.py`` rewrites the snapshot (only on purpose)."""
import json
import math
from pathlib import Path

import pytest

from renaissance import summaries, sweep
from renaissance.paper import claims, configs, mnist
from renaissance.protocol import arms_of, parents_of

SNAPSHOT = Path(__file__).parent / "data" / "committed_scores.json"
RL = ("reacher", "walker2d", "halfcheetah", "fetchreach")


def score_sweep(name: str, protocol: str) -> dict:
    config = configs.task_config(name, "full", protocol=protocol)
    results = sweep.load_results(config, "full")
    out = {"seeds": sorted(results)}
    for key, names in (("eval_own", parents_of(config)), ("eval_before", arms_of(config)),
                       ("eval_after", arms_of(config))):
        out[key] = summaries.eval_table(results, tuple(names), key)
    out["claims"] = [_registered(c) for c in claims.score(config, results)]
    return out


def _registered(c) -> dict:
    """A claim's row as the snapshot holds it: the registered verdict (the amended label is not in it)."""
    row = {**c.row(), "margins": c.margin_text()}
    row["verdict"] = row.pop("registered")
    return row


def score_mnist() -> dict:
    config = mnist.MnistConfig.at_scale("full")
    results = mnist.run_seeds(config, "full")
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


@pytest.mark.skipif(not SNAPSHOT.exists(), reason="no snapshot written")
@pytest.mark.parametrize("sweep_name", [f"{n}/{p}" for n in RL for p in ("ours", "published")] + ["mnist"])
def test_committed_results_score_as_they_did(sweep_name):
    expected = json.loads(SNAPSHOT.read_text())[sweep_name]
    now = json.loads(json.dumps(score_mnist() if sweep_name == "mnist" else score_sweep(*sweep_name.split("/"))))
    _same(now, expected, sweep_name)


if __name__ == "__main__":
    SNAPSHOT.write_text(json.dumps(snapshot(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {SNAPSHOT}")
