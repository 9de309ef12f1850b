"""Read what the Fast Downward driver produced: exit code, log figures and ``sas_plan``."""

from __future__ import annotations

import re
from collections.abc import Mapping

from sct_sdk.model import Plan, Step
from sct_sdk.planners import SolveStatus

#: Driver exit codes (https://www.fast-downward.org/latest/documentation/exit-codes/).
_STATUS_BY_EXIT_CODE: dict[int, SolveStatus] = {
    0: SolveStatus.SOLVED,
    1: SolveStatus.SOLVED,  # plan found, then out of memory (anytime configurations)
    2: SolveStatus.SOLVED,  # plan found, then out of time
    3: SolveStatus.SOLVED,
    10: SolveStatus.UNSOLVABLE,  # the translator proved it
    11: SolveStatus.UNSOLVABLE,  # the search exhausted the state space
    12: SolveStatus.UNSOLVABLE,  # an incomplete search exhausted what it explores
    20: SolveStatus.MEMORY,
    21: SolveStatus.TIMEOUT,
    22: SolveStatus.MEMORY,
    23: SolveStatus.TIMEOUT,
    24: SolveStatus.MEMORY,
}

_INT_FIGURES = {
    "expanded": re.compile(r"\] Expanded (\d+) state"),
    "generated": re.compile(r"\] Generated (\d+) state"),
    "evaluated": re.compile(r"\] Evaluated (\d+) state"),
    "translator_operators": re.compile(r"^Translator operators: (\d+)", re.MULTILINE),
    "translator_variables": re.compile(r"^Translator variables: (\d+)", re.MULTILINE),
}
_FLOAT_FIGURES = {
    "translate_s": re.compile(r"^Done! \[[\d.]+s CPU, ([\d.]+)s wall-clock\]", re.MULTILINE),
    "search_s": re.compile(r"\] Search time: ([\d.]+)s"),
    "search_total_s": re.compile(r"\] Total time: ([\d.]+)s"),
    "peak_memory_kb": re.compile(r"^Peak memory: (\d+) KB", re.MULTILINE),
}
_COST = re.compile(r"^;\s*cost\s*=\s*([\d.]+)", re.MULTILINE)


#: What a component prints when it dies of the memory limit without its own exit code.
_OUT_OF_MEMORY_SIGNS = ("MemoryError", "std::bad_alloc", "Failed to allocate memory")


def status_of(exit_code: int | None, stderr: str = "") -> SolveStatus:
    """The sct status of a driver exit code (``None``: killed at the wall-clock limit)."""
    if exit_code is None:
        return SolveStatus.TIMEOUT
    status = _STATUS_BY_EXIT_CODE.get(exit_code, SolveStatus.ERROR)
    if status is SolveStatus.ERROR and any(sign in stderr for sign in _OUT_OF_MEMORY_SIGNS):
        return SolveStatus.MEMORY
    return status


def log_figures(log: str) -> dict[str, float | int]:
    """Search and translation figures found in the driver's log (the last value of each)."""
    out: dict[str, float | int] = {}
    for key, pattern in _INT_FIGURES.items():
        found = pattern.findall(log)
        if found:
            out[key] = int(found[-1])
    for key, pattern in _FLOAT_FIGURES.items():
        found = pattern.findall(log)
        if found:
            out[key] = float(found[-1])
    return out


def parse_sas_plan(text: str, names: Mapping[str, str]) -> tuple[Plan, float | None]:
    """The plan in ``sas_plan`` and its cost comment.

    Fast Downward lower-cases every name; ``names`` maps a lower-cased action or object name
    back to the spelling of the task (names missing from it stay lower-case).
    """
    steps = []
    for line in text.splitlines():
        line = line.strip()
        if not line.startswith("("):
            continue
        name, *args = line.strip("()").split()
        steps.append(Step(names.get(name, name), tuple(names.get(a, a) for a in args)))
    cost = _COST.search(text)
    return Plan(tuple(steps)), float(cost.group(1)) if cost else None


def tail(text: str, lines: int = 12) -> str:
    """The last ``lines`` non-empty lines of ``text``."""
    kept = [line for line in text.splitlines() if line.strip()]
    return "\n".join(kept[-lines:])
