# Two commands for a fresh machine with Python 3.11: `make run` and `make test`.
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: setup run test lint format clean

$(STAMP): pyproject.toml
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "$(PYTHON) not found; set PYTHON=python3"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev,cluster]'
	@touch $(STAMP)

setup: $(STAMP)

run: $(STAMP)
	$(VENV)/bin/fefric run --out results/default

test: $(STAMP)
	$(VENV)/bin/ruff check fefric tests examples benchmarks
	$(VENV)/bin/ruff format --check fefric tests examples benchmarks
	OPENBLAS_NUM_THREADS=1 $(PY) -m pytest -n 2 -m "not slow" --durations=15

test-all: $(STAMP)
	OPENBLAS_NUM_THREADS=1 $(PY) -m pytest -n 2

format: $(STAMP)
	$(VENV)/bin/ruff format fefric tests examples benchmarks
	$(VENV)/bin/ruff check --fix fefric tests examples benchmarks

clean:
	rm -rf $(VENV) results .pytest_cache
