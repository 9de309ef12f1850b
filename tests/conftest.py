"""Shared test fixtures: the IPC conformance corpus and an offline environment."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

for _var, _value in {"HF_HUB_OFFLINE": "1", "HF_HUB_DISABLE_TELEMETRY": "1", "LITELLM_LOCAL_MODEL_COST_MAP": "True"}.items():
    os.environ.setdefault(_var, _value)

REPO = Path(__file__).resolve().parents[1]


def find_ipc_corpus() -> Path:
    """The conformance corpus: $SCT_IPC_CORPUS, else ``shared/corpus/ipc`` beside the checkout."""
    candidates = [os.environ.get("SCT_IPC_CORPUS"), REPO.parent / "shared/corpus/ipc", Path("/work/shared/corpus/ipc")]
    for candidate in candidates:
        if candidate and (Path(candidate) / "manifest.json").exists():
            return Path(candidate)
    raise RuntimeError("IPC corpus not found: set SCT_IPC_CORPUS to the folder holding manifest.json")


IPC_CORPUS = find_ipc_corpus()


@pytest.fixture(scope="session")
def ipc_corpus() -> Path:
    return IPC_CORPUS


@pytest.fixture(scope="session")
def sct():
    from sct_sdk import Sct

    return Sct()
