"""Under ``pytest -n`` (pytest-xdist, ``--dist loadgroup``) the notebooks run in one worker, in order:
06 reads the smoke results that 02-05 write, so they must not run beside or before it. The unit
tests spread over the other workers meanwhile."""
import pytest


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if item.path.suffix == ".ipynb":
            item.add_marker(pytest.mark.xdist_group("notebooks"))
