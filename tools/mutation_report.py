"""The mutation report of ``make mutate``: per module, the mutants mutmut made, those the tests of
its own module kill, and each survivor either argued equivalent (``tools/mutants_equivalent.txt``:
one ``name: why`` per line) or left unexplained. Writes ``docs/mutation.md``; exit status 1 while a
survivor is unexplained.

    .venv/bin/python tools/mutation_report.py [seconds [load]]   # the run's wall time; the load average before it
    .venv/bin/python tools/mutation_report.py --assembled "how"   # results of several runs: a sentence says which
"""
from __future__ import annotations

import re
import subprocess
import sys
from collections import Counter, defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EQUIVALENT = ROOT / "tools" / "mutants_equivalent.txt"
REPORT = ROOT / "docs" / "mutation.md"


def results() -> dict[str, str]:
    out = subprocess.run([str(ROOT / ".venv" / "bin" / "mutmut"), "results", "--all", "true"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    return dict(re.findall(r"^\s*(\S+__mutmut_\d+): (.+)$", out, flags=re.M))


def equivalent() -> dict[str, str]:
    if not EQUIVALENT.exists():
        return {}
    rows = [line.split(": ", 1) for line in EQUIVALENT.read_text().splitlines() if line.strip() and not line.startswith("#")]
    return {name.strip(): why.strip() for name, why in rows}


def beside(load: str | None, end: float) -> str:
    """What ran beside the run, from the 1-minute load average taken just before it started (each
    busy core adds about 1) and at its end (``end``, when the report is written): a timing beside
    other work is slower than an idle machine's."""
    if load is None:
        return "what ran beside it was not recorded"
    start = float(load)
    if start < 0.5 and end < 2.5:  # the run's own two workers make about 2
        return f"idle beside it: load {start:.2f} at the start, {end:.2f} at the end"
    return f"beside other work for at least part of it, so slower than on an idle machine: load {start:.2f} " \
           f"at the start, {end:.2f} at the end"


def main(argv: list[str]) -> int:
    end_load = float(Path("/proc/loadavg").read_text().split()[0])
    found, argued = results(), equivalent()
    by_module: dict[str, Counter] = defaultdict(Counter)
    unexplained = []
    for name, status in sorted(found.items()):
        module = name.split(".x")[0].removeprefix("renaissance.")  # "analysis.stat_tests"
        by_module[module][status] += 1
        if status == "survived":
            if name in argued:
                by_module[module]["equivalent"] += 1
            else:
                unexplained.append(name)
    lines = ["# Mutation testing", "",
             "`make mutate` runs mutmut 3 over the core, each mutant against the tests of its module "
             "(`[tool.mutmut]` in pyproject.toml); not in CI. The score is killed over mutants less those "
             "argued equivalent (`tools/mutants_equivalent.txt`: a mutant no test can kill because it "
             "computes the same thing). mutmut forks each mutant's test run; `make mutate` sets "
             "`OMP_NUM_THREADS=1`, because a child forked from a process whose OpenMP thread pool torch has "
             "started waits forever on the first torch call, and mutmut counts such a hang as a timeout, "
             "that is as caught (the partial runs before 2026-12-24 did not set it: their timeouts, 140 in "
             "the last, were at least in part such hangs, and their scores are too high by as much).", ""]
    if len(argv) > 2 and argv[1] == "--assembled":  # results put together from more than one run: say how
        lines += [argv[2], ""]
    elif len(argv) > 1:
        unchecked = sum(1 for v in found.values() if v == "not checked")
        stopped = (f", and was stopped before its end ({unchecked} mutants not checked; `make mutate-continue` "
                   "tests them and keeps the rest)") if unchecked else ""
        lines += [f"The last run took {float(argv[1]) / 60:.0f} minutes on this machine's two cores "
                  f"({beside(argv[2] if len(argv) > 2 else None, end_load)}){stopped}.", ""]
    lines += ["The score counts the mutants tested; a run stopped early leaves the rest *not checked* (their own column).", "",
              "| module | mutants | not checked | killed (or timed out) | survived | of which argued equivalent | unexplained | score |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for module, c in sorted(by_module.items()):
        total = sum(v for k, v in c.items() if k != "equivalent")
        unchecked = c["not checked"]
        killed = c["killed"] + c["timeout"]  # a mutant whose tests run far past their time is caught (mutmut counts it so)
        live = c["survived"] - c["equivalent"]
        tested = total - unchecked
        score = f"{killed / (tested - c['equivalent']):.0%}" if tested > c["equivalent"] else "—"
        lines.append(f"| {module} | {total} | {unchecked} | {killed} | {c['survived']} | {c['equivalent']} | {live} | {score} |")
    import tomllib

    configured = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["mutmut"]["only_mutate"]
    missing = [m for m in (".".join(Path(f).with_suffix("").parts[1:]) for f in configured) if m not in by_module]
    if missing:
        lines += ["", f"Configured but not in this run's results (not yet mutation-tested): {', '.join(missing)}."]
    others = sorted({s for c in by_module.values() for s in c} - {"killed", "survived", "equivalent"})
    if others:
        lines += ["", "Other outcomes (timeouts, suspicious, not checked): " + ", ".join(
            f"{s} {sum(c[s] for c in by_module.values())}" for s in others) + "."]
    lines += ["", "## Survivors argued equivalent", ""]
    lines += [f"- `{n}`: {argued[n]}" for n in sorted(argued) if found.get(n) == "survived"] or ["- none"]
    lines += ["", "## Survivors unexplained", ""]
    lines += [f"- `{n}`" for n in unexplained] or ["- none"]
    REPORT.parent.mkdir(exist_ok=True)
    REPORT.write_text("\n".join(lines) + "\n")
    print("\n".join(lines[:14 + len(by_module)]))
    return 1 if unexplained else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
