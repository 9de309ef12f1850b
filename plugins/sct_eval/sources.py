"""The tasks an evaluation runs on: a suite built on the fly, or a folder ``sct suite build`` wrote.

``--suite NAME`` builds the registered suite ``NAME`` with ``--seed`` and ``--n`` (default: the
suite's size); ``--suite DIR`` (or ``DIR/suite.jsonl``) reads a built suite, its PDDL files
included; a folder written by ``sct data build`` (no ``suite.jsonl``, a ``held_out.jsonl``)
gives its held-out split, one suite per mix entry; ``--suite paper`` stands for the six
suites of the paper's Table 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from sct_sdk.errors import SctError
from sct_sdk.files import read_jsonl, read_text
from sct_sdk.model import Domain, Task

if TYPE_CHECKING:
    from sct_sdk import Sct

#: The held-out split of a ``sct data build`` folder.
HELD_OUT = "held_out.jsonl"

#: The suites of the paper's Table 1, in its column order.
PAPER_SUITES = ("bw-classic", "bw-hard", "bw-align", "prepare-experiment", "reorganize-room", "machine-parts-assembly")


@dataclass(frozen=True)
class EvalTask:
    """One task to put to the models, with what the tables group it by."""

    id: str
    suite: str
    index: int
    bucket: str
    optimal_length: int
    seed: int
    task: Task


def expand_suites(names: tuple[str, ...] | list[str]) -> list[str]:
    """The ``--suite`` values with ``paper`` expanded, duplicates dropped, order kept."""
    out: list[str] = []
    for name in names:
        for item in PAPER_SUITES if name == "paper" else (name,):
            if item not in out:
                out.append(item)
    return out


def load_tasks(sct: "Sct", source: str, n: int | None = None, seed: int = 0) -> list[EvalTask]:
    """The tasks of ``source``: a suite folder (or its ``suite.jsonl``) or a registered suite name."""
    check_suite_names(sct, [source])
    folder = _folder(source)
    if folder is None:
        return _from_suite(sct, source, n, seed)
    if not (folder / "suite.jsonl").is_file():
        return _from_dataset(sct, folder / HELD_OUT, n)
    return _from_folder(sct, folder, n)


def _folder(source: str) -> Path | None:
    """The suite folder ``source`` names, when it names a path rather than a suite."""
    path = Path(source)
    if path.name == "suite.jsonl":
        return path.parent
    if path.is_dir() or "/" in source or "\\" in source:
        return path
    return None


def check_suite_names(sct: "Sct", sources: list[str]) -> None:
    """Refuse an unknown suite or a folder without ``suite.jsonl`` before any work starts."""
    for source in sources:
        folder = _folder(source)
        if folder is not None:
            if not (folder / "suite.jsonl").is_file() and not (folder / HELD_OUT).is_file():
                raise SctError(f"{source}: no such suite folder (it needs a suite.jsonl, or the {HELD_OUT} of "
                               f"'sct data build'; build one with: sct suite build NAME --out {folder})")
        elif source not in sct.suites:
            raise SctError(f"unknown suite '{source}' (available: {', '.join(sct.suites.names()) or 'none installed'}, "
                           "paper, or a folder written by 'sct suite build')")


def _from_suite(sct: "Sct", name: str, n: int | None, seed: int) -> list[EvalTask]:
    domains: dict[str, Domain] = {}
    out = []
    for st in sct.suites.get(name).tasks(n, seed):
        problem = st.task.problem
        if problem.domain_name not in domains:
            domains[problem.domain_name] = sct.domain_sources.get(problem.domain_name).load_domain()
        out.append(EvalTask(st.id, st.suite, st.index, st.bucket, st.length, seed,
                            Task(domains[problem.domain_name], problem)))
    return out


def _from_folder(sct: "Sct", folder: Path, n: int | None) -> list[EvalTask]:
    jsonl = folder / "suite.jsonl"
    rows = read_jsonl(jsonl)
    rows.sort(key=lambda r: r.get("index", 0))
    if n is not None:
        rows = rows[:n]
    domains: dict[str, Domain] = {}
    out = []
    for row in rows:
        try:
            domain_file, problem_file = folder / row["domain_file"], folder / row["problem_file"]
            if row["domain_file"] not in domains:
                domains[row["domain_file"]] = sct.parse_domain(read_text(domain_file), str(domain_file))
            domain = domains[row["domain_file"]]
            problem = sct.parse_problem(read_text(problem_file), domain, str(problem_file))
            out.append(EvalTask(row["id"], row["suite"], int(row["index"]), row["bucket"], int(row["optimal_length"]),
                                int(row.get("seed", 0)), Task(domain, problem)))
        except KeyError as exc:
            raise SctError(f"{jsonl}: row {row.get('id', '?')} lacks the field {exc}") from None
    return out


def _from_dataset(sct: "Sct", jsonl: Path, n: int | None) -> list[EvalTask]:
    """The held-out rows of a training build, each entry a suite (``n`` per entry)."""
    domains: dict[str, Domain] = {}
    out: list[EvalTask] = []
    taken: dict[str, int] = {}
    for number, row in enumerate(read_jsonl(jsonl), 1):
        where = f"{jsonl}:{number}"
        try:
            suite = row["suite"]
            if n is not None and taken.get(suite, 0) >= n:
                continue
            name = row["domain"]
            if name not in domains:
                domains[name] = (sct.parse_domain(row["domain_pddl"], where) if "domain_pddl" in row
                                 else sct.domain_sources.get(name).load_domain())
            problem = sct.parse_problem(row["problem_pddl"], domains[name], where)
            task = EvalTask(row["id"], suite, taken.get(suite, 0), row["bucket"], int(row["optimal_length"]), 0,
                            Task(domains[name], problem))
        except KeyError as exc:
            raise SctError(f"{where}: the row lacks the field {exc}") from None
        out.append(task)
        taken[suite] = task.index + 1
    return out

