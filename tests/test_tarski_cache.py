"""The tarski check, paid once per domain (issue 13): remembered in memory and on disk, the modes
``domain`` / ``all`` / ``off``, and the fuzzed evidence that sct's own problem reader refuses
every problem tarski would refuse, which is what lets later problems skip tarski."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from sct_pddl import parse_domain, parse_problem, tarski_check
from sct_sdk.errors import PDDLError
from tests.test_pddl_fuzz import EDITS, mutate

PROBLEMS = {"blocks": "probBLOCKS-4-1.pddl", "elevators-sat08-strips": "p01.pddl", "storage": "p01.pddl",
            "tidybot-sat11-strips": "p04.pddl"}


@pytest.fixture
def counted(monkeypatch, tmp_path):
    """A fresh check state with the disk cache in ``tmp_path``; the list of tarski readers made."""
    monkeypatch.setenv("SCT_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("SCT_TARSKI_CHECK", raising=False)
    tarski_check.clear_memory()
    made: list[object] = []
    real = tarski_check._reader

    def reader():
        made.append(real())
        return made[-1]

    monkeypatch.setattr(tarski_check, "_reader", reader)
    yield made
    tarski_check.clear_memory()


def texts(ipc_corpus: Path, name: str = "blocks") -> tuple[str, str]:
    return (ipc_corpus / name / "domain.pddl").read_text(), (ipc_corpus / name / PROBLEMS[name]).read_text()


def test_a_domain_is_checked_once_then_remembered_in_memory_and_on_disk(counted, ipc_corpus, tmp_path):
    domain_text, problem_text = texts(ipc_corpus)
    domain = parse_domain(domain_text, "d.pddl")
    parse_problem(problem_text, domain, "p.pddl")  # the first problem uses the domain check's parse
    assert len(counted) == 1
    assert [p.parent.name for p in tmp_path.glob("tarski/*")] == ["tarski"]
    parse_problem(problem_text, domain, "p.pddl")  # later problems: sct's reader decides
    parse_problem(problem_text, parse_domain(domain_text, "d.pddl"), "p.pddl")  # the same text: remembered
    assert len(counted) == 1
    tarski_check._accepted.clear()  # a new process: the verdict is read from disk
    parse_problem(problem_text, parse_domain(domain_text, "d.pddl"), "p.pddl")
    assert len(counted) == 1


def test_an_empty_cache_dir_keeps_verdicts_in_memory_only(counted, ipc_corpus, tmp_path, monkeypatch):
    monkeypatch.setenv("SCT_CACHE_DIR", "")
    domain_text, _ = texts(ipc_corpus)
    parse_domain(domain_text, "d.pddl")
    parse_domain(domain_text, "d.pddl")
    assert len(counted) == 1 and tarski_check.cache_dir() is None and not list(tmp_path.iterdir())


def test_another_tarski_version_checks_again(counted, ipc_corpus, monkeypatch):
    domain_text, _ = texts(ipc_corpus)
    parse_domain(domain_text, "d.pddl")
    monkeypatch.setattr(tarski_check, "_version", ["0.0-other"])
    parse_domain(domain_text, "d.pddl")
    assert len(counted) == 2


def test_a_refused_domain_is_not_remembered(counted, ipc_corpus, tmp_path, monkeypatch):
    domain_text, _ = texts(ipc_corpus)

    class Refusing:
        def parse_domain_string(self, text):
            raise ValueError("no")

    monkeypatch.setattr(tarski_check, "_reader", lambda: Refusing())
    for _ in range(2):
        with pytest.raises(PDDLError, match="tarski does not read this domain: no"):
            parse_domain(domain_text, "d.pddl")
    assert not list(tmp_path.glob("tarski/*"))


def test_mode_all_checks_every_domain_and_problem(counted, ipc_corpus, tmp_path, monkeypatch):
    monkeypatch.setenv("SCT_TARSKI_CHECK", "all")
    domain_text, problem_text = texts(ipc_corpus)
    domain = parse_domain(domain_text, "d.pddl")
    parse_problem(problem_text, domain, "p.pddl")
    parse_problem(problem_text, domain, "p.pddl")
    parse_domain(domain_text, "d.pddl")
    assert len(counted) == 3 and not list(tmp_path.glob("tarski/*"))


def test_mode_off_and_a_bad_mode(counted, ipc_corpus, monkeypatch):
    domain_text, problem_text = texts(ipc_corpus)
    monkeypatch.setenv("SCT_TARSKI_CHECK", "off")
    parse_problem(problem_text, parse_domain(domain_text, "d.pddl"), "p.pddl")
    assert counted == []
    monkeypatch.setenv("SCT_TARSKI_CHECK", "sometimes")
    with pytest.raises(PDDLError, match="SCT_TARSKI_CHECK='sometimes'"):
        parse_domain(domain_text, "d.pddl")


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(name=st.sampled_from(sorted(PROBLEMS)), edits=EDITS)
def test_mutated_problems_that_sct_reads_are_read_by_tarski_too(name, edits, ipc_corpus, monkeypatch):
    """What sct's problem reader accepts, tarski accepts: skipping tarski for a problem of a
    checked domain loses nothing."""
    monkeypatch.setenv("SCT_TARSKI_CHECK", "all")
    domain_text, problem_text = texts(ipc_corpus, name)
    domain = parse_domain(domain_text, "d.pddl", check_with_tarski=False)
    text = mutate(problem_text, edits)
    try:
        parse_problem(text, domain, "fuzz.pddl", check_with_tarski=False)
    except PDDLError:
        return
    parse_problem(text, parse_domain(domain_text, "d.pddl"), "fuzz.pddl")  # must not raise
