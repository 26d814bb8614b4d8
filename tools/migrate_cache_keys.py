"""Move committed sweep folders to their configs' current cache keys, once (2026-12-18).

``TaskConfig.key()`` stopped hashing ``threshold`` (an analysis number, issue 31), so every RL
sweep folder's name changed. This tool, for each ``<task>/<scale>/<key>/config.json`` under the
results root:

1. rebuilds the config from ``config.json`` and checks that the folder's name is the key the old
   rule gives (``legacy_key``); a folder that fails the check is left alone and named;
2. renames the folder to ``config.key()`` and records the old name in ``config.json``
   (``"previous keys"``);
3. rewrites each task's ``MANIFEST.json``.

Idempotent: a folder already at its key is skipped. ``tests/test_cache.py`` checks that every
committed folder is at its key and that its results are byte for byte the ones it held before.
"""
from __future__ import annotations

import dataclasses
import importlib
import json
import sys
from pathlib import Path

from renaissance.rl import taskconfig
from renaissance.rl.taskconfig import PROTOCOL_DEFAULTS
from renaissance.rl.training import PPOConfig
from renaissance.sweeps import cache


def rebuild(record: dict):
    module, _, name = record["class"].rpartition(".")
    # the paper's section configs moved into its wing (tools/migrate_config_class.py rewrote the records)
    module = {"renaissance.rl.tasks": "renaissance.paper.configs"}.get(module, module)
    cls = getattr(importlib.import_module(module), name)
    fields = dict(record["config"])
    fields["ppo"] = PPOConfig(**fields["ppo"])
    fields["seeds"] = tuple(fields["seeds"])
    fields["extra_arms"] = tuple(fields.get("extra_arms", ()))
    return cls(**fields)


def legacy_key(config) -> str:
    """The key before 2026-12-18: every field but ``seeds``, ``extra_arms`` (threshold included)."""
    d = dataclasses.asdict(config)
    for k in ("seeds", "extra_arms", "equivalence_margin"):
        d.pop(k)
    if d["trainer"] == "sb3":
        d.pop("trainer")
    for k, default in PROTOCOL_DEFAULTS.items():
        if d[k] == default:
            d.pop(k)
    return taskconfig.config_key(d)


def migrate(root: Path) -> list[str]:
    lines, touched = [], set()
    for path in sorted(root.glob("*/*/*/config.json")):
        folder = path.parent
        record = json.loads(path.read_text())
        config = rebuild(record)
        new = config.key()
        if folder.name == new:
            continue
        if legacy_key(config) != folder.name:
            lines.append(f"left alone: {cache.shown_path(folder)} is neither its old key nor its new one")
            continue
        target = folder.parent / new
        if target.exists():
            lines.append(f"left alone: {cache.shown_path(target)} exists already")
            continue
        record["key"] = new
        record["previous keys"] = [*record.get("previous keys", []), folder.name]
        cache.atomic_write_json(path, record)
        folder.rename(target)
        touched.add(folder.parent)
        lines.append(f"{cache.shown_path(folder)} -> {new}")
    for scale_dir in sorted(touched):
        if (scale_dir / "MANIFEST.json").exists():
            cache.write_manifest(scale_dir)
            lines.append(f"rewrote {cache.shown_path(scale_dir / 'MANIFEST.json')}")
    return lines


if __name__ == "__main__":
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else cache.results_dir()
    print("\n".join(migrate(root)) or "every folder is at its key")
