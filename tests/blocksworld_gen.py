"""Random Blocksworld problems (uniform random towers) for planner tests."""

from __future__ import annotations

import random

DOMAIN = """(define (domain blocksworld)
  (:requirements :strips)
  (:predicates (clear ?x) (ontable ?x) (handempty) (holding ?x) (on ?x ?y))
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


def _towers(blocks: list[str], rng: random.Random) -> list[list[str]]:
    order = blocks[:]
    rng.shuffle(order)
    towers: list[list[str]] = []
    for b in order:
        k = rng.randrange(len(towers) + 1)
        if k == len(towers):
            towers.append([b])
        else:
            towers[k].append(b)
    return towers


def _facts(towers: list[list[str]]) -> list[str]:
    out = []
    for tower in towers:
        out.append(f"(ontable {tower[0]})")
        out += [f"(on {top} {below})" for below, top in zip(tower, tower[1:])]
        out.append(f"(clear {tower[-1]})")
    return out


def problem(n: int, seed: int) -> str:
    """A random ``n``-block problem: random initial towers, random goal towers (on-facts)."""
    rng = random.Random(seed)
    blocks = [f"b{i}" for i in range(1, n + 1)]
    init = _facts(_towers(blocks, rng)) + ["(handempty)"]
    goal = [f for f in _facts(_towers(blocks, rng)) if f.startswith("(on ")]
    return (f"(define (problem bw-{n}-{seed}) (:domain blocksworld)\n  (:objects {' '.join(blocks)})\n"
            f"  (:init {' '.join(init)})\n  (:goal (and {' '.join(goal)})))\n")
