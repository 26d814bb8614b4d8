"""Plant each small, plausible bug of issue 53 in a copy of the package and run the tests of its own
module against it: every bug must make at least one of them fail.

    .venv/bin/python tools/planted_bugs.py          # all bugs, a line each: caught (by which test) or SURVIVED

The copy lives in a temporary folder (the working tree is never touched, so a sweep or a notebook
running beside it keeps the real code); ``data/`` is linked, not copied. Exit status 1 if a bug survives.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: (name, file, the text as it is, the text with the bug (every occurrence), the tests of its own module)
BUGS = [
    ("fusion: the bias condition of the ground cost flipped (both networks' features)", "renaissance/fusion/transport.py",
     "or not bias_in_cost else", "or bias_in_cost else", ["tests/test_fusion.py", "tests/test_fusion_reference.py"]),
    ("verdicts.claim_p: max -> min for the claimed-order p", "renaissance/analysis/verdicts.py",
     'return {"claimed": max(t.p_claimed for t in tests)', 'return {"claimed": min(t.p_claimed for t in tests)',
     ["tests/test_verdicts.py"]),
    ("taskconfig: zero steps allowed", "renaissance/rl/taskconfig.py",
     "if not _is_int(getattr(task, name)) or getattr(task, name) < 1:",
     "if not _is_int(getattr(task, name)) or getattr(task, name) < 0:", ["tests/test_config_fields.py"]),
    ("taskconfig: a zero equivalence margin allowed", "renaissance/rl/taskconfig.py",
     "and task.equivalence_margin > 0)", "and task.equivalence_margin >= 0)", ["tests/test_config_fields.py"]),
    ("taskconfig: duplicate seeds allowed", "renaissance/rl/taskconfig.py",
     "            or len(set(seeds)) != len(seeds)):", "            or False):", ["tests/test_config_fields.py"]),
    ("scheduler: no in-flight limit", "renaissance/sweeps/scheduler.py",
     "for u in ready[: max(0, self.max_workers - len(self.running))]:", "for u in ready:",
     ["tests/test_scheduler.py"]),
    ("checkpoints: the action-noise generators not restored", "renaissance/sweeps/checkpoints.py",
     "            g.set_state(s)\n", "            pass\n", ["tests/test_checkpoints.py"]),
    ("verdicts.combine: not testable and equivalent swapped", "renaissance/analysis/verdicts.py",
     "for outcome in (NOT_TESTABLE, EQUIVALENT, MARGIN_RULED_OUT):", "for outcome in (EQUIVALENT, NOT_TESTABLE, MARGIN_RULED_OUT):",
     ["tests/test_verdicts.py"]),
]


def plant(copy: Path, file: str, old: str, new: str) -> None:
    path = copy / file
    text = path.read_text()
    if text.count(old) < 1:
        raise SystemExit(f"{file}: the line to change is not there: {old!r}")
    path.write_text(text.replace(old, new))


def run(copy: Path, tests: list[str]) -> tuple[bool, str]:
    env = {**os.environ, "PYTHONPATH": str(copy), "RENAISSANCE_SCALE": "smoke", "RENAISSANCE_PROGRESS": "0"}
    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *tests], cwd=copy,
                         env=env, capture_output=True, text=True)
    failed = re.findall(r"^FAILED (\S+)", out.stdout, flags=re.M)
    return out.returncode != 0, failed[0] if failed else out.stdout.strip().splitlines()[-1]


def main() -> int:
    survived = 0
    for name, file, old, new, tests in BUGS:
        with tempfile.TemporaryDirectory() as tmp:
            copy = Path(tmp)
            for part in ("renaissance", "tests"):
                shutil.copytree(ROOT / part, copy / part, ignore=shutil.ignore_patterns("__pycache__"))
            for part in ("data", "conftest.py", "pyproject.toml", "README.md", "notebooks"):
                (copy / part).symlink_to(ROOT / part)
            clean, _ = run(copy, tests)
            if clean:
                raise SystemExit(f"{name}: the tests fail before any bug is planted")
            plant(copy, file, old, new)
            caught, by = run(copy, tests)
        survived += not caught
        print(f"{'caught' if caught else 'SURVIVED'}: {name} ({by if caught else ', '.join(tests)})", flush=True)
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
