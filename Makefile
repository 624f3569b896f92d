# The two commands of the README. Each creates .venv and installs what it needs.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-test

.PHONY: demo test bench clean

# Reinstalled when the project or the C kernels change (the old build is removed first).
$(STAMP): pyproject.toml $(wildcard src/boundfit/*/*.c src/boundfit/*/*.h)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	rm -f src/boundfit/*/_*.so
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/boundfit reproduce --out results

test: $(STAMP)
	$(PY) -m pytest -q

bench: $(STAMP)
	$(PY) -m pip install --quiet -e '.[bench]'
	$(PY) benchmarks/bench_interval.py
	$(PY) benchmarks/bench_model.py
	$(PY) benchmarks/bench_vs_codac.py
	$(PY) benchmarks/bench_global.py

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache .hypothesis
