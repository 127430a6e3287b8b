# AGCL developer commands. `make demo` sets everything up and runs the main job; `make test` runs the tests.
PY      ?= python3
VENV    ?= .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
EXAMPLE ?= examples/pogo_stick.agcl
DEMO    ?= runs/demo

.PHONY: setup demo test test-all lint schema lock wheel-check bench bench-gridworld clean

$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -c constraints.txt -e '.[test,ray,tensorboard]'
	touch $(STAMP)

setup: $(STAMP)

demo: setup
	$(BIN)/agclc compile $(EXAMPLE) -o $(DEMO)/plan.json --explain
	$(BIN)/agcl run $(DEMO)/plan.json --out $(DEMO) --budget 300000 --seed 0

test: setup
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -q -n 2 --timeout 900

test-all: setup
	$(BIN)/python -m pytest -q -n 2 -m '' --timeout 3600

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

# plan.json's and results.json's JSON Schemas, generated from their typed models (tests/agcl_dsl/plan/test_schema.py
# and tests/runtime/test_results_schema.py check that the shipped files are current), and docs/errors.md, the
# table of diagnostic codes generated from agcl_dsl/codes.py (tests/agcl_dsl/test_codes.py checks it)
schema: setup
	$(BIN)/python -m agcl_dsl.plan.schema > agcl_dsl/plan/plan.schema.json
	$(BIN)/python -m runtime.results_schema > runtime/schema/results.schema.json
	$(BIN)/python -m agcl_dsl.codes > docs/errors.md

# constraints.txt, the full lock: the dependency set resolved afresh in a scratch venv (torch held at the CPU
# build on disk), every extra included; its header comment is kept
LOCK_VENV ?= /tmp/agcl-lock-venv
lock:
	rm -rf $(LOCK_VENV) && $(PY) -m venv $(LOCK_VENV)
	$(LOCK_VENV)/bin/python -m pip install -q 'torch==2.13.0' '.[test,ray,tensorboard,bench]'
	{ grep '^#' constraints.txt; $(LOCK_VENV)/bin/python -m pip freeze --exclude agcl | sed 's/+cpu$$//'; } > constraints.txt.new
	mv constraints.txt.new constraints.txt

# the package as a user gets it: a wheel in a fresh venv, compiling and running outside the source tree
wheel-check:
	PY=$(PY) .ci/wheel-check

bench: setup
	$(BIN)/python -m pip install -q -c constraints.txt -e '.[bench]'
	$(BIN)/python bench/ltlf.py
	$(BIN)/python bench/search.py
	$(BIN)/python bench/throughput.py

# the paper's gridworld comparison (examples/experiments/gridworld.toml): time-to-threshold of every method
# over 5 seeds, written to runs/bench/gridworld; a subset: make bench-gridworld METHODS=agcl-graph,scratch
METHODS ?=
bench-gridworld: setup
	$(BIN)/agcl bench gridworld --workers 2 $(if $(METHODS),--methods $(METHODS))

clean:
	rm -rf $(VENV) runs .pytest_cache .hypothesis
