"""Coverage on the IPC conformance corpus: sct gbfs vs Fast Downward lama-first.

    python benchmarks/corpus.py [--quick] [--limit SECONDS] [--jobs N]

Every problem of the corpus (manifest.json) is solved by sct in-process (``load_task`` +
``solve(planner="gbfs")``, in a forked child killed at the limit) and by Fast Downward
``--alias lama-first`` as a process, each with the same wall-clock limit (30 s; --quick: 5 s).
A problem counts as covered when the plan is valid for VAL. Prints a per-domain table, the
totals, and the problems sct did not solve with the reason.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import peers
from harness import Measured, console, fmt_s, print_table, run_isolated

from sct_sdk import Sct

#: $SCT_IPC_CORPUS, else ``shared/corpus/ipc`` beside the checkout (as the tests find it).
DEFAULT_CORPUS = Path(os.environ.get("SCT_IPC_CORPUS") or Path(__file__).resolve().parents[2] / "shared/corpus/ipc")


@dataclass(frozen=True)
class Outcome:
    """One planner on one problem."""

    covered: bool  # solved and VAL accepted the plan
    seconds: float | None
    length: int | None
    note: str


def sct_solve(sct: Sct, domain: Path, problem: Path, limit_s: float) -> tuple[str, list[str], str]:
    result = sct.solve(sct.load_task(domain, problem), planner="gbfs", timeout_s=limit_s)
    return result.status.value, [str(step) for step in result.plan] if result.plan else [], result.message


def val_checked(measured: Measured, lines: list[str] | None, domain: Path, problem: Path, label: str) -> Outcome:
    if not measured.ok or lines is None:
        return Outcome(False, None, None, measured.note)
    with tempfile.TemporaryDirectory(prefix="bench-corpus-") as tmp:
        plan_file = Path(tmp) / f"{label}.plan"
        plan_file.write_text("\n".join(lines) + "\n")
        valid = peers.val_validate(domain, problem, plan_file)
    return Outcome(valid, measured.seconds, len(lines), "" if valid else "plan rejected by VAL")


def run_sct(sct: Sct, domain: Path, problem: Path, limit_s: float) -> Outcome:
    measured = run_isolated(sct_solve, sct, domain, problem, limit_s, timeout_s=limit_s + 2)
    if measured.ok and measured.value[0] != "solved":
        status, _, message = measured.value
        return Outcome(False, None, None, f"{status}: {message.splitlines()[0] if message else ''}"[:90])
    if measured.ok and measured.seconds > limit_s:
        return Outcome(False, None, None, f"solved after the limit ({measured.seconds:.1f} s)")
    return val_checked(measured, measured.value[1] if measured.ok else None, domain, problem, "sct")


def run_fd(domain: Path, problem: Path, limit_s: float) -> Outcome:
    measured = peers.fast_downward_process(domain, problem, limit_s)
    return val_checked(measured, measured.value, domain, problem, "fd")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="5 s limit")
    parser.add_argument("--limit", type=float, default=30.0, help="seconds per problem and planner")
    parser.add_argument("--jobs", type=int, default=1, help="problems run at the same time")
    parser.add_argument("--corpus", type=Path, default=DEFAULT_CORPUS)
    args = parser.parse_args(argv)
    if args.quick:
        args.limit = 5.0
    sct = Sct()
    args.corpus = args.corpus.resolve()  # the peers run in private working directories
    entries = json.loads((args.corpus / "manifest.json").read_text())

    def run(entry: dict) -> tuple[dict, Outcome, Outcome]:
        domain, problem = args.corpus / entry["domain"], args.corpus / entry["problem"]
        return entry, run_sct(sct, domain, problem, args.limit), run_fd(domain, problem, args.limit)

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        results = list(pool.map(run, entries))

    by_domain: dict[str, list[tuple[Outcome, Outcome]]] = defaultdict(list)
    for entry, ours, fd in results:
        by_domain[entry["domain_name"]].append((ours, fd))
    rows = []
    for name, pairs in sorted(by_domain.items()):
        rows.append([name, f"{sum(o.covered for o, _ in pairs)}/{len(pairs)}",
                     f"{sum(f.covered for _, f in pairs)}/{len(pairs)}",
                     fmt_s(_median([o.seconds for o, _ in pairs if o.covered])),
                     fmt_s(_median([f.seconds for _, f in pairs if f.covered])),
                     _lengths([o.length for o, _ in pairs if o.covered]),
                     _lengths([f.length for _, f in pairs if f.covered])])
    sct_cov = sum(o.covered for _, o, _ in results)
    fd_cov = sum(f.covered for _, _, f in results)
    both = [(o, f) for _, o, f in results if o.covered and f.covered]
    rows.append(["TOTAL", f"{sct_cov}/{len(results)}", f"{fd_cov}/{len(results)}",
                 fmt_s(_median([o.seconds for o, _ in both])), fmt_s(_median([f.seconds for _, f in both])),
                 str(sum(o.length for o, _ in both)), str(sum(f.length for _, f in both))])
    print_table(f"IPC corpus coverage, {args.limit:g} s per problem (VAL-validated plans)",
                ["domain", "sct gbfs", "FD lama-first", "sct median", "FD median", "sct lengths", "FD lengths"], rows,
                caption="medians over covered problems; TOTAL medians and summed lengths over problems both covered")
    console.print(f"sct coverage {sct_cov} / FD coverage {fd_cov} = "
                  f"{100 * sct_cov / max(fd_cov, 1):.1f}% of FD (target >= 90%)")
    missed = [[e["problem"], o.note, "yes" if f.covered else f.note] for e, o, f in results if not o.covered]
    if missed:
        print_table("Problems sct did not cover", ["problem", "sct", "FD covered"], missed)


def _median(values: list[float | None]) -> float | None:
    return statistics.median(values) if values else None


def _lengths(values: list[int | None]) -> str:
    return " ".join(str(v) for v in values) or "-"


if __name__ == "__main__":
    main()
