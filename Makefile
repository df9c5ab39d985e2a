# Two commands for a fresh machine with Python >= 3.11: `make run` and `make test`.
# The interpreter: `make PYTHON=...`, else the one tools/find-python picks (python3 if it
# is >= 3.11, else python3.13, python3.12 or python3.11).
PYTHON ?= $(shell sh tools/find-python)
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: setup run test test-all test-superlu format clean

$(STAMP): pyproject.toml
	@test -n "$(PYTHON)" || { echo "no Python >= 3.11 found; install python3 (>= 3.11) or set PYTHON=..."; exit 1; }
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "$(PYTHON) not found; set PYTHON=..."; exit 1; }
	$(PYTHON) -m venv $(VENV) || { rm -rf $(VENV); echo "$(PYTHON) -m venv failed: on Debian/Ubuntu install python3-venv (README)"; exit 1; }
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev]'
	@touch $(STAMP)

setup: $(STAMP)

run: $(STAMP)
	$(VENV)/bin/fefric run --out results/default

test: $(STAMP)
	$(VENV)/bin/ruff check fefric tests examples benchmarks docs
	$(VENV)/bin/ruff format --check fefric tests examples benchmarks docs
	OPENBLAS_NUM_THREADS=1 $(PY) -m pytest -n 2 -m "not slow" --durations=15

# the solver's tests where MKL is missing (ARM, macOS): a second venv without it, so that
# "auto" means SuperLU there
SUPERLU_VENV := .venv-superlu
SOLVER_TESTS := tests/test_solve_factorization.py tests/test_solve_schur.py \
	tests/test_contact_jacobian.py tests/test_solve_paths.py tests/test_paths_every_example.py \
	tests/test_newton_cases.py tests/test_newton_rate.py tests/test_fe_patch.py tests/test_run_resume.py

$(SUPERLU_VENV)/.installed: pyproject.toml
	@test -n "$(PYTHON)" || { echo "no Python >= 3.11 found"; exit 1; }
	$(PYTHON) -m venv $(SUPERLU_VENV)
	$(SUPERLU_VENV)/bin/python -m pip install -q --upgrade pip
	$(SUPERLU_VENV)/bin/python -m pip install -q -e '.[dev]'
	$(SUPERLU_VENV)/bin/python -m pip uninstall -q -y mkl
	$(SUPERLU_VENV)/bin/python -c "from fefric.solve.factorization import resolve_backend as r; assert r('auto') == 'superlu'"
	@touch $@

test-superlu: $(SUPERLU_VENV)/.installed
	OPENBLAS_NUM_THREADS=1 $(SUPERLU_VENV)/bin/python -m pytest -n 2 -m "not slow" $(SOLVER_TESTS)

test-all: $(STAMP)
	OPENBLAS_NUM_THREADS=1 $(PY) -m pytest -n 2

format: $(STAMP)
	$(VENV)/bin/ruff format fefric tests examples benchmarks docs
	$(VENV)/bin/ruff check --fix fefric tests examples benchmarks docs

clean:
	rm -rf $(VENV) $(SUPERLU_VENV) results .pytest_cache
