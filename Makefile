# make run: the main job (all experiments, metrics and figures into out/).
# make test: the test suite. Both create .venv on first use.
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: setup run test bench clean

setup: $(STAMP)

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[notebooks,test]'
	touch $(STAMP)

run: setup
	$(PY) -m bh_drake run --out out

test: setup
	$(PY) -m pytest -q -n 2 --dist loadscope

bench: setup
	$(PY) -m bh_drake bench --out out/bench

clean:
	rm -rf out .pytest_cache
