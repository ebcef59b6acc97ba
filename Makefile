# landvar: one entry point for set-up, tests and figures.
# `make test` and `make figures` create .venv if it is missing and install landvar into it.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: install test cluster-test figures timing lint format bench clean-venv

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --upgrade pip
	$(BIN)/python -m pip install -e ".[test,slurm]"
	touch $(STAMP)

## install: create the virtualenv if needed and install landvar with its test and slurm extras
install: $(STAMP)

## test: create the virtualenv if needed, install landvar with its test deps, run the whole suite
## on every core (pytest-xdist; --dist loadfile keeps each test file, and so its module-scoped
## fixtures, on one worker; TEST_WORKERS=0 runs it in this process; the 25 slowest tests are
## listed at the end: CI's time budget is spent there)
TEST_WORKERS ?= auto
test: $(STAMP)
	$(BIN)/python -m pytest -n $(TEST_WORKERS) --dist loadfile --durations=25

## cluster-test: bring up a one-node SLURM cluster on this machine (root; installs Debian's
## slurm-wlm), run the cluster tests through it, and stop it again (-s: the log shows the
## SLURM job ids and times the tests print)
cluster-test: $(STAMP)
	LANDVAR_CLUSTER_TESTS=1 $(BIN)/python -m pytest tests/cluster -m cluster -v -s

## figures: regenerate every figure and claims.md with snakemake
figures: $(STAMP)
	$(BIN)/snakemake --cores all

## timing: run the pipeline cold -- a new scratch directory holding only a copy of CONFIG, so
## empty results/ and logs/, and an empty NUMBA_CACHE_DIR -- with `snakemake --cores all`, then
## print its wall time (timed around snakemake) and, from the rules' benchmark files, the jobs,
## wall seconds and peak RSS per rule and the slowest jobs (benchmarks/pipeline_timing.py;
## `make timing CONFIG=tests/workflow/config/config.yaml` times the tiny test config;
## TIMING_DIR=dir keeps the run there instead of a new directory under $TMPDIR)
CONFIG ?= config/config.yaml
TIMING_DIR ?=
timing: $(STAMP)
	$(BIN)/python benchmarks/pipeline_timing.py --config $(CONFIG) $(if $(TIMING_DIR),--workdir $(TIMING_DIR))

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks
	$(BIN)/snakefmt --check Snakefile workflow/rules

format: $(STAMP)
	$(BIN)/ruff format src tests benchmarks
	$(BIN)/ruff check --fix src tests benchmarks
	$(BIN)/snakefmt Snakefile workflow/rules

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_routing.py
	$(BIN)/python benchmarks/bench_ocn.py

clean-venv:
	rm -rf $(VENV)
