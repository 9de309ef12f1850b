# Every target sets up its own virtual environment first (.venv, Python 3.11).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
CORPUS ?= ../shared/corpus/ipc
export HF_HUB_OFFLINE := 1
export HF_HUB_DISABLE_TELEMETRY := 1
export LITELLM_LOCAL_MODEL_COST_MAP := True

.PHONY: setup demo test test-slow bench

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -c constraints.txt -e ".[test,peers,data,llm,hf,ray]"
	touch $@

# The main job (scripts/demo.sh): corpus conformance, the evaluation suites, the training mix.
demo: setup
	BIN=$(BIN) CORPUS=$(CORPUS) scripts/demo.sh

test: setup
	$(BIN)/python -m pytest -q

test-slow: setup
	$(BIN)/python -m pytest -q -m slow

bench: setup
	$(BIN)/python benchmarks/planning.py
	$(BIN)/python benchmarks/validation.py
	$(BIN)/python benchmarks/corpus.py
