"""Under ``make test`` (``pytest -n 2 --dist loadgroup``) the notebooks run in one worker, in order,
because 06 reads what 01-05 write (conftest.py). The grouping rests on two things that have each
silently failed: the conftest hook must run before xdist's own (``tryfirst``), and pytest 9.2
ignores the node id xdist rewrites to carry the group (pytest-xdist issue #1386; environment.lock
pins pytest 9.1.1). This runs the repository's conftest as a plugin over tiny notebooks and a unit
test, two workers, and reads where each ran."""
import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]


def test_the_notebooks_run_in_one_worker_in_order_beside_the_unit_tests(tmp_path):
    for k in range(4):
        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(f"x = {k}")])
        nbformat.write(nb, tmp_path / f"0{k}_nb.ipynb")
    (tmp_path / "test_unit.py").write_text("".join(f"def test_{k}():\n    pass\n\n\n" for k in range(6)))
    out = subprocess.run([sys.executable, "-m", "pytest", "-n", "2", "--dist", "loadgroup", "--nbmake", "-v",
                          "-p", "conftest", "-p", "no:cacheprovider", "--rootdir", str(tmp_path), str(tmp_path)],
                         cwd=tmp_path, env={**os.environ, "PYTHONPATH": str(ROOT)},
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    ran = re.findall(r"\[(gw\d)\] \[\s*\d+%\] PASSED (\S+)", out.stdout)
    notebooks = [(worker, node) for worker, node in ran if ".ipynb" in node]
    assert len(notebooks) == 4 and len(ran) == 10, out.stdout
    assert all(node.endswith("@notebooks") for _, node in notebooks), notebooks  # the group reached xdist
    assert len({worker for worker, _ in notebooks}) == 1, notebooks  # one worker for all of them
    assert [node.split("::")[0] for _, node in notebooks] == [f"0{k}_nb.ipynb" for k in range(4)]  # in order
