"""Each notebooks/*.py is paired with a .ipynb holding the same cells."""
from pathlib import Path

import jupytext
import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("[0-9]*.py"))


def test_there_are_notebooks():
    assert NOTEBOOKS


@pytest.mark.parametrize("script", NOTEBOOKS, ids=lambda p: p.name)
def test_script_and_notebook_agree(script):
    ipynb = script.with_suffix(".ipynb")
    assert ipynb.exists(), f"{ipynb.name} missing: run `jupytext --sync {script}`"
    a = [c.source.strip() for c in jupytext.read(script).cells]
    b = [c.source.strip() for c in jupytext.read(ipynb).cells]
    assert a == b, f"{script.name} and {ipynb.name} drifted: run `jupytext --sync {script}`"
