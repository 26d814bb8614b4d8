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
