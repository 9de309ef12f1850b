"""A one-entry training mix for one domain: its plugin's generator, or random walks from seed problems."""

from __future__ import annotations

from pathlib import Path

from sct_sdk.errors import SctError


def _read(path: str) -> str:
    try:
        return Path(path).read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise SctError(f"{path}: cannot read file: {exc.strerror}") from None


def single_domain_mix(domain: str, problems: tuple[str, ...], sampler: str, n: int, held_out: float,
                       weights: tuple[int, ...], min_length: int, max_length: int, seed: int, scramble: int,
                       goal: str, *, suite: str | None = None, distribution: str = "weighted"):
    """A one-entry mix for ``--domain``: a built-in domain's own generator (the families of the
    registered suite ``suite``, by default the domain's first), or random walks."""
    from sct_suites import Suite

    from sct_sdk import default_sct

    from .mix import Mix, MixEntry, WalkSource, held_out_for

    sct = default_sct()
    suites = [s for s in sct.problem_samplers if isinstance(s, Suite)
              and [f.removesuffix(".pddl") for f in s.domain_files] == [domain]]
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
        seeds = tuple(_read(p) for p in problems)
    elif suites:  # initial states drawn by the plugin's generator
        parsed = sct.parse_domain(domain_text)
        seeds = tuple(sct.write_problem(t.task.problem, parsed) for t in suites[0].tasks(8, seed))
    else:
        raise SctError(f"random walks over '{domain}' need a seed problem: give --problem FILE")
    walk = WalkSource(domain_text, seeds, scramble=scramble, goal=goal)
    name = sct.parse_domain(domain_text).name
    return Mix(name, (MixEntry(name, n, held, walk=walk, **lengths),), seed)


def domain_text_of(sct, domain: str) -> str:
    """The PDDL text of ``domain``: a file, or a built-in domain source of that name."""
    if Path(domain).is_file():
        return _read(domain)
    if domain in sct.domain_sources:
        from sct_suites.catalog import BuiltinDomain, domain_text

        source = sct.domain_sources.get(domain)
        if not isinstance(source, BuiltinDomain):
            raise SctError(f"domain source '{domain}' has no PDDL file; give the domain as a PDDL file")
        return domain_text(source.filename)
    known = ", ".join(sct.domain_sources.names())
    raise SctError(f"unknown domain '{domain}': neither a file nor a domain source (available: {known})")
