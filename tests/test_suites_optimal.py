"""Optimal-length certificates of the suites agree with exhaustive search and with A*."""

from __future__ import annotations

import random
from collections import deque

import pytest

from sct_sdk.model import Task
from sct_suites.assembly_family import AssemblyFamily, set_aside
from sct_suites.blocks_families import AlignFamily, BlocksFamily, random_towers
from sct_suites.blocks_optimal import TABLE, apply_moves, clear_blocks, misplaced_count, optimal_moves
from sct_suites.catalog import BUILTIN_DOMAINS
from sct_suites.lab_family import LabFamily
from sct_suites.room_family import RoomFamily


def all_configurations(n: int) -> list[tuple[int, ...]]:
    """Every arrangement of ``n`` blocks into towers."""
    out = []

    def place(b: int, below: list[int]) -> None:
        if b == n:
            supports = [x for x in below if x != TABLE]
            if len(supports) == len(set(supports)) and all(_grounded(below, s) for s in range(n)):
                out.append(tuple(below))
            return
        for d in [TABLE, *(c for c in range(n) if c != b)]:
            place(b + 1, [*below, d])

    place(0, [])
    return out


def _grounded(below: list[int], b: int) -> bool:
    seen = set()
    while b != TABLE:
        if b in seen:
            return False
        seen.add(b)
        b = below[b]
    return True


def move_distances(goal: tuple[int, ...]) -> dict[tuple[int, ...], int]:
    """Breadth-first move distances to ``goal`` from every configuration (moves are reversible)."""
    dist = {goal: 0}
    queue = deque([goal])
    n = len(goal)
    while queue:
        state = queue.popleft()
        clear = clear_blocks(state)
        for b in range(n):
            if not clear[b]:
                continue
            for d in [TABLE, *(c for c in range(n) if c != b and clear[c])]:
                if d != state[b]:
                    nxt = list(state)
                    nxt[b] = d
                    key = tuple(nxt)
                    if key not in dist:
                        dist[key] = dist[state] + 1
                        queue.append(key)
    return dist


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_gupta_nau_equals_breadth_first_search_on_every_pair(n):
    configs = all_configurations(n)
    assert len(configs) == {1: 1, 2: 3, 3: 13, 4: 73}[n]  # Lah-number sums
    for goal in configs:
        dist = move_distances(goal)
        for start in configs:
            moves = optimal_moves(start, goal)
            assert tuple(apply_moves(start, moves)) == goal
            assert len(moves) == dist[start], (start, goal)


@pytest.mark.parametrize("n,goals,starts", [(5, 6, 200), (6, 3, 250), (7, 1, 250)])
def test_gupta_nau_equals_breadth_first_search_on_random_pairs(n, goals, starts):
    rng = random.Random(n)
    for _ in range(goals):
        goal = tuple(random_towers(rng, n))
        dist = move_distances(goal)
        for start in rng.sample(sorted(dist), starts):
            assert len(optimal_moves(start, goal)) == dist[start], (start, goal)


@pytest.mark.slow
def test_gupta_nau_equals_breadth_first_search_on_every_five_block_pair():
    configs = all_configurations(5)
    for goal in configs:
        dist = move_distances(goal)
        assert all(len(optimal_moves(s, goal)) == dist[s] for s in configs)


def test_stack_and_unstack_have_their_closed_forms():
    rng = random.Random(3)
    for _ in range(100):
        n = rng.randint(2, 25)
        start = random_towers(rng, n)
        assert len(optimal_moves(start, [TABLE] * n)) == sum(b != TABLE for b in start)
        tower = list(range(n))
        rng.shuffle(tower)
        goal = [TABLE] * n
        for lower, upper in zip(tower, tower[1:]):
            goal[upper] = lower
        assert len(optimal_moves([TABLE] * n, goal)) == n - 1


def test_large_reorder_is_solved_and_never_shorter_than_the_misplaced_count():
    rng = random.Random(11)
    for _ in range(10):
        start, goal = random_towers(rng, 25), random_towers(rng, 25)
        moves = optimal_moves(start, goal)
        assert apply_moves(start, moves) == goal
        assert len(moves) >= misplaced_count(start, goal)


# --- against the A* planner on the PDDL tasks ------------------------------------------------
def _optimal_planner(sct):
    for name in ("astar", "fast-downward"):
        if name in sct.planners and getattr(sct.planners.get(name), "supports_optimal", False):
            return name
    pytest.skip("no optimal planner is installed")


DOMAINS = {source.name: source for source in BUILTIN_DOMAINS}
FAMILIES = [BlocksFamily("stack"), BlocksFamily("unstack"), BlocksFamily("reorder"), AlignFamily(),
            LabFamily(), RoomFamily(), AssemblyFamily()]


@pytest.mark.parametrize("family", FAMILIES, ids=lambda f: f.name)
def test_certified_length_equals_astar_and_the_plan_validates(sct, family):
    planner = _optimal_planner(sct)
    domain = DOMAINS[family.domain_file.removesuffix(".pddl")].load_domain()
    rng = random.Random(f"astar/{family.name}")
    checked = 0
    while checked < 12:
        drawn = family.draw(rng, rng.randint(2, 9))
        if drawn.length > 10:  # keep A* fast
            continue
        task = Task(domain, drawn.problem)
        assert sct.validate(task, drawn.plan).success
        result = sct.solve(task, planner=planner, optimal=True, timeout_s=60)
        assert result.solved, result.message
        assert len(result.plan) == drawn.length, drawn.problem
        checked += 1


def test_assembly_set_aside_counts_later_parts_and_distractors_on_assembly_parts():
    support = {"gear": "workbench", "motor": "gear", "bolt": "motor", "seal": "workbench", "nut": "seal"}
    # order gear < seal < motor: motor (later) and bolt (distractor) stand on gear; nut on seal
    assert set_aside(support, ["gear", "seal", "motor"]) == {"motor", "bolt", "nut"}
    assert set_aside(support, ["motor", "gear"]) == {"bolt"}  # motor goes first: only bolt waits


@pytest.mark.slow
@pytest.mark.parametrize("family", FAMILIES, ids=lambda f: f.name)
def test_certified_length_equals_fast_downward_astar_lmcut_up_to_20(sct, family):
    if "fast-downward" not in sct.planners:
        pytest.skip("Fast Downward is not installed")
    domain = DOMAINS[family.domain_file.removesuffix(".pddl")].load_domain()
    rng = random.Random(f"fd/{family.name}")
    checked = 0
    while checked < 20:
        drawn = family.draw(rng, rng.randint(8, 18))
        if drawn.length > 20:
            continue
        result = sct.solve(Task(domain, drawn.problem), planner="fast-downward", optimal=True, timeout_s=60)
        assert result.solved and len(result.plan) == drawn.length, drawn.problem
        checked += 1
