# Every target sets up its own virtual environment first (.venv, Python 3.11).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
CORPUS ?= ../shared/corpus/ipc
ADL_CORPUS ?= $(dir $(CORPUS))ipc-adl
export HF_HUB_OFFLINE := 1
export HF_HUB_DISABLE_TELEMETRY := 1
export LITELLM_LOCAL_MODEL_COST_MAP := True

.PHONY: setup run corpus test test-slow bench

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -c constraints.txt -e ".[test,peers,data,llm,hf,ray,train,mcp,vla,robot,ur]"
	touch $@

# The main job: `sct run` on its embedded default (the SCT recipe at CPU scale) into runs/main.
run: setup
	$(BIN)/sct run

# The planning and data pipeline on the IPC corpus: conformance, the suites, the training mix.
corpus: setup
	BIN=$(BIN) CORPUS=$(CORPUS) scripts/corpus.sh

# One pytest-xdist worker per core; the tests that share a module's fixture stay in one worker
# (tests/conftest.py). A plain `$(BIN)/python -m pytest` runs them in one process.
PYTEST := $(BIN)/python -m pytest -q -n auto --dist loadgroup

test: setup
	$(PYTEST)

test-slow: setup
	$(PYTEST) -m slow

bench: setup
	$(BIN)/python benchmarks/planning.py
	$(BIN)/python benchmarks/validation.py
	$(BIN)/python benchmarks/corpus.py
	$(BIN)/python benchmarks/corpus.py --corpus $(ADL_CORPUS)
	$(BIN)/python benchmarks/startup.py
