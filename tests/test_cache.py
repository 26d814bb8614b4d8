"""Atomic writes, config keys and manifests of committed results."""
from pathlib import Path

import pytest

from renaissance import cache
from renaissance.__main__ import main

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

    from renaissance import cache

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
