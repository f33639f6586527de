# make demo   : run the main job (reproduce Table 3 on the embedded synthetic month) in a fresh
#               venv; run again, it refreshes demo_output/
# make test   : run the test suite in the same venv (-rs: every skip says why)
# make results: regenerate experiments/results/ and the figures README.md quotes from them
# make bench: the scan benchmark (installs numba, a benchmark-only dependency, into
#             benchmarks/.deps; tables in benchmarks/results/). PY=... picks another python.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test venv clean bench bench-deps results

$(STAMP): requirements.lock pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.lock
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/govjax reproduce --table 3 --out demo_output --force
	@echo "govjax is in $(VENV)/bin: run '$(VENV)/bin/govjax --help', or 'source $(VENV)/bin/activate' once and then 'govjax --help'"

test: $(STAMP)
	$(PY) -m pytest -q -rs

results: $(STAMP)
	$(PY) experiments/make_results.py $(RESULTS_ARGS)

BENCH_DEPS := benchmarks/.deps
BENCH_STAMP := $(BENCH_DEPS)/.installed

$(BENCH_STAMP): benchmarks/requirements.txt $(STAMP)
	$(PY) -m pip install --quiet --no-deps --upgrade --target $(BENCH_DEPS) -r benchmarks/requirements.txt
	touch $(BENCH_STAMP)

bench-deps: $(BENCH_STAMP)

bench: $(BENCH_STAMP)
	PYTHONPATH=.:$(BENCH_DEPS) $(PY) benchmarks/bench_scan.py $(BENCH_ARGS)

clean:
	rm -rf $(VENV) demo_output .pytest_cache $(BENCH_DEPS)
