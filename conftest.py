"""Under ``pytest -n`` (pytest-xdist, ``--dist loadgroup``) the notebooks run in one worker, in order:
06 reads the smoke results that 02-05 write, so they must not run beside or before it. The unit
tests spread over the other workers meanwhile."""
import pytest


# tryfirst: xdist's worker reads the group marks in its own pytest_collection_modifyitems, which
# otherwise runs before this one and finds none (the notebooks then ran on both workers at once)
@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if item.path.suffix == ".ipynb":
            item.add_marker(pytest.mark.xdist_group("notebooks"))


# Under mutation testing (make mutate: mutmut sets MUTANT_UNDER_TEST) the property-based tests draw
# fewer examples: each mutant reruns them, and a mutant that breaks a property breaks it at once.
import os  # noqa: E402

from hypothesis import Phase, settings  # noqa: E402

settings.register_profile("suite", max_examples=40, deadline=None)
# no shrinking under mutation: a mutant only has to fail, and shrinking its failure (a shape error in
# every example, say) can outlast mutmut's CPU limit, which then reports a timeout, not a kill
settings.register_profile("mutation", max_examples=8, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate])
settings.load_profile("mutation" if os.environ.get("MUTANT_UNDER_TEST") else "suite")


# No test may skip (issue 53): every result a test reads is committed or made by the suite, so a skip
# would hide a missing file or package behind a green run. A skip is reported as a failure.
@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):
    report = (yield).get_result()
    if report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else report.longrepr
        report.outcome = "failed"
        report.longrepr = f"{item.nodeid} skipped ({reason}); the suite runs every test on a fresh clone"
