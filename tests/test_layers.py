"""The package's layering, as the README states it (README, "Layout"): the block under "Layers"
lists the modules bottom first, a line per layer, and a module imports only from the lines above
its own. Lines of ``paper.*`` modules are the paper's wing, ``renaissance/paper/``: no generic
module imports any of it. The environments stand apart. A new import that breaks one of these
fails here, naming the module and what it imports; a module the README does not place fails too."""
import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "renaissance"
WING = "paper"


def readme_layers() -> list[list[str]]:
    """The README's "Layers" block: one list of module names per line, bottom first."""
    text = (ROOT / "README.md").read_text()
    match = re.search(r"<!-- layers: bottom first -->\n```text\n(.*?)\n```", text, flags=re.S)
    assert match, "README.md has no layers block (<!-- layers: bottom first --> then a ```text block)"
    return [line.split(":", 1)[1].split() for line in match.group(1).splitlines() if ":" in line]


LAYERS = readme_layers()
LEVEL = {m: i for i, layer in enumerate(LAYERS) for m in layer}


def module_name(path: Path) -> str:
    return ".".join(path.relative_to(PACKAGE).with_suffix("").parts)


MODULES = {module_name(p): p for p in PACKAGE.rglob("*.py")
           if "envs" not in p.relative_to(PACKAGE).parts and p.name != "__init__.py"}


def package_imports(path: Path) -> set[str]:
    return imports_of(path.read_text(), module_name(path))


def imports_of(source: str, module: str) -> set[str]:
    """The ``renaissance`` modules that ``source``, module ``module`` of the package, imports
    (relative or absolute, top-level or inside a function), as dotted names under the package
    ("sweep", "paper.claims"; "paper" for the wing's ``__init__``)."""
    here = module.split(".")[:-1]
    found: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[:len(here) - node.level + 1]
            elif (node.module or "").split(".")[0] == "renaissance":
                base = []
            else:
                continue
            parts = base + [p for p in (node.module or "").split(".") if p]
            if parts[:1] == ["renaissance"]:
                parts = parts[1:]
            if parts:
                found.add(".".join(parts))
            found |= {".".join(parts + [a.name]) for a in node.names if ".".join(parts + [a.name]) in {*MODULES, WING}}
        elif isinstance(node, ast.Import):
            found |= {a.name.split(".", 1)[1] for a in node.names if a.name.startswith("renaissance.")}
    found = {f for f in found if f.split(".")[0] != "envs"}
    return found - {module}


def test_the_readme_places_every_module_once():
    placed = [m for layer in LAYERS for m in layer]
    assert len(placed) == len(set(placed)), f"placed twice in README.md: {sorted({m for m in placed if placed.count(m) > 1})}"
    assert set(MODULES) == set(placed), (f"modules without a layer in README.md: {sorted(set(MODULES) - set(placed))}; "
                                         f"layers naming no module: {sorted(set(placed) - set(MODULES))}")


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_import_goes_back_up(module):
    imported = {m for m in package_imports(MODULES[module]) if m in MODULES}
    up = {m for m in imported if LEVEL.get(m, len(LAYERS)) >= LEVEL.get(module, -1)}
    assert not up, f"renaissance.{module} (layer {LEVEL.get(module)}) imports {sorted(up)} from its own layer or above"


@pytest.mark.parametrize("module", sorted(m for m in MODULES if not m.startswith(WING + ".") and m != "__main__"))
def test_no_generic_module_imports_the_paper(module):
    wing = {m for m in package_imports(MODULES[module]) if m == WING or m.startswith(WING + ".")}
    assert not wing, f"renaissance.{module} is generic and imports the paper's wing: {sorted(wing)}"


def test_the_wing_sits_above_every_generic_module_but_the_command_line():
    generic = [LEVEL[m] for m in MODULES if not m.startswith(WING + ".") and m != "__main__"]
    wing = [LEVEL[m] for m in MODULES if m.startswith(WING + ".")]
    assert max(generic) < min(wing) and LEVEL["__main__"] > max(wing)


def test_the_checker_sees_an_import_of_the_wing():
    """The check above is only as good as ``package_imports``: every spelling of an import of the wing is seen."""
    spellings = ["from .paper import claims", "from . import paper", "from renaissance.paper.claims import score",
                 "import renaissance.paper.configs", "def f():\n    from renaissance import paper"]
    for text in spellings:
        assert any(m == WING or m.startswith(WING + ".") for m in imports_of(text, "section")), text


def test_the_environments_stand_apart():
    for path in (PACKAGE / "envs").glob("*.py"):
        outside = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level >= 2:
                outside.add(node.module or ".")
            if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("renaissance.") \
                    and not node.module.startswith("renaissance.envs"):
                outside.add(node.module)
        assert not outside, f"{path.name} imports {sorted(outside)} from outside renaissance.envs"
