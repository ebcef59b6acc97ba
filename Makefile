# landvar: one entry point for set-up, tests and figures.
# `make test` and `make figures` create .venv if it is missing and install landvar into it.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: test figures lint format bench clean-venv

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --upgrade pip
	$(BIN)/python -m pip install -e ".[test]"
	touch $(STAMP)

## test: create the virtualenv if needed, install landvar with its test deps, run the whole suite
test: $(STAMP)
	$(BIN)/python -m pytest

## figures: regenerate every figure and claims.md with snakemake
figures: $(STAMP)
	$(BIN)/snakemake --cores all

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks

format: $(STAMP)
	$(BIN)/ruff format src tests benchmarks
	$(BIN)/ruff check --fix src tests benchmarks

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_routing.py

clean-venv:
	rm -rf $(VENV)
