# One command sets everything up and runs the main job (make demo), one the tests (make test).
PYTHON ?= python3
VENV   ?= .venv
PY      = $(VENV)/bin/python
STAMP   = $(VENV)/.installed-dev

.PHONY: setup test test-fast lint demo bench clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $@

setup: $(STAMP)

lint: $(STAMP)
	$(PY) -m ruff check src tests bench
	$(PY) -m ruff format --check src tests bench

# the suite runs on every core (pytest-xdist); NPROC=1 runs it in one process
NPROC ?= auto

test: $(STAMP) lint
	$(PY) -m pytest -n $(NPROC)

test-fast: $(STAMP)
	$(PY) -m pytest -n $(NPROC) -m "not slow"

demo: $(STAMP)
	$(VENV)/bin/shearzone demo demo_out --force

bench: $(STAMP)
	$(PY) bench/run.py

clean:
	rm -rf $(VENV) demo_out bench/results .pytest_cache .ruff_cache src/*.egg-info
