# make run: the main job (all experiments, metrics and figures into out/).
# make test: the test suite. make sweep: a small robustness sweep (README: Robustness sweeps).
# All create .venv on first use.
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: setup run test bench sweep constraints clean

setup: $(STAMP)

# constraints.txt pins every package to the version the suite was run with
# (make constraints writes it from the tested venv).
$(STAMP): pyproject.toml constraints.txt
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -c constraints.txt -e '.[notebooks,test,dashboard]'
	touch $(STAMP)

run: setup
	$(PY) -m bh_drake run --out out

test: setup
	$(PY) -m pytest -q -n 2 --dist loadscope

bench: setup
	$(PY) -m bh_drake bench --out out/bench

# A small Monte Carlo sweep on a local Dask cluster (sweeps/smoke.yaml, under a
# minute on 2 cores); --resume: a second `make sweep` only rebuilds the report.
sweep: setup
	$(PY) -m bh_drake sweep sweeps/smoke.yaml --out out/sweep/smoke --workers 2 --resume

constraints:
	$(PY) -m pip freeze --all --exclude-editable | grep -v -E '^(pip)==' > constraints.txt

clean:
	rm -rf out .pytest_cache
