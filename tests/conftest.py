"""Shared test fixtures: the IPC conformance corpus and an offline environment."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

# Property tests draw the same examples on every run (a landing never hangs on a new random
# draw); SCT_HYPOTHESIS=explore draws fresh ones, to look for new counterexamples.
settings.register_profile("fixed", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile("explore" if os.environ.get("SCT_HYPOTHESIS") == "explore" else "fixed")

# SCT_CACHE_DIR empty: tarski's verdicts on domains stay in memory (each test session, and each
# child process, checks every domain again) and nothing is written under the user's ~/.cache.
# OMP_NUM_THREADS=1: one torch thread per process (set before anything imports torch; child
# processes inherit it).  The suite runs in pytest-xdist workers, one per core, and the tiny
# models gain nothing from more threads; torch's threads on busy cores wait on each other and
# ran some tests 50 times slower (a 300-token generation: 63 s instead of 0.7 s).
for _var, _value in {"HF_HUB_OFFLINE": "1", "HF_HUB_DISABLE_TELEMETRY": "1", "LITELLM_LOCAL_MODEL_COST_MAP": "True",
                     "SCT_CACHE_DIR": "", "OMP_NUM_THREADS": "1"}.items():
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
#: the ADL conformance corpus: $SCT_IPC_ADL_CORPUS, else ``ipc-adl`` beside the IPC corpus
ADL_CORPUS = Path(os.environ.get("SCT_IPC_ADL_CORPUS") or IPC_CORPUS.parent / "ipc-adl")
if not (ADL_CORPUS / "manifest.json").exists():
    raise RuntimeError(f"ADL corpus not found at {ADL_CORPUS}: set SCT_IPC_ADL_CORPUS to the folder holding manifest.json")


@pytest.fixture(scope="session")
def ipc_corpus() -> Path:
    return IPC_CORPUS


@pytest.fixture(scope="session")
def adl_corpus() -> Path:
    return ADL_CORPUS


@pytest.fixture(scope="session")
def sct():
    from sct_sdk import Sct

    return Sct()


@pytest.fixture(scope="session")
def plan_data(tmp_path_factory, sct):
    """24 + 4 Blocksworld problems of optimal length <= 6 with plan-only targets."""
    pytest.importorskip("datasets")
    from sct_data import BuildConfig, build_dataset, single_domain_mix

    out = tmp_path_factory.mktemp("data") / "bw"
    mix = single_domain_mix(sct, domain="blocksworld", n=24, held_out=0.15, weights=(1, 0, 0, 0), max_length=6)
    build_dataset(sct, out, BuildConfig(mix=mix, cot="none"), workers=1)
    return out


@pytest.fixture(scope="session")
def base_model(plan_data, tmp_path_factory):
    pytest.importorskip("torch")
    from sct_hf.tiny import build_tiny_model
    from sct_train.rows import load_rows

    texts = [m["content"] for row in load_rows(plan_data) for m in row["messages"]]
    return str(build_tiny_model(tmp_path_factory.mktemp("base") / "base", texts, tokenizer="bpe", vocab_size=600,
                                hidden_size=32, num_layers=1, num_heads=2, max_position_embeddings=1024))


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """The default run spreads the tests over pytest-xdist workers (``--dist loadgroup``, see the
    Makefile): each test goes to whichever worker is free, except that the tests of a module that
    use one of its module-scoped fixtures (a served model, a trained run, a parsed corpus) are one
    group, run by one worker, so that the fixture is built once.  Session-scoped fixtures are built
    once per worker that needs them (``plan_data``, ``base_model``: seconds)."""
    for item in items:
        info = getattr(item, "_fixtureinfo", None)
        if info is None:
            continue
        defs = (d for name in info.names_closure for d in info.name2fixturedefs.get(name, ()))
        if any(d.scope == "module" for d in defs):
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
