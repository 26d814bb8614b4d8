"""The package's layering (README, Layout): a module imports only from the layers below it, and the
environments stand apart. A new import that goes back up fails here, naming the module and what
it imports."""
import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "renaissance"

#: Bottom first. ``fusion`` is pure tensor math; ``policies`` adapts it to SB3; ``protocol`` and
#: ``population`` train; sweeps, summaries, renders and tasks use them; claims and the command
#: line come last.
LAYERS = (
    {"docfields", "mlp_layers"},
    {"fusion", "cache", "progress", "scale", "paper", "verdicts", "power", "training"},
    {"observations", "mnist_data", "figures"},
    {"mnist"},
    {"policies", "episodes"},
    {"population_policy", "population_sb3"},
    {"protocol", "population"},
    {"tasks", "summaries", "render", "executors", "checkpoints", "scheduler", "preflight", "runs"},
    {"sweep", "bench"},
    {"kinematics", "oneshot", "plots", "behaviour"},
    {"report"},
    {"section", "claim"},
    {"claims"},
    {"preregistration"},
    {"answer", "costs"},
    {"__main__"},
)
LEVEL = {m: i for i, layer in enumerate(LAYERS) for m in layer}


def package_imports(path: Path) -> set[str]:
    """The ``renaissance`` modules that ``path`` imports (relative or absolute, top-level or not)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level == 1 and path.parent == PACKAGE:
                found |= {node.module.split(".")[0]} if node.module else {a.name for a in node.names}
            elif node.level == 0 and (node.module or "").startswith("renaissance."):
                found.add(node.module.split(".")[1])
            elif node.level == 0 and node.module == "renaissance":
                found |= {a.name for a in node.names}
        elif isinstance(node, ast.Import):
            found |= {a.name.split(".")[1] for a in node.names if a.name.startswith("renaissance.")}
    return found - {path.stem}


def test_every_module_has_a_layer():
    modules = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__"}
    assert modules <= set(LEVEL), f"modules without a layer in tests/test_layers.py: {sorted(modules - set(LEVEL))}"


@pytest.mark.parametrize("module", sorted(LEVEL))
def test_no_import_goes_back_up(module):
    path = PACKAGE / f"{module}.py"
    up = {m for m in package_imports(path) - {"envs"} if LEVEL.get(m, len(LAYERS)) >= LEVEL[module]}
    assert not up, f"renaissance.{module} (layer {LEVEL[module]}) imports {sorted(up)} from its own layer or above"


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
