"""Random IPC Blocksworld problems (seeded initial and goal towers) for planner benchmarks and tests."""

from __future__ import annotations

import random
from pathlib import Path

#: The four-operator Blocksworld of the IPC 2000 (the corpus' ``blocks/domain.pddl``).
DOMAIN = """(define (domain blocks)
  (:requirements :strips)
  (:predicates (on ?x ?y) (ontable ?x) (clear ?x) (handempty) (holding ?x))
  (:action pick-up :parameters (?x)
    :precondition (and (clear ?x) (ontable ?x) (handempty))
    :effect (and (not (ontable ?x)) (not (clear ?x)) (not (handempty)) (holding ?x)))
  (:action put-down :parameters (?x)
    :precondition (holding ?x)
    :effect (and (not (holding ?x)) (clear ?x) (handempty) (ontable ?x)))
  (:action stack :parameters (?x ?y)
    :precondition (and (holding ?x) (clear ?y))
    :effect (and (not (holding ?x)) (not (clear ?y)) (clear ?x) (handempty) (on ?x ?y)))
  (:action unstack :parameters (?x ?y)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (clear ?x)) (not (handempty)) (not (on ?x ?y)))))
"""

Towers = list[list[str]]  # each tower bottom-first


def random_towers(blocks: list[str], rng: random.Random) -> Towers:
    """Blocks in random order, each put on the table or on top of a random existing tower."""
    towers: Towers = []
    for block in rng.sample(blocks, len(blocks)):
        choice = rng.randrange(len(towers) + 1)
        if choice == len(towers):
            towers.append([block])
        else:
            towers[choice].append(block)
    return towers


def _facts(towers: Towers) -> list[str]:
    facts = []
    for tower in towers:
        facts.append(f"(ontable {tower[0]})")
        facts += [f"(on {upper} {lower})" for lower, upper in zip(tower, tower[1:])]
    return facts


def problem_text(n_blocks: int, seed: int) -> str:
    """A problem with ``n_blocks`` blocks; the goal fixes every block's position."""
    rng = random.Random(seed * 1000 + n_blocks)
    blocks = [f"b{i}" for i in range(1, n_blocks + 1)]
    init, goal = random_towers(blocks, rng), random_towers(blocks, rng)
    init_facts = _facts(init) + [f"(clear {tower[-1]})" for tower in init] + ["(handempty)"]
    return (f"(define (problem blocks-{n_blocks}-{seed}) (:domain blocks)\n"
            f"  (:objects {' '.join(blocks)})\n"
            f"  (:init {' '.join(init_facts)})\n"
            f"  (:goal (and {' '.join(_facts(goal))})))\n")


def write_problem(directory: Path, n_blocks: int, seed: int) -> tuple[Path, Path]:
    """Write the domain (once) and one problem into ``directory``; return both paths."""
    domain = directory / "domain.pddl"
    if not domain.exists():
        domain.write_text(DOMAIN)
    problem = directory / f"blocks-{n_blocks}-{seed}.pddl"
    problem.write_text(problem_text(n_blocks, seed))
    return domain, problem
