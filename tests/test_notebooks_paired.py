"""Each notebooks/*.py is paired with a committed, executed .ipynb holding the same cells and clean outputs."""
import ast
import json
import re
from pathlib import Path

import jupytext
import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("[0-9]*.py"))
#: what must never reach a committed output: this machine's paths, the C library's chatter, warnings
FORBIDDEN = [re.compile(p) for p in (r"/work/", r"/root/", r"/tmp/", r"/home/", r"site-packages", r"argv\[0\]=",
                                         r"pybullet build time", r"Warning:", r"Traceback")]


def test_there_are_notebooks():
    assert NOTEBOOKS


@pytest.mark.parametrize("script", NOTEBOOKS, ids=lambda p: p.name)
def test_script_and_notebook_agree(script):
    ipynb = script.with_suffix(".ipynb")
    assert ipynb.exists(), f"{ipynb.name} missing: run `make reproduce` (or tools/execute_notebook.py {script})"
    a = [c.source.strip() for c in jupytext.read(script).cells]
    b = [c.source.strip() for c in jupytext.read(ipynb).cells]
    assert a == b, f"{script.name} and {ipynb.name} drifted: run tools/execute_notebook.py {script}"


@pytest.mark.parametrize("script", NOTEBOOKS, ids=lambda p: p.name)
def test_committed_outputs_are_clean(script):
    nb = json.loads(script.with_suffix(".ipynb").read_text())
    assert "widgets" not in nb["metadata"], "widget state is stored: execute with tools/execute_notebook.py"
    for k, cell in enumerate(nb["cells"]):
        assert "execution" not in cell.get("metadata", {}), f"cell {k} stores execution timestamps"
        for out in cell.get("outputs", []):
            assert not (out["output_type"] == "stream" and out["name"] == "stderr"), \
                f"cell {k} wrote to stderr: {''.join(out['text'])[:200]!r}"
            assert "application/vnd.jupyter.widget-view+json" not in out.get("data", {}), f"cell {k} holds a widget"
            text = "".join(out.get("text", "")) + "".join(
                "".join(v) for m, v in out.get("data", {}).items() if m.startswith("text/"))
            for pattern in FORBIDDEN:
                assert not pattern.search(text), f"cell {k} output contains {pattern.pattern!r}: {text[:200]!r}"
    ids = [c["id"] for c in nb["cells"]]
    assert len(set(ids)) == len(ids), "duplicate cell ids"


def test_executor_keeps_cell_ids(tmp_path):
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
    from execute_notebook import carry_ids

    old = jupytext.reads("# %%\nx = 1\n\n# %%\ny = 2\n", fmt="py:percent")
    for c, i in zip(old.cells, ("aaaa1111", "bbbb2222")):
        c.id = i
    new = jupytext.reads("# %%\nz = 0\n\n# %%\nx = 1\n\n# %%\ny = 3\n", fmt="py:percent")
    carry_ids(new, old)
    ids = [c.id for c in new.cells]
    assert ids[1] == "aaaa1111"  # same source, same id, wherever it moved
    assert len(set(ids)) == 3
    again = jupytext.reads("# %%\nz = 0\n\n# %%\nx = 1\n\n# %%\ny = 3\n", fmt="py:percent")
    carry_ids(again, new)
    assert [c.id for c in again.cells] == ids  # a rerun changes no id


@pytest.mark.parametrize("script", NOTEBOOKS, ids=lambda p: p.name)
def test_committed_notebooks_stay_under_a_megabyte(script):
    size = script.with_suffix(".ipynb").stat().st_size
    assert size < 1_000_000, f"{script.with_suffix('.ipynb').name} is {size / 1e6:.2f} MB: shrink its figures or animations"


def test_the_committed_walker2d_animation_plays_in_html_export():
    import base64

    from nbconvert import HTMLExporter

    path = Path(__file__).resolve().parents[1] / "notebooks" / "03_walker2d.ipynb"
    html, _ = HTMLExporter().from_filename(str(path))
    images = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=\s]+)"', html)
    animated = [i for i in images if b"acTL" in base64.b64decode(i)]
    assert animated, "no animated PNG in the HTML export of 03_walker2d"
    assert "<IPython.core.display.Image object>" not in html


NUMBER = re.compile(r"(?<![\w.])[-−]?\d[\d,]*(?:\.\d+)?(?:k\b)?")


def numbers(text: str) -> list[str]:
    """The numbers a text states, as written ("1,000", "-2.5", "200k"); not digits inside names (Walker2d, 0s)."""
    return [m.group().rstrip(",") for m in NUMBER.finditer(text)
            if not re.match(r"[A-Za-z_]", text[m.end():m.end() + 1] or " ") or text[m.end() - 1] == "k"]


def value(token: str) -> float:
    t = token.replace("−", "-").replace(",", "")
    return float(t[:-1]) * 1000 if t.endswith("k") else float(t)


def shown(token: str, outputs: set[float]) -> bool:
    """Is the reading's number one that an output shows, as printed or rounded as the reading rounds it?"""
    v = value(token)
    digits = len(token.split(".")[1].rstrip("k")) if "." in token else 0
    step = 1000 if token.endswith("k") and "." not in token else 10 ** -digits
    return any(abs(v - o) <= step / 2 + 1e-9 or abs(v + o) <= step / 2 + 1e-9 and v != 0 for o in outputs)


def readings(nb: dict) -> list[str]:
    """The notebook's written readings: markdown cells that open with "**Reading"."""
    return ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown"
            and "".join(c["source"]).lstrip("# \n").startswith("**Reading")]


@pytest.mark.parametrize("script", NOTEBOOKS, ids=lambda p: p.name)
def test_every_number_in_a_reading_is_shown_by_an_output(script):
    """A number typed into a reading is a number that no cell computed: it goes stale unseen."""
    nb = json.loads(script.with_suffix(".ipynb").read_text())
    texts = []
    for cell in nb["cells"]:
        for out in cell.get("outputs", []):
            texts.append("".join(out.get("text", "")))
            texts += ["".join(v) for m, v in out.get("data", {}).items() if m.startswith("text/")]
    outputs = {value(t) for text in texts for t in numbers(text)}
    missing = sorted({t for r in readings(nb) for t in numbers(r) if not shown(t, outputs)}, key=value)
    assert not missing, f"{script.name}: its readings state {missing}, which no output shows: print them, or render the reading"


COUNT_LIKE = re.compile(r"every seed|all seeds|any seed|no seed|each seed|level with|\bin most\b|\bnever\b", re.I)


@pytest.mark.parametrize("script", NOTEBOOKS, ids=lambda p: p.name)
def test_no_reading_types_a_count_by_hand(script):
    """A count-like phrase ("in every seed", "level with", "never") typed into a reading is a count no
    cell made: it goes wrong unseen when seeds are added (03 once said "in every seed" of a 4 of 5).
    Generate it from the decisions (``claims.reading``) or print it and refer to the output."""
    nb = json.loads(script.with_suffix(".ipynb").read_text())
    found = sorted({m.group().lower() for r in readings(nb) for m in COUNT_LIKE.finditer(r)})
    assert not found, f"{script.name}: its readings type {found}: compute them, or generate the sentence"


#: The paper's notebooks hold narrative and calls only: their logic lives in ``renaissance.paper``
#: (``mnist_tables``, ``across``, ``oneshot_tables``, each section's cells module) and the generic
#: package, where it is tested and reused. The template (00) is the exception by design: its
#: variant family is the user's own env class, written in the notebook to be copied.
NARRATIVE_ONLY = tuple(p.stem for p in NOTEBOOKS if not p.stem.startswith("00_"))
LOGIC = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda, ast.For, ast.While)


def logic_in_cells(script: Path) -> list[str]:
    """Each definition or loop statement in a notebook's code cells, as "cell k: For"."""
    found = []
    for k, cell in enumerate(c for c in jupytext.read(script).cells if c.cell_type == "code"):
        code = "\n".join(line for line in cell.source.splitlines() if not line.lstrip().startswith(("%", "!")))
        found += [f"cell {k}: {type(n).__name__} (line {n.lineno})" for n in ast.walk(ast.parse(code)) if isinstance(n, LOGIC)]
    return found


@pytest.mark.parametrize("name", NARRATIVE_ONLY)
def test_cells_hold_narrative_and_calls(name):
    script = next(p for p in NOTEBOOKS if p.stem == name)
    assert not logic_in_cells(script), f"{name}: {logic_in_cells(script)} (move it into renaissance.paper)"


def test_the_narrative_check_sees_a_loop(tmp_path):
    script = tmp_path / "09_x.py"
    script.write_text("# %%\nx = [1]\n\n# %%\nfor v in x:\n    print(v)\n\n# %%\nf = lambda: 1\n")
    assert logic_in_cells(script) == ["cell 1: For (line 1)", "cell 2: Lambda (line 1)"]
