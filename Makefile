# The two commands of the README (and make docs). Each creates .venv and installs what it needs.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-test
DOCS := build/docs

.PHONY: demo test lint docs bench clean

# Reinstalled when the project or the C kernels change (the old build is removed first):
# boundfit with matplotlib (plot), the test tools (test) and Sphinx (docs).
$(STAMP): pyproject.toml setup.py $(wildcard src/boundfit/*/*.c src/boundfit/*/*.h)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	rm -f src/boundfit/*/_*.so
	$(PY) -m pip install --quiet -e '.[plot,test,docs]'
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/boundfit reproduce --out results

# The tests rerun on the numpy kernels (BOUNDFIT_PURE_NUMPY=1), the fallback of every user
# without a C compiler: the interval core's conformance and property tests and the estimation
# tests, less the slow ones (about 1.5 min on 2 processes, 3 min on one; the whole fast part
# takes over 10 min there, more than CI's budget; the path comparisons run both paths in the
# main run already).
NUMPY_TESTS := $(addprefix tests/test_,$(addsuffix .py,rounding itf1788 known_values tightness \
	containment feasible global_lsq example_3_1))

# Both runs share the tests out to TEST_PROCESSES processes (pytest-xdist; CI has 2 cores).
# The whole suite goes out a file at a time (--dist loadfile): a file's module fixtures (a
# LocalCluster, the quick reproduction) are made once and its tests run in their usual order.
# The numpy run is mostly tests/test_feasible.py, so its tests go out one at a time (load).
TEST_PROCESSES ?= 2

# Static checks and the API reference first (seconds), then the whole suite on the C kernels,
# then the tests above on the numpy kernels.
test: $(STAMP) lint docs
	$(PY) -m pytest -q -n $(TEST_PROCESSES) --dist loadfile
	BOUNDFIT_PURE_NUMPY=1 $(PY) -m pytest -q -n $(TEST_PROCESSES) --dist load -m "not slow" \
		$(NUMPY_TESTS)

lint: $(STAMP)
	$(PY) -m ruff check
	$(PY) -m mypy

# The API reference from the docstrings (docs/api), warnings as errors.
docs: $(STAMP)
	$(PY) -m sphinx -W --keep-going -q -b html -d $(DOCS)/doctrees docs/api $(DOCS)/html

bench: $(STAMP)
	$(PY) -m pip install --quiet -e '.[bench]'
	$(PY) benchmarks/bench_interval.py
	$(PY) benchmarks/bench_model.py
	$(PY) benchmarks/bench_vs_codac.py
	$(PY) benchmarks/bench_global.py

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache .hypothesis .mypy_cache .ruff_cache
