"""What would fail a sweep later, failing before any folder, process or training exists (one line each)."""
from __future__ import annotations

import os
import re
import tempfile
from collections.abc import Sequence
from pathlib import Path

from renaissance.rl import episodes
from renaissance.rl.taskconfig import TaskConfig
from renaissance.sweeps import cache


def check_writable(root: Path) -> None:
    """``root`` is a folder this process can write into, or can be made as one (nothing is left made:
    a probe folder is made and removed where it would go)."""
    root = Path(root)
    probe = root
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise ValueError(f"results root {cache.shown_path(root)}: {cache.shown_path(probe)} is a file, not a folder "
                         "(set RENAISSANCE_RUNS or RENAISSANCE_DATA to a folder)")
    problem = None if os.access(probe, os.W_OK | os.X_OK) else "not writable"
    if problem is None:
        # os.access says yes to root everywhere (/proc included): make and remove a folder to know
        try:
            os.rmdir(tempfile.mkdtemp(prefix=".renaissance-probe-", dir=probe))
        except OSError as e:
            problem = f"not writable ({e.strerror})"
    if problem is not None:
        raise ValueError(f"results root {cache.shown_path(root)}: {cache.shown_path(probe)} is {problem} "
                         "(set RENAISSANCE_RUNS or RENAISSANCE_DATA to a folder you can write)")


def check_before_compute(task: TaskConfig, scale: str, scales: Sequence[str] | None = None) -> None:
    """What would fail later, failing now, before any folder or process exists: the scale (one of
    ``scales`` where given; else any plain folder name, as the tests' scratch scales), and each
    variant's env made once with its keyword arguments in this process. One ``ValueError`` naming
    the variant and what to do."""
    if scales is not None and scale not in scales:
        raise ValueError(f"unknown scale {scale!r}: expected one of {tuple(scales)}")
    if not isinstance(scale, str) or not re.fullmatch(r"[a-z][a-z0-9_-]*", scale):
        raise ValueError(f"a scale is a plain lowercase name (a results folder), got {scale!r}")
    if not isinstance(task, TaskConfig):
        raise ValueError(f"a sweep takes a TaskConfig, got {type(task).__name__}")
    check_writable(cache.task_root(task.name))
    for where, kwargs in task.domains().items():
        try:
            env = episodes.make_env(task.env_id, kwargs)
        except Exception as e:  # gymnasium's and the env's own errors alike
            hint = ""
            if "not found" in str(e) or "doesn't exist" in str(e):
                hint = (f"; register {task.env_id!r} in an importable module before the sweep, or spell it "
                        f"'your_module:{task.env_id.split(':')[-1]}' so that gymnasium imports that module")
            raise ValueError(f"{task.name}, {where}: gym.make({task.env_id!r}, **{kwargs}) fails: "
                             f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}{hint}") from None
        env.close()


__all__ = ["check_before_compute", "check_writable"]
