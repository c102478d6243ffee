# One command sets everything up and runs the main job (make demo), one the tests (make test).
PYTHON ?= python3
VENV   ?= .venv
PY      = $(VENV)/bin/python
STAMP   = $(VENV)/.installed-dev

.PHONY: setup test test-slow test-all lint demo bench clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $@

setup: $(STAMP)

lint: $(STAMP)
	$(PY) -m ruff check src tests bench
	$(PY) -m ruff format --check src tests bench

# the suites run on every core (pytest-xdist); NPROC=1 runs them in one process.
# make test: ruff and every test not marked slow (1.5-4 minutes here: 3m12-3m47 in the
# fresh-clone runs of 2026-12-24); make test-slow: the tests marked slow (over about 5 s
# each); make test-all: both. CI runs make test, then test-slow.
NPROC ?= auto

test: $(STAMP) lint
	$(PY) -m pytest -n $(NPROC) -m "not slow"

test-slow: $(STAMP)
	$(PY) -m pytest -n $(NPROC) -m slow

test-all: $(STAMP) lint
	$(PY) -m pytest -n $(NPROC)

demo: $(STAMP)
	$(VENV)/bin/shearzone demo demo_out --force

bench: $(STAMP)
	$(PY) bench/run.py

clean:
	rm -rf $(VENV) demo_out bench/results .pytest_cache .ruff_cache src/*.egg-info
