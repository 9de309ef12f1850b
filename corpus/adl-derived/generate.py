"""Write the problems of the derived-predicate corpus (deterministic: same files every run).

    python corpus/adl-derived/generate.py

Writes ``DOMAIN/pNN.pddl`` for the four domains beside this script (their ``domain.pddl``
files are hand-written) and ``manifest.json``.  Each problem comes from a fixed size and a
fixed seed (``PROBLEMS`` below); every generator builds only solvable problems.
``make_reference.py`` then solves and validates them into ``reference.json``.
"""

from __future__ import annotations

import itertools
import json
import random
from collections import deque
from pathlib import Path

ROOT = Path(__file__).resolve().parent


def _problem(name: str, domain: str, objects: dict[str, list[str]], init: list[str], goal: str) -> str:
    objs = "\n".join(f"    {' '.join(names)} - {t}" for t, names in objects.items() if names)
    facts = "\n".join(f"    {fact}" for fact in init)
    return (f"(define (problem {name})\n  (:domain {domain})\n  (:objects\n{objs})\n"
            f"  (:init\n{facts})\n  (:goal\n    {goal}))\n")


# --- dining --------------------------------------------------------------------------------------
def dining(name: str, n: int, seed: int) -> str:
    """``n`` philosophers around a table, fork ``fi`` on the left of ``pi``; with ``seed`` a few
    start holding their left fork, and a few have eaten already."""
    rng = random.Random(seed)
    phils = [f"p{i}" for i in range(1, n + 1)]
    forks = [f"f{i}" for i in range(1, n + 1)]
    init = []
    started = set(rng.sample(range(n), n // 4))
    fed = set(rng.sample(range(n), n // 5))
    for i, p in enumerate(phils):
        left, right = forks[i], forks[(i + 1) % n]
        init += [f"(left-fork {p} {left})", f"(right-fork {p} {right})"]
        init += [f"(neighbours {p} {phils[(i + 1) % n]})", f"(neighbours {p} {phils[i - 1]})"]
        if i in started:
            init += [f"(has-left {p})", f"(holds {p} {left})"]
        else:
            init.append(f"(thinking {p})")
        if i in fed:
            init.append(f"(ate {p})")
    goal = "(and (deadlock) (forall (?p - phil) (ate ?p)) (exists (?p - phil) (woken ?p)))"
    return _problem(name, "dining", {"phil": phils, "fork": forks}, init, goal)


# --- power ---------------------------------------------------------------------------------------
def power(name: str, feeders: int, length: int, ties: int, faults: int, seed: int) -> str:
    """``feeders`` radial feeders of ``length`` lines each (a source, a breaker, switches along
    the feeder, closed), ``ties`` open tie switches between feeders, ``faults`` faulty lines.
    Breakers of feeders with a fault start open and tripped.  Faults are redrawn until every
    healthy line can be fed without a faulty one."""
    rng = random.Random(seed)
    lines = [[f"l{f + 1}-{k + 1}" for k in range(length)] for f in range(feeders)]
    every = [line for feeder in lines for line in feeder]
    edges = []  # (switch, a, b, closed)
    for f, feeder in enumerate(lines):
        for k in range(length - 1):
            edges.append((f"w{f + 1}-{k + 1}", feeder[k], feeder[k + 1], True))
        # a branch: the last line may hang off an earlier one instead of the one before it
        if length > 3 and rng.random() < 0.5:
            w, a, b, c = edges[-1]
            edges[-1] = (w, feeder[rng.randrange(1, length - 2)], b, c)
    pairs = set()
    while len(pairs) < ties:
        f, g = rng.sample(range(feeders), 2)
        pairs.add((lines[f][rng.randrange(length)], lines[g][rng.randrange(length)]))
    for t, (a, b) in enumerate(sorted(pairs)):
        edges.append((f"t{t + 1}", a, b, False))
    heads = [feeder[0] for feeder in lines]
    while True:
        faulty = set(rng.sample(every, faults))
        if _all_feedable(every, edges, heads, faulty):
            break
    init = []
    for f, feeder in enumerate(lines):
        b = f"cb{f + 1}"
        init.append(f"(breaker-of {b} s{f + 1} {feeder[0]})")
        if faulty & set(feeder):
            init.append(f"(tripped {b})")
        else:
            init.append(f"(closed {b})")
    for w, a, b, closed in edges:
        init.append(f"(switch-of {w} {a} {b})")
        if closed:
            init.append(f"(closed {w})")
    init += [f"(faulty {line})" for line in sorted(faulty)]
    goal = ("(and (forall (?l - line) (imply (not (faulty ?l)) (fed ?l)))\n"
            "         (not (exists (?l - line) (and (faulty ?l) (fed ?l)))))")
    objects = {"source": [f"s{f + 1}" for f in range(feeders)], "breaker": [f"cb{f + 1}" for f in range(feeders)],
               "switch": [e[0] for e in edges], "line": every}
    return _problem(name, "power", objects, init, goal)


def _all_feedable(lines, edges, heads, faulty) -> bool:
    """Every healthy line reachable from a healthy feeder head through healthy lines."""
    adjacent = {line: set() for line in lines}
    for _, a, b, _ in edges:
        adjacent[a].add(b)
        adjacent[b].add(a)
    seen = {h for h in heads if h not in faulty}
    todo = deque(seen)
    while todo:
        for nxt in adjacent[todo.popleft()]:
            if nxt not in faulty and nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen == set(lines) - faulty


# --- blocks-axioms -------------------------------------------------------------------------------
def blocks(name: str, n: int, fragile: int, seed: int) -> str:
    """``n`` blocks in random towers, ``fragile`` of them fragile (in the initial and the goal
    towers a fragile block has at most one block above it); the goal: for random goal towers,
    each block 'above' a random one below it, the top blocks 'tower-top', single blocks on the
    table, and the hand empty; redrawn while the initial state satisfies it."""
    rng = random.Random(seed)
    names = [f"b{i}" for i in range(1, n + 1)]
    weak = set(rng.sample(names, fragile))
    start = _towers(rng, names, weak)
    init = [f"(fragile {b})" for b in sorted(weak)]
    for tower in start:
        init += [f"(on {tower[0]} table)"] + [f"(on {up} {down})" for down, up in itertools.pairwise(tower)]
    holding = {f"(on {t[0]} table)" for t in start} | {f"(tower-top {t[-1]})" for t in start if len(t) > 1}
    holding |= {f"(above {t[k]} {t[j]})" for t in start for k in range(len(t)) for j in range(k)}
    while True:  # a goal the initial state does not satisfy already
        goals = []
        for tower in _towers(rng, names, weak):
            if len(tower) == 1:
                goals.append(f"(on {tower[0]} table)")
                continue
            for k in range(1, len(tower)):  # each block above one further down (not always the next)
                goals.append(f"(above {tower[k]} {tower[rng.randrange(k)]})")
            goals.append(f"(tower-top {tower[-1]})")
        if not set(goals) <= holding:
            break
    goals.append("(holding-nothing)")
    return _problem(name, "blocks-axioms", {"block": names}, init, "(and " + "\n         ".join(goals) + ")")


def _towers(rng: random.Random, names: list[str], weak: set[str]) -> list[list[str]]:
    order = names[:]
    while True:
        rng.shuffle(order)
        towers, current = [], []
        for b in order:
            current.append(b)
            if rng.random() < 0.3:
                towers.append(current)
                current = []
        if current:
            towers.append(current)
        if all(b not in weak for tower in towers for b in tower[:-2]):
            return towers


# --- signals -------------------------------------------------------------------------------------
def signals(name: str, ring: int, spurs: list[int], messages: int, fog: int, automatic: int, seed: int) -> str:
    """A one-way ring of ``ring`` stations with one-way spurs (their lengths) branching off
    it; ``messages`` messages on distinct ring stations, each for a random other station;
    ``fog`` foggy and ``automatic`` automatic stations, the others listening at the start."""
    rng = random.Random(seed)
    loop = [f"r{i}" for i in range(1, ring + 1)]
    links = [(loop[i], loop[(i + 1) % ring]) for i in range(ring)]
    stations = loop[:]
    for s, size in enumerate(spurs):
        chain = [f"s{s + 1}-{k + 1}" for k in range(size)]
        stations += chain
        links.append((rng.choice(loop), chain[0]))
        links += list(itertools.pairwise(chain))
    starts = rng.sample(loop, messages)
    mail = [f"m{i}" for i in range(1, messages + 1)]
    init = [f"(link {a} {b})" for a, b in links]
    foggy = set(rng.sample(stations, fog))
    auto = set(rng.sample(sorted(set(stations) - foggy), automatic))
    for m, at in zip(mail, starts):
        init += [f"(at {m} {at})", f"(dest {m} {rng.choice([s for s in stations if s != at])})"]
    init += [f"(foggy {s})" for s in sorted(foggy)] + [f"(automatic {s})" for s in sorted(auto)]
    init += [f"(listening {s})" for s in stations if s not in auto and s not in starts]
    goal = "(and (forall (?m - message) (delivered ?m)) (forall (?s - station) (not (full ?s))))"
    return _problem(name, "signals", {"station": stations, "message": mail}, init, goal)


#: (domain, problem file, generator, arguments); sizes grow within each domain
PROBLEMS = [
    ("dining", "p01", dining, {"n": 3, "seed": 1}),
    ("dining", "p02", dining, {"n": 6, "seed": 2}),
    ("dining", "p03", dining, {"n": 10, "seed": 3}),
    ("dining", "p04", dining, {"n": 16, "seed": 4}),
    ("dining", "p05", dining, {"n": 24, "seed": 5}),
    ("power", "p01", power, {"feeders": 2, "length": 3, "ties": 1, "faults": 1, "seed": 1}),
    ("power", "p02", power, {"feeders": 3, "length": 4, "ties": 3, "faults": 2, "seed": 2}),
    ("power", "p03", power, {"feeders": 4, "length": 6, "ties": 5, "faults": 3, "seed": 3}),
    ("power", "p04", power, {"feeders": 6, "length": 7, "ties": 9, "faults": 4, "seed": 4}),
    ("power", "p05", power, {"feeders": 8, "length": 8, "ties": 14, "faults": 6, "seed": 5}),
    ("blocks-axioms", "p01", blocks, {"n": 4, "fragile": 1, "seed": 1}),
    ("blocks-axioms", "p02", blocks, {"n": 6, "fragile": 1, "seed": 2}),
    ("blocks-axioms", "p03", blocks, {"n": 8, "fragile": 2, "seed": 3}),
    ("blocks-axioms", "p04", blocks, {"n": 11, "fragile": 2, "seed": 4}),
    ("blocks-axioms", "p05", blocks, {"n": 14, "fragile": 3, "seed": 8}),
    ("signals", "p01", signals, {"ring": 4, "spurs": [1], "messages": 2, "fog": 1, "automatic": 1, "seed": 1}),
    ("signals", "p02", signals, {"ring": 5, "spurs": [2], "messages": 3, "fog": 2, "automatic": 1, "seed": 2}),
    ("signals", "p03", signals, {"ring": 7, "spurs": [2, 1], "messages": 4, "fog": 2, "automatic": 2, "seed": 3}),
    ("signals", "p04", signals, {"ring": 9, "spurs": [3, 2], "messages": 6, "fog": 3, "automatic": 2, "seed": 4}),
    ("signals", "p05", signals, {"ring": 12, "spurs": [3, 2, 2], "messages": 8, "fog": 4, "automatic": 3, "seed": 5}),
]


def main() -> None:
    manifest = []
    for domain, stem, generate, args in PROBLEMS:
        path = ROOT / domain / f"{stem}.pddl"
        path.write_text(generate(f"{domain}-{stem}", **args))
        manifest.append({"domain_name": domain, "domain": f"{domain}/domain.pddl", "problem": f"{domain}/{stem}.pddl"})
    (ROOT / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")
    print(f"wrote {len(manifest)} problems and manifest.json under {ROOT}")


if __name__ == "__main__":
    main()
