"""Progress bars: widgets in Jupyter, text in a terminal, off where nobody watches.

``RENAISSANCE_PROGRESS=0`` turns every bar off; ``make reproduce`` and the notebook tests set
it, so committed notebook outputs hold no bars (their elapsed times would change each run).
"""
from __future__ import annotations

import os
from typing import Any

from tqdm.auto import tqdm


def progress_enabled() -> bool:
    """False when ``RENAISSANCE_PROGRESS`` is ``0`` (or ``false``/``no``/``off``)."""
    return os.environ.get("RENAISSANCE_PROGRESS", "1").strip().lower() not in ("0", "false", "no", "off")


def progress_bar(*args: Any, disable: bool = False, **kwargs: Any) -> tqdm:
    """``tqdm.auto.tqdm``, disabled by ``disable`` or by ``RENAISSANCE_PROGRESS=0``."""
    return tqdm(*args, disable=disable or not progress_enabled(), **kwargs)
