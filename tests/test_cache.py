"""Atomic writes, config keys and manifests of committed results."""
from pathlib import Path

import pytest

from renaissance.__main__ import main
from renaissance.sweeps import cache

RESULTS = Path(__file__).resolve().parents[1] / "data" / "results"


def test_atomic_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "a" / "result.json"
    cache.atomic_write_json(target, {"x": 1})
    assert cache.read_json(target) == {"x": 1}

    class Boom:
        def __str__(self):
            raise RuntimeError("boom")

    with pytest.raises(TypeError):
        cache.atomic_write_json(target, {"x": Boom()})  # fails while encoding
    assert cache.read_json(target) == {"x": 1}
    assert [p.name for p in target.parent.iterdir()] == ["result.json"]


def test_manifest_detects_tampering(tmp_path, capsys):
    (tmp_path / "s0").mkdir()
    (tmp_path / "s0" / "result.json").write_text("{}")
    (tmp_path / "model.zip").write_bytes(b"abc")
    assert main(["manifest", str(tmp_path)]) == 0
    assert main(["manifest", str(tmp_path), "--check"]) == 0
    (tmp_path / "model.zip").write_bytes(b"abd")
    (tmp_path / "s0" / "result.json").unlink()
    assert main(["manifest", str(tmp_path), "--check"]) == 1
    out = capsys.readouterr().out
    assert "model.zip: sha256 mismatch" in out and "s0/result.json: missing" in out


@pytest.mark.parametrize("manifest", sorted(RESULTS.rglob(cache.MANIFEST)), ids=lambda p: str(p.parent.relative_to(RESULTS)))
def test_committed_results_match_their_manifest(manifest):
    assert cache.verify_manifest(manifest.parent) == []


def test_committed_folders_sit_at_their_configs_keys_and_hold_the_results_they_held():
    """``threshold`` left the cache key (issue 31): every committed sweep folder moved once
    (tools/migrate_cache_keys.py). Each is named by its config's key now, and its results are byte
    for byte those it held under its old name (tests/data, recorded before the move)."""
    import hashlib
    import importlib.util
    import json
    from pathlib import Path

    from renaissance.sweeps import cache

    here = Path(__file__).parent
    spec = importlib.util.spec_from_file_location("migrate", here.parent / "tools" / "migrate_cache_keys.py")
    migrate = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(migrate)
    before = json.loads((here / "data" / "committed_results_before_key_migration.json").read_text())
    seen = set()
    for path in sorted(cache.results_dir().glob("*/full/*/config.json")):
        folder, record = path.parent, json.loads(path.read_text())
        config = migrate.rebuild(record)
        assert folder.name == config.key() == record["key"], f"{folder} is not at its key {config.key()}"
        if "previous keys" not in record:  # a folder made after the move (the skill pilot's): nothing moved into it
            assert not any(k.endswith("/" + folder.name) for k in before), folder
            continue
        old = f"{folder.parent.parent.name}/{record['previous keys'][-1]}"
        # the seeds the folder held before the move (seeds run since, the confirmatory ones, are new)
        blobs = [f"{r.relative_to(folder)}:{hashlib.sha256(r.read_bytes()).hexdigest()}"
                 for r in sorted(folder.glob("seed[0-4]/*/result.json"))]
        assert len(blobs) == before[old]["results"], old
        assert hashlib.sha256("\n".join(blobs).encode()).hexdigest() == before[old]["sha256"], old
        seen.add(old)
    assert seen == set(before)
    assert migrate.migrate(cache.results_dir() / "mnist") == []  # nothing left to move, and MNIST has no threshold


#: Every section's cache key under both protocols at both scales, and the skill section's, as
#: 0.3's flat package computed them before 0.4 moved every module into its folder: a key that
#: moves orphans committed results (or retrains what is done).
PINNED_KEYS = {
    "reacher smoke ours": "65894a196bae",
    "reacher smoke published": "e3402a06c354",
    "reacher full ours": "a95dba6177df",
    "reacher full published": "ae7e6d0f08fe",
    "walker2d smoke ours": "087fbfed715a",
    "walker2d smoke published": "9c4d38ab99b2",
    "walker2d full ours": "596cc2660668",
    "walker2d full published": "0d2730d8b279",
    "halfcheetah smoke ours": "bd2d17a2851d",
    "halfcheetah smoke published": "6f88541b3901",
    "halfcheetah full ours": "00e67b0fa883",
    "halfcheetah full published": "09cb7fede42f",
    "fetchreach smoke ours": "424e1db006a8",
    "fetchreach smoke published": "90e6036be4e6",
    "fetchreach full ours": "3d6674c2ee71",
    "fetchreach full published": "74638b39ea4d",
    "mnist smoke ours": "483a7ce51315",
    "mnist smoke published": "18c431bb28d5",
    "mnist full ours": "0bc059b94989",
    "mnist full published": "7175f7131798",
    "skill pilot": "a10bd96d4a66",
    "skill section 1000000": "b59a12695359",
    "skill section 2000000": "9cb2da5be9a4",
    "skill section 3000000": "7562950e3cc8",
    "skill section 4000000": "a10bd96d4a66",
    # the rule's fallback, VecNormalize (pinned when it ran): its pilot, and the section at each budget
    "skill pilot, VecNormalize": "a471b5b546e5",
    "skill section 1000000, VecNormalize": "40c92e41fce3",
    "skill section 2000000, VecNormalize": "23aa31c31e8d",
    "skill section 3000000, VecNormalize": "f2ebba435439",
    "skill section 4000000, VecNormalize": "a471b5b546e5",
}


def current_keys() -> dict[str, str]:
    from renaissance.paper import configs, mnist, skill, skill_plan

    out = {}
    for name in ("reacher", "walker2d", "halfcheetah", "fetchreach"):
        for scale in ("smoke", "full"):
            for protocol in ("ours", "published"):
                out[f"{name} {scale} {protocol}"] = configs.section_config(name, scale, protocol=protocol).key()
    for scale in ("smoke", "full"):
        config = mnist.MnistConfig.at_scale(scale)
        out[f"mnist {scale} ours"], out[f"mnist {scale} published"] = config.key(), mnist.as_published(config).key()
    out["skill pilot"] = skill.pilot_config().key()
    out["skill pilot, VecNormalize"] = skill.pilot_config(normalize=True).key()
    for budget in (1_000_000, 2_000_000, 3_000_000, 4_000_000):
        out[f"skill section {budget}"] = skill_plan.section_config(budget).key()
        out[f"skill section {budget}, VecNormalize"] = skill_plan.section_config(budget, normalize=True).key()
    return out


def test_every_sections_cache_key_is_where_it_was():
    moved = {k: (v, PINNED_KEYS[k]) for k, v in current_keys().items() if v != PINNED_KEYS[k]}
    assert not moved, f"cache keys moved (now, pinned): {moved}"


def test_a_config_key_is_the_sorted_json_hash_and_refuses_what_json_cannot_write():
    import hashlib
    import json

    import numpy as np

    from renaissance.rl.taskconfig import config_key

    fields = {"b": [1, 2], "a": 0.5}
    assert config_key(fields) == hashlib.sha256(json.dumps(fields, sort_keys=True).encode()).hexdigest()[:12]
    assert config_key({"a": 0.5, "b": [1, 2]}) == config_key(fields)  # order of fields does not matter
    with pytest.raises(TypeError):
        config_key({"a": np.float32(0.5)})  # never a silent str(): the key would follow numpy's repr
