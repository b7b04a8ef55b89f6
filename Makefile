# Two commands for a fresh machine: `make demo` and `make test`.
# The environment is built from requirements.lock with the system's Python;
# nothing downloads an interpreter (UV_PYTHON_DOWNLOADS=never).
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
UV     := UV_PYTHON_DOWNLOADS=never $(BIN)/uv
export MUJOCO_GL ?= egl
export RAY_USAGE_STATS_ENABLED := 0

.PHONY: venv test lint typecheck pytest demo bench-env clean

venv: $(VENV)/.installed

$(VENV)/.installed: requirements.lock pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check uv==0.13.14
	$(UV) pip install --quiet --compile-bytecode --python $(BIN)/python -r requirements.lock
	$(UV) pip install --quiet --python $(BIN)/python --no-deps -e .
	touch $@

bench-env: venv
	$(UV) pip install --quiet --python $(BIN)/python -r requirements-bench.lock

lint: venv
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

typecheck: venv
	$(BIN)/mypy

pytest: venv
	$(BIN)/pytest

test: lint typecheck pytest

demo: venv
	$(BIN)/python -m dofscout.demo

clean:
	rm -rf $(VENV) runs .mypy_cache .pytest_cache .ruff_cache
