# One task runner. `make demo` and `make test` work on a fresh clone: each creates the
# local virtual environment .venv, installs the project into it, then runs its job.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
DEMO_SCENARIO := scenarios/reference.yaml

.PHONY: demo test venv lint bench clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/planner plan $(DEMO_SCENARIO) --out out/reference

test: $(STAMP)
	$(BIN)/python -m pytest -q

lint: $(STAMP)
	$(BIN)/ruff check planner tests benchmarks notebooks

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_dynamics.py
	$(BIN)/python benchmarks/bench_ocp.py
	$(BIN)/python benchmarks/bench_retime.py
	$(BIN)/python benchmarks/bench_latency.py
	$(BIN)/python benchmarks/bench_fatrop.py

clean:
	rm -rf $(VENV) out
