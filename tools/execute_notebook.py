"""Execute paired notebooks in place, with outputs that diff cleanly from one run to the next.

    python tools/execute_notebook.py notebooks/02_reacher.py [...]

For each py:percent script: read it with jupytext, keep the cell ids of its existing .ipynb
(matched by source, then by position), execute it with nbclient in the notebook's folder
without timing metadata, drop widget outputs (a progress bar's ids change every run), and
write the .ipynb. `make reproduce` runs this with RENAISSANCE_PROGRESS=0.
"""
from __future__ import annotations

import hashlib
import sys
from pathlib import Path

import jupytext
import nbformat
from nbclient import NotebookClient

WIDGET = "application/vnd.jupyter.widget-view+json"


def carry_ids(new: nbformat.NotebookNode, old: nbformat.NotebookNode | None) -> None:
    """Give ``new``'s cells the ids of ``old``'s: same source first, then same position, else a hash."""
    old_cells = list(old.cells) if old is not None else []
    by_source: dict[str, list[str]] = {}
    for c in old_cells:
        by_source.setdefault(c.source, []).append(c.id)
    ids: list[str | None] = [None] * len(new.cells)
    used: set[str] = set()
    for k, c in enumerate(new.cells):  # 1. unchanged cells keep their id, wherever they moved
        free = [i for i in by_source.get(c.source, []) if i not in used]
        if free:
            ids[k] = free[0]
            used.add(free[0])
    for k, c in enumerate(new.cells):  # 2. an edited cell keeps its place's id; 3. a new one gets a hash
        if ids[k] is None:
            if k < len(old_cells) and old_cells[k].id not in used:
                ids[k] = old_cells[k].id
            else:
                ids[k] = hashlib.sha1(f"{k}:{c.source}".encode()).hexdigest()[:8]
            used.add(ids[k])
    for c, i in zip(new.cells, ids):
        c.id = i


def clean(nb: nbformat.NotebookNode) -> None:
    nb.metadata.pop("widgets", None)
    for c in nb.cells:
        c.metadata.pop("execution", None)
        if c.cell_type == "code":
            c.outputs = [o for o in c.outputs if WIDGET not in o.get("data", {})]


def execute(script: Path) -> Path:
    ipynb = script.with_suffix(".ipynb")
    nb = jupytext.read(script)
    old = jupytext.read(ipynb) if ipynb.exists() else None
    carry_ids(nb, old)
    NotebookClient(nb, timeout=None, kernel_name="python3", record_timing=False,
                   resources={"metadata": {"path": str(script.parent)}}).execute()
    clean(nb)
    jupytext.write(nb, ipynb)
    return ipynb


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for arg in sys.argv[1:]:
        print(f"executed {execute(Path(arg))}")
