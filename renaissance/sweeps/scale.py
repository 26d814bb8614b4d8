"""The one scale switch: ``RENAISSANCE_SCALE`` is ``smoke`` (CI, minutes) or ``full`` (the paper)."""
from __future__ import annotations

import os

SCALES = ("smoke", "full")


def get_scale(default: str = "full") -> str:
    """Read ``RENAISSANCE_SCALE``; raise a clear error for anything but smoke/full."""
    scale = os.environ.get("RENAISSANCE_SCALE", default).strip().lower()
    if scale not in SCALES:
        raise ValueError(f"RENAISSANCE_SCALE must be one of {SCALES}, got {scale!r}")
    return scale
