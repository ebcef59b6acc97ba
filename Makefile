# landvar: one entry point for set-up, tests and figures.
# `make test` and `make figures` create .venv if it is missing and install landvar into it.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: test cluster-test figures lint format bench clean-venv

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --upgrade pip
	$(BIN)/python -m pip install -e ".[test,slurm]"
	touch $(STAMP)

## test: create the virtualenv if needed, install landvar with its test deps, run the whole suite
test: $(STAMP)
	$(BIN)/python -m pytest

## cluster-test: bring up a one-node SLURM cluster on this machine (root; installs Debian's
## slurm-wlm), run the cluster tests through it, and stop it again (-s: the log shows the
## SLURM job ids and times the tests print)
cluster-test: $(STAMP)
	LANDVAR_CLUSTER_TESTS=1 $(BIN)/python -m pytest tests/cluster -m cluster -v -s

## figures: regenerate every figure and claims.md with snakemake
figures: $(STAMP)
	$(BIN)/snakemake --cores all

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
