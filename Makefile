# `make run`: set up a virtual environment and run the main job (default task, CPU).
# `make test`: set up the same environment and run every test.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup run test test-unit bench

$(STAMP): pyproject.toml constraints.txt
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -c constraints.txt -e ".[all,robot-sim,test,warp]"
	touch $(STAMP)

setup: $(STAMP)

# The paper's headline: nav2d with the unseen obstacle, vanilla / warm-start / ProxPI, 50 seeds, then the report.
run: $(STAMP)
	$(BIN)/python -m torch_proxpi +experiment=headline
	$(BIN)/python -m torch_proxpi.report outputs/headline

test: $(STAMP)
	$(BIN)/python -m pytest

test-unit: $(STAMP)
	$(BIN)/python -m pytest -m "not integration"

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_improve.py
