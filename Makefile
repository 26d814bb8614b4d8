# Two commands do all the set-up (see README.md):
#   make reproduce   execute every notebook in place (RENAISSANCE_SCALE=full unless set)
#   make test        every notebook under nbmake at smoke scale, the unit tests beside them
# Both create .venv/ from environment.lock when it is missing or older than the lock.

PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9]*.py))
SCALE  ?= $(or $(RENAISSANCE_SCALE),full)

.PHONY: reproduce test venv data mutate mutate-continue book browser-test

venv: $(STAMP)

# --no-deps: install exactly the locked set and nothing else; pip check proves it is complete.
$(STAMP): environment.lock pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --no-deps -r environment.lock
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	$(PY) -m pip check
	touch $@

data/mnist.npz: | $(STAMP)
	$(PY) -m renaissance.paper.mnist prepare

data: $(STAMP) data/mnist.npz

# The template (00) is a how-to, not a section of the paper: it runs at smoke scale, as it is
# committed, so that the paper's command never waits on training a pendulum.
reproduce: data
	@for nb in $(NOTEBOOKS); do \
	  scale=$(SCALE); case $$nb in notebooks/00_*) scale=smoke;; esac; \
	  echo "== $$nb (RENAISSANCE_SCALE=$$scale)"; \
	  RENAISSANCE_SCALE=$$scale RENAISSANCE_PROGRESS=0 $(PY) tools/execute_notebook.py $$nb || exit 1; \
	done

# Two workers (pytest-xdist): the notebooks in order in one (conftest.py), the unit tests
# beside them in the other. The notebooks come first so their chain starts at once.
test: data
	RENAISSANCE_SCALE=smoke RENAISSANCE_PROGRESS=0 $(PY) -m pytest -n 2 --dist loadgroup --nbmake --nbmake-timeout=1200 notebooks tests

# The book: the committed notebooks (never re-executed) and docs/ as one static site (docs/book.md).
book: $(STAMP)
	$(PY) tools/build_book.py _build/book

# The book in headless Chromium (Debian's chromium and chromium-driver): every page, image and link.
# Part of `make test`; this runs it alone.
browser-test: $(STAMP)
	$(PY) -m pytest tests/test_book.py

# Mutation testing of the core (mutmut 3; not in CI): docs/mutation.md gets each module's score and
# its survivors, each killed by a test or argued equivalent in tools/mutants_equivalent.txt.
# OMP_NUM_THREADS=1: mutmut forks each mutant's test run from a process that has run torch; with
# OpenMP's thread pool started, a forked child that calls torch waits forever on a lock the pool
# held (each such mutant was a timeout, counted as caught), so the parent never starts the pool.
mutate: $(STAMP)
	$(PY) -m pip install --quiet --no-deps -r tools/mutate.lock
	rm -rf mutants
	load=$$(cut -d' ' -f1 /proc/loadavg); start=$$(date +%s); OMP_NUM_THREADS=1 RENAISSANCE_PROGRESS=0 $(VENV)/bin/mutmut run; \
	  $(PY) tools/mutation_report.py $$(( $$(date +%s) - start )) $$load

# The same run continued where a stopped one left off (mutmut keeps each tested mutant's outcome in
# mutants/): the mutants not checked yet, then the report over all of them.
mutate-continue: $(STAMP)
	$(PY) -m pip install --quiet --no-deps -r tools/mutate.lock
	load=$$(cut -d' ' -f1 /proc/loadavg); start=$$(date +%s); OMP_NUM_THREADS=1 RENAISSANCE_PROGRESS=0 $(VENV)/bin/mutmut run; \
	  $(PY) tools/mutation_report.py $$(( $$(date +%s) - start )) $$load
