"""The public entry points of the PDDL front end: parse, check with tarski, load, write."""

from __future__ import annotations

from pathlib import Path

from sct_sdk.files import read_bytes
from sct_sdk.model import Domain, Problem, Task

from . import domain_reader, problem_reader, tarski_check
from .sexpr import read_define
from .writer import write_domain, write_problem


def parse_domain(text: str | bytes, filename: str = "<string>", check_with_tarski: bool = True) -> Domain:
    """Parse a PDDL domain as a person or a language model wrote it.

    Raises ``PDDLError`` (``file:line:col: what``) for anything wrong and
    ``UnsupportedPDDLError`` for constructs outside STRIPS + typing, negative preconditions,
    equality, action costs and ADL (and/or/not/imply/exists/forall conditions, forall/when
    effects, derived predicates): numeric fluents, durative actions, constraints, processes and
    events.  With ``check_with_tarski`` tarski must read the result too (``tarski_check``).
    """
    form, src = read_define(text, filename, "domain")
    domain = domain_reader.read_domain(form, src)
    if check_with_tarski:
        tarski_check.check_domain(domain, filename, *src.location(form.pos))
    return domain


def parse_problem(text: str | bytes, domain: Domain, filename: str = "<string>", check_with_tarski: bool = True) -> Problem:
    """Parse a PDDL problem of ``domain`` (errors as for ``parse_domain``)."""
    form, src = read_define(text, filename, "problem")
    problem = problem_reader.read_problem(form, src, domain)
    if check_with_tarski:
        tarski_check.check_problem(problem, domain, filename, *src.location(form.pos))
    return problem


def load_task(domain_path: str | Path, problem_path: str | Path, check_with_tarski: bool = True) -> Task:
    """Read and parse a domain file and a problem file (bytes must be UTF-8)."""
    domain = parse_domain(read_bytes(domain_path), str(domain_path), check_with_tarski)
    return Task(domain, parse_problem(read_bytes(problem_path), domain, str(problem_path), check_with_tarski))


__all__ = ["parse_domain", "parse_problem", "load_task", "write_domain", "write_problem"]
