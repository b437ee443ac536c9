# Quick start:  make reproduce   (set up .venv, run the whole paper reproduction)
#               make test        (set up .venv, lint, run the test suite)
#               make docs        (the documentation site in site/)
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
JOBS   ?= 2

.PHONY: setup kernels reproduce report test test-fast test-slurm test-slurm-demo lint \
	format bench clean-results docs

setup: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,slurm]'
	touch $(STAMP)

# Optional: compile every numba kernel into numba's on-disk cache (about 20-40 s)
# so that the first jobs only load them; without it each kernel compiles on its
# first call and is cached then.
kernels: $(STAMP)
	$(BIN)/python -m delaystab kernels --build

reproduce: setup
	$(BIN)/snakemake -j$(JOBS)

report: setup
	$(BIN)/snakemake --report results/report.html

# the suite runs on $(JOBS) worker processes (pytest-xdist; CPU-bound: about 12 min
# on the 2-core machine, slow tests and tiny workflow runs included; the 25 slowest
# tests are listed at the end, to see where CI time goes)
test: setup lint
	MPLBACKEND=Agg $(BIN)/python -m pytest -n $(JOBS) --dist worksteal --durations=25

test-fast: setup
	MPLBACKEND=Agg $(BIN)/python -m pytest -m "not slow"

SMK := Snakefile $(wildcard workflow/rules/*.smk)

# Style (ruff, snakefmt) and the architecture (import-linter: the layers of the
# package and no import cycles; contracts in pyproject.toml).
lint: $(STAMP)
	$(BIN)/ruff check src tests scripts --output-format concise
	$(BIN)/ruff format --check src tests scripts
	$(BIN)/snakefmt --check $(SMK)
	$(BIN)/lint-imports --no-cache

format: $(STAMP)
	$(BIN)/ruff format src tests scripts
	$(BIN)/snakefmt $(SMK)

bench: setup
	$(BIN)/python -m delaystab bench

clean-results:
	rm -rf results .snakemake/incomplete

# The documentation site (mkdocs, Material, API pages from the docstrings, the
# tutorial rendered unexecuted) into site/; --strict: every warning is an error.
# Needs no network once the `docs` extra is installed.
DSTAMP := $(VENV)/.docs-installed

$(DSTAMP): $(STAMP) pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[docs]'
	touch $(DSTAMP)

docs: $(DSTAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

# End-to-end test on a real single-node SLURM (needs root and apt; see
# tests/cluster/README.md).
test-slurm: setup
	bash tests/cluster/run_slurm_test.sh

# Same harness against tests/cluster/demo/ (a self-contained smoke test).
test-slurm-demo: setup
	bash tests/cluster/run_slurm_test.sh --demo
