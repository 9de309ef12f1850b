"""Plan and state reader throughput: MB/s per format for 1 MB and 10 MB inputs.

    python benchmarks/readers.py [--sizes 1 10] [--repeats 3]

The task is the paper's Blocksworld with 20 blocks (``b1``..``b20``, a table ``t1``, a robot
``r0``); the inputs are seeded random plans and states of it, written as the readers meet them:
an IPC plan (object names), a list-format plan (the paper's integers, resolved against the
task), the same inside ``<FINAL>`` after some reasoning, a list-format state, and a refused one
(the plan's words in one inner list that is never closed: the exact token-by-token reader
reads all of it before it reports the error).  Each row is the median of ``--repeats`` reads
after a warm-up (one read for inputs of 10 MB and more), in wall time and in this process's
CPU time (the second does not count other processes on a shared machine).
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from harness import fmt_s, print_table

from sct_pddl import parse_domain, parse_problem, read_plan, read_state_list
from sct_sdk import Task
from sct_sdk.errors import PlanFormatError

BLOCKS = 20
DOMAIN = """(define (domain paper-bw) (:types block table robot)
  (:predicates (on-table ?b - block ?t - table) (top ?b - block) (above ?a - block ?b - block)
               (holding ?b - block ?r - robot) (hand_free ?r - robot))
  (:action unstack :parameters (?b1 - block ?b2 - block ?r - robot)
    :precondition (and (top ?b1) (above ?b1 ?b2) (hand_free ?r))
    :effect (and (holding ?b1 ?r) (top ?b2) (not (above ?b1 ?b2)) (not (hand_free ?r))))
  (:action stack :parameters (?b1 - block ?b2 - block ?r - robot)
    :precondition (and (holding ?b1 ?r) (top ?b2))
    :effect (and (above ?b1 ?b2) (hand_free ?r) (not (top ?b2)) (not (holding ?b1 ?r)))))"""


def blocks_task() -> Task:
    domain = parse_domain(DOMAIN)
    blocks = " ".join(f"b{i}" for i in range(1, BLOCKS + 1))
    init = " ".join(f"(on-table b{i} t1) (top b{i})" for i in range(1, BLOCKS + 1))
    problem = parse_problem(f"(define (problem p) (:domain paper-bw) (:objects {blocks} - block t1 - table r0 - robot)"
                            f" (:init {init} (hand_free r0)) (:goal (above b1 b2)))", domain)
    return Task(domain, problem)


def filled(piece, size: int, seed: int) -> str:
    """Pieces ``piece(rng)`` joined until ``size`` characters."""
    rng, parts, length = random.Random(seed), [], 0
    while length < size:
        parts.append(piece(rng))
        length += len(parts[-1])
    return "".join(parts)


def pair(rng: random.Random) -> tuple[int, int]:
    return tuple(rng.sample(range(1, BLOCKS + 1), 2))


def inputs(size: int) -> dict[str, tuple[str, object]]:
    """Each row's text and reader."""
    ipc = filled(lambda rng: "({} b{} b{} r0)\n".format(rng.choice(("unstack", "stack")), *pair(rng)), size, 1)
    steps = filled(lambda rng: "[{}, {}, {}, 0], ".format(rng.choice(("unstack", "stack")), *pair(rng)), size - 2, 2)
    atoms = filled(lambda rng: rng.choice(("[on-table, {}, 1], ", "[top, {}], ", "[above, {}, {}], ")).format(*pair(rng)),
                   size - 2, 3)
    return {
        "IPC plan": (ipc, read_plan),
        "list-format plan": (f"[{steps}]", read_plan),
        "<FINAL> list-format plan": ("Let me think step by step.\n" * 40 + f"<FINAL>[{steps}]</FINAL>", read_plan),
        "list-format state": (f"[{atoms}]", read_state_list),
        "refused: unclosed list (token path)": ("[[" + steps.replace("[", "").replace("]", ""), read_plan),
    }


def read(reader, text: str, task: Task) -> str:
    try:
        return f"{len(reader(text, task))} items"
    except PlanFormatError as exc:
        return str(exc)[:60]


def timed(fn: Callable[[], str], repeats: int) -> tuple[float, float, str]:
    """Median wall and CPU seconds of ``fn()`` over ``repeats`` calls after one warm-up, and its value."""
    value, walls, cpus = fn(), [], []
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        value = fn()
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return statistics.median(walls), statistics.median(cpus), value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=float, nargs="+", default=[1, 10], help="Input sizes in MB.")
    parser.add_argument("--repeats", type=int, default=3, help="Reads per row under 10 MB (median).")
    args = parser.parse_args()
    task = blocks_task()
    rows = []
    for megabytes in args.sizes:
        for name, (text, reader) in inputs(int(megabytes * 1_000_000)).items():
            wall, cpu, outcome = timed(lambda: read(reader, text, task), 1 if megabytes >= 10 else args.repeats)
            mb = len(text.encode()) / 1e6
            rows.append([name, f"{mb:.1f} MB", fmt_s(wall), f"{mb / wall:.1f}", fmt_s(cpu), f"{mb / cpu:.1f}", outcome])
    print_table(f"Plan and state readers: {BLOCKS}-block Blocksworld, the task's objects resolved",
                ["input", "size", "wall", "MB/s", "CPU", "MB/s (CPU)", "read"], rows)


if __name__ == "__main__":
    main()
