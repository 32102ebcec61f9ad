# gearfaultgen: `make dataset` builds the default dataset, `make test` runs the test suite.
# Both set themselves up (a .venv with the package and its extras) from a fresh clone.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
STAMP := $(VENV)/.installed
RECIPE ?= datasets/default.toml
OUT ?= datasets/default
JOBS ?= 2

.PHONY: install test test-fast test-lowered test-oldest dataset dataset-tiny bench lint figures golden-update leaderboard clean help

help:
	@echo "make dataset   build the default dataset ($(RECIPE) -> $(OUT))"
	@echo "make test      run the test suite"
	@echo "make test-lowered  the numeric tiers again with lowered numerics (as on an older CPU)"
	@echo "make test-oldest  the fast tests on Python 3.10, the oldest supported (without torch)"
	@echo "make bench     run the benchmarks (scripts/bench_*.py)"
	@echo "make figures   render the figures (scripts/reproduce_paper.py and others)"
	@echo "make lint      ruff"

install: $(STAMP)

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	$(PIP) install -q -c constraints.txt torch==2.13.0
	$(PIP) install -q -c constraints.txt -e ".[all,dev]"
	touch $(STAMP)

test: install
	$(PY) -m pytest -q tests
	$(PY) -m pytest -q --doctest-modules gearfaultgen

test-fast: install
	$(PY) -m pytest -q -m "not slow and not literature" tests

# The numeric tiers (unit, golden, literature) a second time as on an older CPU: last bits of floating-point
# results differ between CPUs, and every tolerance there must hold on any of them (tests/golden/test_golden.py
# gives the measured spreads, scripts/golden_spread.py measures them). scripts/run_lowered.py starts pytest with
# gearfaultgen's portable numerics (gearfaultgen.numerics: NumPy's SIMD dispatch at its x86-64-v2 baseline,
# OpenBLAS Nehalem kernels, glibc libm without AVX/FMA variants, numba for x86-64-v2) after checking that they took
# effect. Slow tests included: 181 CPU-s, 3 min 46 s wall on a shared 2-core AVX2 machine at load 4, about 2 min 40 s
# when it is idle (2026-12-22; numba compiles the kernel for x86-64-v2 once, then caches it).
test-lowered: install
	$(PY) scripts/run_lowered.py -q tests/unit tests/golden tests/literature

# The fast tests on the oldest Python that pyproject.toml allows (3.10), in their own venv without torch (no
# local CPU wheel of torch exists for it; the torch loader and baseline tests are then not collected). The
# golden tier is left out there: its reference outputs and tolerances belong to the main environment's NumPy
# and SciPy (3.10 gets older releases, which may change algorithms, not only last bits; the CPU's last bits
# are covered by `make test-lowered`).
OLDEST_PYTHON ?= $(shell for p in $${PYENV_ROOT:-$$HOME/.pyenv}/versions/3.10*/bin/python3.10 $$(command -v python3.10); do \
	"$$p" -c "import sys" >/dev/null 2>&1 && echo "$$p" && break; done)
OLDEST_VENV := .venv-py310
OLDEST_STAMP := $(OLDEST_VENV)/.installed

$(OLDEST_STAMP): pyproject.toml
	@if [ -z "$(OLDEST_PYTHON)" ]; then echo "make test-oldest: no python3.10 found (set OLDEST_PYTHON=/path/to/python3.10)" >&2; exit 1; fi
	$(OLDEST_PYTHON) -m venv $(OLDEST_VENV)
	$(OLDEST_VENV)/bin/python -m pip install -q --upgrade pip
	$(OLDEST_VENV)/bin/python -m pip install -q -e ".[dask,plot,fem,dev]"
	touch $(OLDEST_STAMP)

test-oldest: $(OLDEST_STAMP)
	$(OLDEST_VENV)/bin/python -c "import sys; assert sys.version_info[:2] == (3, 10), sys.version"
	$(OLDEST_VENV)/bin/python -m pytest -q -m "not slow and not literature" --ignore=tests/golden tests

dataset: install
	$(PY) -m gearfaultgen generate $(RECIPE) --out $(OUT) --jobs $(JOBS)

dataset-tiny: install
	$(PY) -m gearfaultgen generate datasets/tiny.toml --out datasets/tiny --jobs $(JOBS)

bench: install
	@set -e; found=0; for f in scripts/bench_*.py; do [ -e "$$f" ] || continue; found=1; echo "== $$f"; $(PY) $$f; done; \
	if [ $$found = 0 ]; then echo "make bench: no benchmarks are built yet (scripts/bench_*.py)" >&2; exit 1; fi

figures: install
	@set -e; found=0; for f in scripts/figures_*.py scripts/reproduce_paper.py; do [ -e "$$f" ] || continue; found=1; echo "== $$f"; $(PY) $$f; done; \
	if [ $$found = 0 ]; then echo "make figures: no figure scripts are built yet" >&2; exit 1; fi

golden-update: install
	$(PY) scripts/regen_golden.py

leaderboard: install
	$(PY) scripts/make_leaderboard.py

lint: install
	$(VENV)/bin/ruff check gearfaultgen tests scripts baselines

clean:
	rm -rf $(VENV) $(OLDEST_VENV) build *.egg-info .pytest_cache
