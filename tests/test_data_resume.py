"""A build killed with SIGKILL and started again ends with the same dataset; Ray runs the same units."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from sct_data import PAPER_MIX, BuildConfig, build_dataset

BUILD = """
import sys
from sct_data import PAPER_MIX, BuildConfig, build_dataset
from sct_sdk import Sct
build_dataset(Sct(), sys.argv[1], BuildConfig(mix=PAPER_MIX.scaled(int(sys.argv[2]))), workers=2)
"""
N = 80
#: two builds of 80 examples in child processes, a third with Ray (about 30 s of CPU): CI runs them (make test-slow)
pytestmark = pytest.mark.slow


def start(out: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", BUILD, str(out), str(N)], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def examples_logged(out: Path) -> int:
    log = out / "log.jsonl"
    return log.read_text().count('"id": "example/') if log.exists() else 0


@pytest.fixture(scope="module")
def reference(tmp_path_factory, sct) -> Path:
    out = tmp_path_factory.mktemp("reference")
    build_dataset(sct, out, BuildConfig(mix=PAPER_MIX.scaled(N)), workers=1)
    return out


def test_sigkill_then_resume_gives_the_same_dataset(tmp_path, reference):
    out = tmp_path / "killed"
    proc = start(out)
    deadline = time.monotonic() + 120
    while examples_logged(out) < 20 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "the build finished before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)  # the build and its worker processes
    proc.wait()
    logged = examples_logged(out)
    mix = PAPER_MIX.scaled(N)
    assert 20 <= logged < mix.train + mix.held_out and not (out / "train.jsonl").exists()

    again = subprocess.run([sys.executable, "-c", BUILD, str(out), str(N)], capture_output=True, text=True, check=False)
    assert again.returncode == 0, again.stderr
    for name in ("train.jsonl", "held_out.jsonl"):
        assert (out / name).read_bytes() == (reference / name).read_bytes()
    ids = [json.loads(line)["id"] for line in (out / "log.jsonl").read_text().splitlines()]
    assert len(ids) == len(set(ids))  # no record written twice
    rows = (out / "train.jsonl").read_text().splitlines()
    assert len({json.loads(r)["id"] for r in rows}) == len(rows)


def test_ray_executor_builds_the_same_dataset(tmp_path, reference, sct):
    pytest.importorskip("ray")
    build_dataset(sct, tmp_path, BuildConfig(mix=PAPER_MIX.scaled(N)), workers=2, executor="ray")
    assert (tmp_path / "train.jsonl").read_bytes() == (reference / "train.jsonl").read_bytes()
