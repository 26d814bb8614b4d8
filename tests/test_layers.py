"""The package's architecture, as ``docs/layout.md`` states it: folders by concept, its layers
block lists them bottom first, and a module imports only from its own folder or the
folders below (``fusion`` <- ``rl`` <- ``sweeps`` <- ``analysis`` <- ``paper`` <- ``__main__``).
Inside a folder the imports form no cycle. The environments (``envs/``) stand apart. And every
import names the module that defines what it imports (no name reached through a re-export), in
the package, the tests, the tools and the notebooks. A new import that breaks one of these fails
here, naming the module and what it imports; a module in no folder the page names fails too."""
import ast
import json
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "renaissance"
APART = "envs"


LAYOUT = ROOT / "docs" / "layout.md"


def layout_layers() -> list[str]:
    """``docs/layout.md``'s layers block: the folders (and ``__main__``), bottom first."""
    text = LAYOUT.read_text()
    match = re.search(r"<!-- layers: bottom first -->\n```text\n(.*?)\n```", text, flags=re.S)
    assert match, "docs/layout.md has no layers block (<!-- layers: bottom first --> then a ```text block)"
    return [line.split(":", 1)[1].split()[0].rstrip("/") for line in match.group(1).splitlines() if ":" in line]


LAYERS = layout_layers()
LEVEL = {folder: i for i, folder in enumerate(LAYERS)}


def module_name(path: Path) -> str:
    """``renaissance/sweeps/jobs.py`` -> ``sweeps.jobs``; a package's ``__init__`` is the package."""
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in PACKAGE.rglob("*.py") if p.relative_to(PACKAGE).parts[0] != APART
           and p != PACKAGE / "__init__.py"}


def folder_of(module: str) -> str:
    return module.split(".")[0]


def imports_of(source: str, module: str, is_package: bool = False) -> set[str]:
    """The ``renaissance`` modules that ``source`` (module ``module`` of the package) imports,
    relative or absolute, top-level or inside a function, as dotted names under the package
    ("sweeps.jobs"; "paper" for the wing's ``__init__``)."""
    here = module.split(".") if is_package else module.split(".")[:-1]
    found: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                parts = here[:len(here) - node.level + 1] + [p for p in (node.module or "").split(".") if p]
            elif (node.module or "").split(".")[0] == "renaissance":
                parts = (node.module or "").split(".")[1:]
            else:
                continue
            if parts:
                found.add(".".join(parts))
            found |= {".".join(parts + [a.name]) for a in node.names if ".".join(parts + [a.name]) in MODULES}
        elif isinstance(node, ast.Import):
            found |= {a.name.split(".", 1)[1] for a in node.names if a.name.startswith("renaissance.")}
    return {f for f in found if folder_of(f) != APART} - {module}


def package_imports(module: str) -> set[str]:
    path = MODULES[module]
    return imports_of(path.read_text(), module, path.name == "__init__.py")


def test_the_readme_places_every_folder_once():
    assert len(LAYERS) == len(set(LAYERS)), f"placed twice in docs/layout.md: {LAYERS}"
    folders = {folder_of(m) for m in MODULES}
    assert folders == set(LAYERS), (f"folders without a layer in docs/layout.md: {sorted(folders - set(LAYERS))}; "
                                    f"layers naming no folder: {sorted(set(LAYERS) - folders)}")


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_import_goes_back_up(module):
    up = {m for m in package_imports(module) if LEVEL[folder_of(m)] > LEVEL[folder_of(module)]}
    assert not up, f"renaissance.{module} (folder {folder_of(module)}) imports {sorted(up)} from a folder above its own"


@pytest.mark.parametrize("folder", [f for f in LAYERS if f != "__main__"])
def test_no_cycle_inside_a_folder(folder):
    inside = {m: {i for i in package_imports(m) if folder_of(i) == folder and i in MODULES}
              for m in MODULES if folder_of(m) == folder}
    inside = {m: deps - ({folder} if m != folder else set()) - ({m}) for m, deps in inside.items()}
    inside.pop(folder, None)  # the folder's __init__ may name its modules; they never import it back
    order, state = [], {}

    def visit(m, path):
        if state.get(m) == "done":
            return
        assert state.get(m) != "open", f"an import cycle in {folder}/: {' -> '.join(path + [m])}"
        state[m] = "open"
        for d in sorted(inside.get(m, ())):
            visit(d, path + [m])
        state[m] = "done"
        order.append(m)

    for m in sorted(inside):
        visit(m, [])


def test_the_checker_sees_every_spelling_of_an_import():
    """The checks above are only as good as ``imports_of``: every spelling is seen."""
    spellings = {"from renaissance.paper import claims": "paper.claims", "from renaissance import paper": "paper",
                 "from renaissance.paper.claims import score": "paper.claims", "import renaissance.paper.configs": "paper.configs",
                 "def f():\n    from renaissance.sweeps import jobs": "sweeps.jobs", "from ..sweeps import jobs": "sweeps.jobs",
                 "from .jobs import Job": "sweeps.jobs"}
    for text, expected in spellings.items():
        assert expected in imports_of(text, "sweeps.units"), text
    assert folder_of("analysis.section") == "analysis" and LEVEL["paper"] > LEVEL["analysis"] > LEVEL["fusion"]


def test_the_environments_stand_apart():
    for path in (PACKAGE / APART).glob("*.py"):
        outside = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level >= 2:
                outside.add(node.module or ".")
            if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("renaissance.") \
                    and not node.module.startswith("renaissance.envs"):
                outside.add(node.module)
        assert not outside, f"{path.name} imports {sorted(outside)} from outside renaissance.envs"


# --- every import from a name's home ---------------------------------------------------------

def source_of(dotted: str) -> Path | None:
    """The file of ``renaissance.x.y`` (a module, or a package's ``__init__``), or None."""
    p = ROOT / Path(*dotted.split("."))
    return p / "__init__.py" if (p / "__init__.py").exists() else p.with_suffix(".py") if p.with_suffix(".py").exists() else None


_DEFINED: dict[str, set[str]] = {}


def defined_in(dotted: str) -> set[str]:
    """The names module ``dotted`` defines itself (def, class, assignment at the top), its
    submodules if it is a package, and a package's ``__all__`` (``renaissance.fusion`` offers
    ``align`` and ``fuse`` there, the README's three lines); never a name it only imports."""
    if dotted not in _DEFINED:
        path = source_of(dotted)
        tree = ast.parse(path.read_text())
        names: set[str] = set()
        for top in tree.body:
            for node in ast.walk(top) if isinstance(top, (ast.If, ast.Try, ast.With)) else [top]:
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                    names.add(node.name)
                elif isinstance(node, (ast.Assign, ast.AnnAssign, ast.AugAssign)):
                    for target in node.targets if isinstance(node, ast.Assign) else [node.target]:
                        names |= {n.id for n in ast.walk(target) if isinstance(n, ast.Name)}
                        if isinstance(target, ast.Name) and target.id == "__all__":
                            names |= set(ast.literal_eval(node.value))
        if path.name == "__init__.py":
            names |= {p.stem for p in path.parent.iterdir() if p.suffix == ".py" and p.stem != "__init__"}
            names |= {p.name for p in path.parent.iterdir() if (p / "__init__.py").exists()}
        _DEFINED[dotted] = names
    return _DEFINED[dotted]


def not_from_home(source: str, module: str = "", is_package: bool = False) -> list[str]:
    """Each ``from renaissance.x import n`` whose ``n`` module ``x`` does not define, and each
    ``x.n`` of a module imported as ``x`` that ``x`` does not define (a re-export or a typo)."""
    tree = ast.parse(source)
    here = module.split(".") if is_package else module.split(".")[:-1]
    aliases: dict[str, str] = {}
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            absolute = node.module or ""
            if node.level:
                absolute = ".".join(["renaissance", *here[:len(here) - node.level + 1], *([node.module] if node.module else [])])
            if not absolute.startswith("renaissance") or source_of(absolute) is None:
                continue
            for a in node.names:
                if a.name == "*":
                    bad.append(f"line {node.lineno}: from {absolute} import *")
                elif source_of(f"{absolute}.{a.name}") is not None:
                    aliases[a.asname or a.name] = f"{absolute}.{a.name}"
                elif a.name not in defined_in(absolute):
                    bad.append(f"line {node.lineno}: {a.name} from {absolute}, which does not define it")
        elif isinstance(node, ast.Import):
            aliases |= {a.asname: a.name for a in node.names if a.name.startswith("renaissance") and a.asname}
    # a name rebound in the file (a parameter, a loop variable) is not the module it shadows
    rebound = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store)}
    rebound |= {n.arg for n in ast.walk(tree) if isinstance(n, ast.arg)}
    imported_modules = {a.asname or a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases \
                and node.value.id not in rebound:
            home = aliases[node.value.id]
            if source_of(f"{home}.{node.attr}") is None and node.attr not in defined_in(home) \
                    and node.attr not in imported_modules | {"os", "sys", "time", "torch", "np", "subprocess"}:
                bad.append(f"line {node.lineno}: {node.value.id}.{node.attr}, which {home} does not define")
    return bad


def python_sources() -> list[tuple[str, str, str, bool]]:
    """(where, source, module, is_package) for every tracked Python file, notebook and the README's
    and docs' Python blocks (what a reader copies)."""
    files = subprocess.run(["git", "ls-files", "--", "renaissance", "tests", "tools", "notebooks", "conftest.py"],
                           cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    out = []
    for name in files:
        path = ROOT / name
        if path.suffix == ".py" and path.exists():
            module = module_name(path) if name.startswith("renaissance/") else ""
            out.append((name, path.read_text(), module, path.name == "__init__.py"))
        elif path.suffix == ".ipynb" and path.exists():
            cells = [c for c in json.loads(path.read_text())["cells"] if c["cell_type"] == "code"]
            code = "\n".join("".join(c["source"]) for c in cells if not "".join(c["source"]).lstrip().startswith(("%", "!")))
            out.append((name, code, "", False))
    for doc in ["README.md", *sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "docs").glob("*.md"))]:
        blocks = re.findall(r"```python\n(.*?)```", (ROOT / doc).read_text(), flags=re.S)
        out += [(f"{doc} python block {k}", block, "", False) for k, block in enumerate(blocks)]
    return out


SOURCES = python_sources()


@pytest.mark.parametrize("where, source, module, is_package", SOURCES, ids=[s[0] for s in SOURCES])
def test_every_import_names_the_module_that_defines_it(where, source, module, is_package):
    bad = not_from_home(source, module, is_package)
    assert not bad, f"{where}: " + "; ".join(bad)


def test_the_home_check_sees_a_re_export():
    """A name a module only imports is not from its home, however it is reached."""
    assert not_from_home("from renaissance.sweeps.sweep import Job")  # sweep imports Job from jobs
    assert not_from_home("from renaissance.sweeps import sweep\nsweep.Job")
    assert not not_from_home("from renaissance.sweeps.jobs import Job\nfrom renaissance.sweeps import jobs\njobs.sweep_dir")
    assert not not_from_home("from renaissance.fusion import align, fuse")  # the package's __all__
    assert not_from_home("from renaissance.fusion import neurons_moved")  # defined in fusion.transport, not offered


# --- sizes ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")), ids=lambda p: p.relative_to(PACKAGE).as_posix())
def test_a_long_module_says_why_and_no_class_passes_150_lines(path):
    """A module past 300 lines says why it is one module (a "Length:" paragraph in its docstring),
    none passes 400 (split it along its seams), and no class passes 150."""
    source = path.read_text()
    lines = len(source.splitlines())
    tree = ast.parse(source)
    assert lines <= 400, f"{path.name}: {lines} lines; split it along its seams"
    if lines > 300:
        assert "Length:" in (ast.get_docstring(tree) or ""), f"{path.name}: {lines} lines and no 'Length:' reason in its docstring"
    long = [(n.name, n.end_lineno - n.lineno + 1) for n in ast.walk(tree)
            if isinstance(n, ast.ClassDef) and n.end_lineno - n.lineno + 1 > 150]
    assert not long, f"{path.name}: classes over 150 lines: {long}"
