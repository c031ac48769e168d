# make run: the main job (all experiments, metrics and figures into out/).
# make test: the test suite. make sweep: a small robustness sweep (docs/sweeps.md).
# All create .venv on first use.
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: setup run test bench sweep docs docs-check constraints clean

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

# No test depends on the host's speed (the hardware path's claims run in lockstep,
# tests/test_lockstep.py), so the whole suite shares both cores.
test: setup
	$(PY) -m pytest -q -n 2 --dist loadscope

bench: setup
	$(PY) -m bh_drake bench --out out/bench

# A small Monte Carlo sweep on a local Dask cluster (sweeps/smoke.yaml, under a
# minute on 2 cores); --resume: a second `make sweep` only rebuilds the report.
sweep: setup
	$(PY) -m bh_drake sweep sweeps/smoke.yaml --out out/sweep/smoke --workers 2 --resume

# make docs: the run README shows (bh-drake run and the joint studies), its numbers into
# docs/results.json and its figures into docs/, then README's generated blocks and
# docs/config.md. make docs-check: the same runs, compared with docs/results.json (CI).
DOCS_RUNS = $(PY) -m bh_drake run --out $(1) --quiet && \
	$(PY) -m bh_drake joints --out $(1)/studies --set "joints.studies=[envelope,gains]" --quiet

docs: setup
	$(call DOCS_RUNS,out/docs)
	$(PY) -m bh_drake.docs collect out/docs
	$(PY) -m bh_drake.docs render

docs-check: setup
	$(call DOCS_RUNS,out/docs-check)
	$(PY) -m bh_drake.docs collect out/docs-check --check
	$(PY) -m bh_drake.docs render --check

constraints:
	$(PY) -m pip freeze --all --exclude-editable | grep -v -E '^(pip)==' > constraints.txt

clean:
	rm -rf out .pytest_cache
