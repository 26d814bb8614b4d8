"""On-disk results: atomic writes, the data directory and its manifest (a config's key is ``taskconfig.config_key``).

A job's result is a directory under ``data/results`` named by its config; a job is
finished exactly when its ``result.json`` exists. Every file is written to a temporary
name and renamed into place, so an interrupted run never leaves a half-written file
that a later run would read as a result.
"""
from __future__ import annotations

import hashlib
import io
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import torch

REPO_ROOT = Path(__file__).resolve().parents[2]  # renaissance/sweeps/cache.py


def data_dir() -> Path:
    """``$RENAISSANCE_DATA`` if set, else the repository's ``data/``."""
    return Path(os.environ.get("RENAISSANCE_DATA", REPO_ROOT / "data"))


def results_dir() -> Path:
    """Where the paper's sections keep their results: ``<data>/results`` (committed at full scale)."""
    return data_dir() / "results"


#: The paper's sections, whose results the repository commits under ``data/results``.
PAPER_TASKS = ("reacher", "walker2d", "halfcheetah", "fetchreach", "mnist")


def shown_path(path: Path) -> str:
    """``path`` as a notebook prints it: relative to the repository when inside it (no machine's
    absolute paths in committed outputs), else as it is."""
    path = Path(path)
    try:
        return str(path.resolve().relative_to(REPO_ROOT))
    except ValueError:
        return str(path)


def runs_dir() -> Path:
    """Where a task of one's own writes: ``$RENAISSANCE_RUNS`` if set, else ``<data>/runs`` (ignored
    by git), apart from the paper's committed results."""
    return Path(os.environ.get("RENAISSANCE_RUNS", data_dir() / "runs"))


def task_root(name: str) -> Path:
    """``results_dir()`` for one of the paper's sections, ``runs_dir()`` for any other task."""
    return results_dir() if name in PAPER_TASKS else runs_dir()



def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file renamed into place (creates the folder)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_files({path: data})


def atomic_write_files(files: dict[Path, bytes]) -> None:
    """Write several files all or nothing (as far as a filesystem allows): each to a temporary
    name beside it first, then every one renamed into place; on an error no temporary is left."""
    tmps: list[tuple[str, Path]] = []
    try:
        for path, data in files.items():
            path = Path(path)
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
            tmps.append((tmp, path))
            with os.fdopen(fd, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
            os.chmod(tmp, 0o644)
        for tmp, path in tmps:
            os.replace(tmp, path)
    finally:
        for tmp, _ in tmps:
            if os.path.exists(tmp):
                os.unlink(tmp)


def atomic_write_json(path: Path, obj: Any) -> None:
    atomic_write_bytes(path, (json.dumps(obj, indent=1, sort_keys=True) + "\n").encode())


def atomic_torch_save(path: Path, obj: Any) -> None:
    buf = io.BytesIO()
    torch.save(obj, buf)
    atomic_write_bytes(path, buf.getvalue())


def read_json(path: Path) -> Any:
    return json.loads(Path(path).read_text())


def sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


MANIFEST = "MANIFEST.json"




def write_manifest(root: Path) -> Path:
    """Record every file under ``root`` (sha256 and size) in ``root/MANIFEST.json``."""
    root = Path(root)
    files = sorted(p for p in root.rglob("*") if p.is_file() and p.name != MANIFEST and not p.name.endswith(".tmp"))
    entries = {str(p.relative_to(root)): {"sha256": sha256_file(p), "bytes": p.stat().st_size} for p in files}
    atomic_write_json(root / MANIFEST, entries)
    return root / MANIFEST


def verify_manifest(root: Path) -> list[str]:
    """Problems found checking ``root`` against its manifest (empty list: all files intact)."""
    root = Path(root)
    entries = read_json(root / MANIFEST)
    problems = []
    for rel, e in entries.items():
        p = root / rel
        if not p.is_file():
            problems.append(f"{rel}: missing")
        elif sha256_file(p) != e["sha256"]:
            problems.append(f"{rel}: sha256 mismatch")
    return problems
