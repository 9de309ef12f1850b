"""A one-entry training mix for one domain: a registered suite's generator, or random walks from seed problems."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from sct_sdk.errors import SctError
from sct_sdk.components import domain_source_text
from sct_sdk.files import read_text

from .mix import PAPER_WEIGHTS, Mix, MixEntry, WalkSource, held_out_for

if TYPE_CHECKING:
    from sct_sdk import Sct

#: the defaults of ``sct data build --domain``
DEFAULT_N = 1000
DEFAULT_HELD_OUT = 0.1
DEFAULT_MAX_LENGTH = 60
#: random-walk steps that scramble a seed problem's initial state, and the goal mode
DEFAULT_SCRAMBLE = 10
DEFAULT_GOAL = "changed"
#: initial states a suite's generator draws as seed problems for random walks
GENERATOR_SEEDS = 8


def single_domain_mix(sct: "Sct", *, domain: str, problems: tuple[str, ...] = (), sampler: str = "auto",
                      n: int = DEFAULT_N, held_out: float = DEFAULT_HELD_OUT, weights: tuple[int, ...] = PAPER_WEIGHTS,
                      min_length: int = 1, max_length: int = DEFAULT_MAX_LENGTH, seed: int = 0,
                      scramble: int = DEFAULT_SCRAMBLE, goal: str = DEFAULT_GOAL, suite: str | None = None,
                      distribution: str = "weighted") -> Mix:
    """A one-entry mix of ``n`` training problems of ``domain`` (a domain source of ``sct`` or a
    PDDL file): the families of a registered suite (``suite``, by default the domain's first)
    with ``sampler`` ``"generator"``, random walks from ``problems`` (or from the suite's
    initial states) with ``"random-walk"``; ``"auto"`` picks the suite when there is one and
    no seed problem is given."""
    suites = [s for s in sct.suites if [f.removesuffix(".pddl") for f in s.domain_files] == [domain]]
    if suite is not None:
        chosen = [s for s in suites if s.name == suite]
        if not chosen:
            raise SctError(f"no suite '{suite}' draws problems of domain '{domain}' "
                           f"(suites of '{domain}': {', '.join(s.name for s in suites) or 'none'})")
        suites = chosen
    lengths = {"weights": weights, "min_length": min_length, "max_length": max_length, "distribution": distribution}
    held = held_out_for(n, held_out)
    if sampler == "generator" or (sampler == "auto" and suites and not problems):
        if not suites:
            raise SctError(f"no plugin provides a problem generator for domain '{domain}'; "
                           "use --sampler random-walk with --problem FILE")
        return Mix(domain, (MixEntry(domain, n, held, suite=suites[0].name, **lengths),), seed)
    if distribution == "natural":
        raise SctError(f"random walks over '{domain}' have no natural lengths: share them by bucket weights")
    domain_text = domain_text_of(sct, domain)
    if problems:
        seeds = tuple(read_text(p, errors="replace") for p in problems)
    elif suites:  # initial states drawn by the plugin's generator
        parsed = sct.parse_domain(domain_text)
        seeds = tuple(sct.write_problem(t.task.problem, parsed) for t in suites[0].tasks(GENERATOR_SEEDS, seed))
    else:
        raise SctError(f"random walks over '{domain}' need a seed problem: give --problem FILE")
    walk = WalkSource(domain_text, seeds, scramble=scramble, goal=goal)
    name = sct.parse_domain(domain_text).name
    return Mix(name, (MixEntry(name, n, held, walk=walk, **lengths),), seed)


def domain_text_of(sct: "Sct", domain: str) -> str:
    """The PDDL text of ``domain``: a file, or the ``text()`` of the domain source of that name."""
    if Path(domain).is_file():
        return read_text(domain, errors="replace")
    if domain in sct.domain_sources:
        return domain_source_text(sct.domain_sources.get(domain))
    known = ", ".join(sct.domain_sources.names())
    raise SctError(f"unknown domain '{domain}': neither a file nor a domain source (available: {known})")
