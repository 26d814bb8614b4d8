"""Once, when the paper's section configs moved into its wing (renaissance.rl.tasks ->
renaissance.paper.configs): rewrite the class each committed results folder's config.json names,
so that a sweep run by the new code finds its config.json as it would write it (a rerun then
rewrites nothing, and the manifests stay valid). Idempotent; prints what it changed. Then
refresh the manifests: python -m renaissance manifest data/results/<task>/<scale>.

    python tools/migrate_config_class.py [data/results]
"""
import json
import re
import sys
from pathlib import Path

OLD = re.compile(r"^renaissance\.tasks\.(\w+Config)$")


def migrate(root: Path) -> list[Path]:
    changed = []
    for path in sorted(root.rglob("config.json")):
        record = json.loads(path.read_text())
        match = OLD.match(record.get("class", ""))
        if match:
            record["class"] = f"renaissance.paper.configs.{match.group(1)}"
            # the same layout as cache.atomic_write_json writes
            path.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
            changed.append(path)
    return changed


if __name__ == "__main__":
    for p in migrate(Path(sys.argv[1] if len(sys.argv) > 1 else "data/results")):
        print(f"rewrote {p}")
