# Entry points for a new user: `make demo`, `make test` and `make docs` (see README.md).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
OUT    ?= out

.PHONY: demo test docs lint format bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.demo-installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[full]'
	touch $@

$(VENV)/.test-installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@ $(VENV)/.demo-installed

$(VENV)/.docs-installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[docs]'
	touch $@ $(VENV)/.demo-installed

demo: $(VENV)/.demo-installed
	$(BIN)/loopmodes paper --out $(OUT)
	$(BIN)/loopmodes analyze sarrus --out $(OUT)/sarrus --no-animations > /dev/null
	$(BIN)/loopmodes analyze bennett --out $(OUT)/bennett --no-animations > /dev/null
	@echo
	@echo "Results are in $(OUT)/ (one folder per preset; start with $(OUT)/index.md;"
	@echo "two classic linkages through the general core: $(OUT)/sarrus/, $(OUT)/bennett/)."

test: $(VENV)/.test-installed
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/python -m mypy
	$(BIN)/python -m pytest

# The documentation site, offline, warnings as errors; its commands, notebook and
# pictures run during the build.
docs: $(VENV)/.docs-installed
	rm -rf docs/_build docs/_generated docs/generated
	$(BIN)/python -m sphinx -W --keep-going -b html docs docs/_build/html
	@echo
	@echo "The site is in docs/_build/html/ (open docs/_build/html/index.html)."

lint: $(VENV)/.test-installed
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

bench: $(VENV)/.demo-installed
	$(BIN)/python benchmarks/bench_solve.py
	$(BIN)/python benchmarks/bench_modes.py
	$(BIN)/python benchmarks/bench_sweep.py
	$(BIN)/python benchmarks/bench_certify.py
	$(BIN)/python benchmarks/bench_inside_modes.py
	$(BIN)/python benchmarks/bench_process_clock.py

clean:
	rm -rf $(VENV) $(OUT) build src/*.egg-info .pytest_cache .ruff_cache .mypy_cache \
		docs/_build docs/_generated docs/generated
