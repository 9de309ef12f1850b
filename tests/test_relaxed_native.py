"""The C extension ``sct_search._relaxed`` gives exactly the pure-Python results.

hFF values, helpful actions (same supporters, same tie-breaking), landmarks and whole
searches (plans, expansions) are compared on random states of corpus domains and random
Blocksworld; ``SCT_PURE_PYTHON=1`` must select the Python fallback.  The table-driven
landmark count is checked against its definition, landmark by landmark.
"""

from __future__ import annotations

import importlib.util
import os
import random

import pytest
from sct_search.heuristics import INFINITY, RelaxedExploration
from sct_search.landmarks import LandmarkCount, find_landmarks
from sct_suites import random_blocks

from sct_sdk import Sct
from sct_sdk.grounding import SuccessorGenerator, compile_task
from sct_sdk.model import Task

from .conftest import IPC_CORPUS as CORPUS

_BUILT = importlib.util.find_spec("sct_search._relaxed") is not None
if not _BUILT and os.environ.get("SCT_REQUIRE_NATIVE"):  # CI builds it: a missing build is a failure
    raise RuntimeError("SCT_REQUIRE_NATIVE is set but the C extension sct_search._relaxed is not built")
needs_native = pytest.mark.skipif(not _BUILT, reason="the C extension is not built (no C compiler at install)")

#: corpus problems covering negative preconditions (mprime, snake, termes), action costs and
#: many operators sharing relaxed effects
PROBLEMS = [
    ("blocks/domain.pddl", "blocks/probBLOCKS-5-2.pddl"),
    ("gripper/domain.pddl", "gripper/prob03.pddl"),
    ("mprime/domain.pddl", "mprime/prob01.pddl"),
    ("snake-sat18-strips/domain.pddl", "snake-sat18-strips/p01.pddl"),
    ("termes-sat18-strips/domain.pddl", "termes-sat18-strips/p01.pddl"),
    ("childsnack-sat14-strips/domain.pddl", "childsnack-sat14-strips/child-snack_pfile05.pddl"),
    ("elevators-sat08-strips/domain.pddl", "elevators-sat08-strips/p01.pddl"),
    ("logistics00/domain.pddl", "logistics00/probLOGISTICS-4-0.pddl"),
]


@pytest.fixture(scope="module")
def sct() -> Sct:
    return Sct()


def _blocks_task(sct: Sct, n: int, seed: int) -> Task:
    domain = sct.parse_domain(random_blocks.DOMAIN)
    return Task(domain, sct.parse_problem(random_blocks.problem_text(n, seed), domain))


def both(compiled, monkeypatch) -> tuple[RelaxedExploration, RelaxedExploration]:
    """A native and a pure-Python exploration of the same task."""
    monkeypatch.delenv("SCT_PURE_PYTHON", raising=False)
    native = RelaxedExploration(compiled)
    monkeypatch.setenv("SCT_PURE_PYTHON", "1")
    python = RelaxedExploration(compiled)
    monkeypatch.delenv("SCT_PURE_PYTHON")
    assert native.native is not None and python.native is None
    return native, python


def sample_states(compiled, rng: random.Random, walks: int = 12, length: int = 25) -> list[int]:
    """Reachable states from random walks, and arbitrary bitsets (dead ends included)."""
    successors = SuccessorGenerator(compiled)
    states = [compiled.init]
    for _ in range(walks):
        state = compiled.init
        for _ in range(length):
            ops = successors.applicable(state)
            if not ops:
                break
            state = compiled.apply(rng.choice(ops), state)
            states.append(state)
    n = len(compiled.atoms)
    arbitrary = [rng.getrandbits(n) if n else 0 for _ in range(walks)]
    arbitrary += [compiled.init & rng.getrandbits(n) if n else 0 for _ in range(walks)]
    # an ADL state's derived atoms follow from the others
    return states + ([compiled.derive(s) for s in arbitrary] if compiled.axiom_layers else arbitrary)


def assert_same_ff(compiled, native: RelaxedExploration, python: RelaxedExploration, rng) -> int:
    finite = 0
    for state in sample_states(compiled, rng):
        h, expected = native.ff(state), python.ff(state)
        assert h == expected and type(h) is type(expected)
        assert native.preferred == python.preferred, f"helpful actions differ in state {state:#x}"
        assert native.relaxed_plan == python.relaxed_plan, f"relaxed plans differ in state {state:#x}"
        if compiled.is_strips:  # on ADL, hFF counts real operators, not the view's parts and axioms
            assert len(native.relaxed_plan) == (h if h != INFINITY else 0)
        finite += h not in (0, INFINITY)
    return finite


@needs_native
@pytest.mark.parametrize("domain, problem", PROBLEMS, ids=[p for _, p in PROBLEMS])
def test_native_ff_and_landmarks_match_python_on_the_corpus(sct, monkeypatch, domain, problem):
    compiled = compile_task(sct.load_task(CORPUS / domain, CORPUS / problem))
    native, python = both(compiled, monkeypatch)
    assert assert_same_ff(compiled, native, python, random.Random(problem)) > 10
    assert native.evaluations == python.evaluations
    assert find_landmarks(compiled, native) == find_landmarks(compiled, python)


@needs_native
@pytest.mark.parametrize("n, seed", [(5, 1), (9, 2), (14, 3), (20, 4)])
def test_native_ff_matches_python_on_random_blocks(sct, monkeypatch, n, seed):
    compiled = compile_task(_blocks_task(sct, n, seed))
    native, python = both(compiled, monkeypatch)
    assert assert_same_ff(compiled, native, python, random.Random(seed)) > 10
    assert find_landmarks(compiled, native) == find_landmarks(compiled, python)


@needs_native
@pytest.mark.parametrize("problem", [None, ("mprime/domain.pddl", "mprime/prob01.pddl"),
                                     ("gripper/domain.pddl", "gripper/prob03.pddl")])
def test_search_is_identical_with_and_without_the_extension(sct, monkeypatch, problem):
    task = _blocks_task(sct, 16, 3) if problem is None else sct.load_task(CORPUS / problem[0], CORPUS / problem[1])
    assert_same_search(sct, monkeypatch, task)


def assert_same_search(sct: Sct, monkeypatch, task: Task) -> None:
    """gbfs finds the same plan, with the same counts, with the C extension and without it."""
    monkeypatch.delenv("SCT_PURE_PYTHON", raising=False)
    native = sct.solve(task, "gbfs")
    monkeypatch.setenv("SCT_PURE_PYTHON", "1")
    python = sct.solve(task, "gbfs")
    assert native.solved and native.plan == python.plan
    assert (native.expanded, native.generated) == (python.expanded, python.generated)
    assert native.stats["evaluations"] == python.stats["evaluations"]
    assert native.stats["landmarks"] == python.stats["landmarks"]


@needs_native
def test_pure_python_env_var_selects_the_fallback(sct, monkeypatch):
    compiled = compile_task(_blocks_task(sct, 4, 1))
    monkeypatch.setenv("SCT_PURE_PYTHON", "1")
    assert RelaxedExploration(compiled).native is None
    monkeypatch.setenv("SCT_PURE_PYTHON", "0")
    assert RelaxedExploration(compiled).native is not None


@needs_native
def test_native_rejects_a_state_of_the_wrong_size(sct, monkeypatch):
    compiled = compile_task(_blocks_task(sct, 4, 1))
    monkeypatch.delenv("SCT_PURE_PYTHON", raising=False)
    with pytest.raises(ValueError, match="state must be"):
        RelaxedExploration(compiled).native.ff(b"\x00" * 200)


def reference_hlm(landmarks, accepted: tuple[int, int], state: int) -> int:
    """hLM by its definition: open landmarks, plus accepted ones that are false goals or false
    parents of open landmarks."""
    acc_atoms, acc_negs = accepted
    open_atoms = [a for a in range(landmarks.atoms.bit_length()) if landmarks.atoms >> a & 1 and not acc_atoms >> a & 1]
    open_negs = [a for a in range(landmarks.negated.bit_length()) if landmarks.negated >> a & 1 and not acc_negs >> a & 1]
    need_atoms, need_negs = landmarks.goal_atoms & ~state, landmarks.goal_negated & state
    for parents, open_ in ((landmarks.parents_of_atom, open_atoms), (landmarks.parents_of_negated, open_negs)):
        for a in open_:
            need_atoms |= parents[a][0] & ~state
            need_negs |= parents[a][1] & state
    again = (need_atoms & acc_atoms).bit_count() + (need_negs & acc_negs).bit_count()
    return len(open_atoms) + len(open_negs) + again


@pytest.mark.parametrize("domain, problem", PROBLEMS[:5], ids=[p for _, p in PROBLEMS[:5]])
def test_landmark_count_matches_its_definition(sct, domain, problem):
    compiled = compile_task(sct.load_task(CORPUS / domain, CORPUS / problem))
    landmarks = find_landmarks(compiled, RelaxedExploration(compiled))
    hlm = LandmarkCount(landmarks)
    rng = random.Random(problem)
    states = sample_states(compiled, rng)
    accepted = hlm.accept(None, compiled.init)
    values = set()
    for state in states:
        accepted = hlm.accept(accepted if rng.random() < 0.8 else None, state)
        value = hlm.value(accepted, state)
        assert value == reference_hlm(landmarks, accepted, state)
        values.add(value)
    assert len(values) > 2


def _native_successors(compiled, monkeypatch):
    monkeypatch.delenv("SCT_PURE_PYTHON", raising=False)
    relaxed = RelaxedExploration(compiled)
    assert relaxed.native_successors is not None
    return relaxed, relaxed.native_successors


def assert_same_successors(compiled, relaxed, native, rng) -> int:
    """The C successor generator lists the Python one's operators; on a STRIPS task its
    lookahead follows the Python lookahead step by step."""
    from sct_search.lookahead import relaxed_plan_lookahead

    successors, n_bytes, steps = SuccessorGenerator(compiled), max(1, (len(compiled.atoms) + 7) // 8), 0
    for state in sample_states(compiled, rng):
        packed = state.to_bytes(n_bytes, "little")
        assert native.applicable(packed) == successors.applicable(state), f"state {state:#x}"
        if compiled.is_strips and relaxed.ff(state) != INFINITY:
            path = native.lookahead(packed, relaxed.relaxed_plan)
            assert path == relaxed_plan_lookahead(compiled, relaxed, state)
            steps += len(path)
    return steps


@needs_native
@pytest.mark.parametrize("domain, problem", PROBLEMS, ids=[p for _, p in PROBLEMS])
def test_native_successors_and_lookahead_match_python_on_the_corpus(sct, monkeypatch, domain, problem):
    compiled = compile_task(sct.load_task(CORPUS / domain, CORPUS / problem))
    relaxed, native = _native_successors(compiled, monkeypatch)
    assert assert_same_successors(compiled, relaxed, native, random.Random(problem)) > 0


@needs_native
@pytest.mark.parametrize("n, seed", [(5, 1), (20, 4)])
def test_native_successors_match_python_on_random_blocks(sct, monkeypatch, n, seed):
    compiled = compile_task(_blocks_task(sct, n, seed))
    relaxed, native = _native_successors(compiled, monkeypatch)
    assert assert_same_successors(compiled, relaxed, native, random.Random(seed)) > 0


@needs_native
@pytest.mark.parametrize("domain, problem", [("psr-small/p01-domain.pddl", "psr-small/p01-s2-n1-l2-f50.pddl"),
                                             ("openstacks-opt08-adl/domain.pddl", "openstacks-opt08-adl/p01.pddl")])
def test_native_successors_match_python_on_adl_tasks(sct, monkeypatch, adl_corpus, domain, problem):
    compiled = compile_task(sct.load_task(adl_corpus / domain, adl_corpus / problem))
    relaxed, native = _native_successors(compiled, monkeypatch)
    assert_same_successors(compiled, relaxed, native, random.Random(problem))


@needs_native
def test_native_successors_reject_a_state_of_the_wrong_size(sct, monkeypatch):
    compiled = compile_task(_blocks_task(sct, 4, 1))
    _, native = _native_successors(compiled, monkeypatch)
    with pytest.raises(ValueError, match="state must be"):
        native.applicable(b"\x00" * 200)
    with pytest.raises(ValueError, match="state must be"):
        native.lookahead(b"\x00" * 200, [])
