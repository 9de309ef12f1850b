"""Fuzzing the PDDL reader: for any input it returns a task or raises PDDLError, nothing else."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings, strategies as st

from sct_pddl import parse_domain, parse_problem
from sct_pddl.sexpr import decode
from sct_sdk.errors import PDDLError

FILES = ["blocks/domain.pddl", "elevators-sat08-strips/domain.pddl", "storage/domain.pddl", "tidybot-sat11-strips/domain.pddl"]
PROBLEM_FILE = "blocks/probBLOCKS-4-1.pddl"
TOKEN = re.compile(r"[()]|[^\s()]+")
FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.fixture(scope="module")
def corpus(ipc_corpus: Path) -> dict[str, str]:
    """The fuzzed corpus texts by path."""
    return {f: (ipc_corpus / f).read_text() for f in [*FILES, PROBLEM_FILE]}


@pytest.fixture(scope="module")
def blocks(corpus):
    return parse_domain(corpus["blocks/domain.pddl"], "blocks/domain.pddl")


def parse_or_pddl_error(kind: str, text: str | bytes, domain=None) -> None:
    try:
        if kind == "domain":
            parse_domain(text, "fuzz.pddl", check_with_tarski=False)
        else:
            parse_problem(text, domain, "fuzz.pddl", check_with_tarski=False)
    except PDDLError as exc:
        lines = (text.decode("utf-8", errors="replace") if isinstance(text, bytes) else text).split("\n")
        assert exc.filename == "fuzz.pddl" and exc.message
        assert 1 <= exc.line <= len(lines) and 1 <= exc.col <= len(lines[exc.line - 1]) + 1, str(exc)


def mutate(text: str, edits: list[tuple[int, int, int]]) -> str:
    """Apply (kind, position, other) edits to the token list: delete, duplicate, swap, insert a paren."""
    tokens = TOKEN.findall(text)
    for kind, i, j in edits:
        if not tokens:
            break
        i %= len(tokens)
        j %= len(tokens)
        if kind == 0:
            del tokens[i]
        elif kind == 1:
            tokens.insert(i, tokens[j])
        elif kind == 2:
            tokens[i], tokens[j] = tokens[j], tokens[i]
        else:
            tokens.insert(i, "(" if j % 2 else ")")
    return " ".join(tokens)


EDITS = st.lists(st.tuples(st.integers(0, 3), st.integers(0, 10_000), st.integers(0, 10_000)), min_size=1, max_size=4)


@FUZZ
@given(data=st.binary(max_size=300))
def test_random_bytes(data, blocks):
    parse_or_pddl_error("domain", data)
    parse_or_pddl_error("problem", data, blocks)


@FUZZ
@given(text=st.text(alphabet="()-?:; \n\tabc=0123456789", max_size=200))
def test_random_pddl_like_text(text, blocks):
    parse_or_pddl_error("domain", "(define (domain d) " + text)
    parse_or_pddl_error("problem", "(define (problem p) " + text, blocks)


@FUZZ
@given(name=st.sampled_from(FILES), edits=EDITS)
def test_mutated_corpus_domains(name, edits, corpus):
    parse_or_pddl_error("domain", mutate(corpus[name], edits))


@FUZZ
@given(edits=EDITS)
def test_mutated_corpus_problem(edits, corpus, blocks):
    parse_or_pddl_error("problem", mutate(corpus[PROBLEM_FILE], edits), blocks)


@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(FILES), edits=EDITS)
@example(name="elevators-sat08-strips/domain.pddl", edits=[(0, 224, 0), (2, 21, 800), (0, 224, 0), (0, 224, 0)])  # an action '-'
@example(name="elevators-sat08-strips/domain.pddl", edits=[(1, 4903, 1)])  # a type 'define'
def test_mutated_domains_that_parse_are_read_by_tarski_too(name, edits, corpus):
    """What the reader accepts, the tarski check accepts: its checks miss nothing tarski needs."""
    text = mutate(corpus[name], edits)
    try:
        parse_domain(text, "fuzz.pddl", check_with_tarski=False)
    except PDDLError:
        return
    parse_domain(text, "fuzz.pddl")  # must not raise


def test_decode_accepts_a_utf8_bom():
    assert decode("\ufeff(define)".encode(), "x") == "(define)"
