"""States as agents write them (list format or PDDL atoms) and as tools return them (JSON lists)."""

from __future__ import annotations

import re

from sct_pddl import read_state_list

from sct_sdk.errors import PlanFormatError
from sct_sdk.model import State, Task

_PDDL_ATOM = re.compile(r"\(([^()]*)\)")

#: the JSON-schema description of a ``state`` argument
STATE_HELP = ("The full state (static facts included): list format [[\"on\", \"b1\", \"b2\"], [\"clear\", \"b1\"]] "
              "or PDDL atoms \"(on b1 b2) (clear b1)\"; default: the problem's initial state.")


def read_state(state: list[list[str]] | str, task: Task) -> State:
    """A state from JSON lists, list-format text or PDDL atoms text, checked against ``task``."""
    if isinstance(state, list):
        text = "[" + ", ".join("[" + ", ".join(item) + "]" for item in state) + "]"
    elif state.lstrip().startswith("[") or "<FINAL>" in state:
        text = state
    else:
        stray = _PDDL_ATOM.sub(" ", state).strip()
        if stray:
            raise PlanFormatError(f"state: expected PDDL atoms '(predicate arg ...)', found {stray.split()[0]!r}")
        text = "[" + ", ".join("[" + ", ".join(m.split()) + "]" for m in _PDDL_ATOM.findall(state)) + "]"
    atoms = read_state_list(text, task)
    for atom in sorted(atoms):
        if (error := task.atom_error(atom)) is not None:
            raise PlanFormatError(f"state: {error}")
    return atoms


def state_json(state: State) -> list[list[str]]:
    """A state as sorted JSON lists ``[["on", "a", "b"], ...]``."""
    return [[atom.predicate, *atom.args] for atom in sorted(state)]

