"""The ``vlm`` perception backend (paper .tex 1424-1447): an RGB image and the paper's prompt,
filled from the task, go to a vision-language model, which answers the scene's state in
``<FINAL>``; each atom is checked (a predicate to perceive, its arity, known objects) and a bad
answer is sent back with the error, ``retries`` times, before the backend gives up.

The model is any ``sct.model`` spec that takes images (a litellm model string such as
``openai/gpt-4o``, a local OpenAI-compatible server, a registered model): options ``model``
(required), ``image`` (a path, PNG/JPEG bytes, or an H x W x 3 uint8 array), ``scene`` (the
prompt's first line), ``noise`` (``PerceptionNoise``) and ``trial``.  The known facts of the
task (``known_facts``) are told to the model and added to its answer.
"""

from __future__ import annotations

import base64
import io
from pathlib import Path
from string import Template
from typing import TYPE_CHECKING, Any

from sct_pddl import read_state_list

from sct_sdk.errors import SctError
from sct_sdk.listformat import format_condition, format_state
from sct_sdk.model import State, Task
from sct_sdk.prompts import extract_final_answer
from sct_sdk.replies import reply_texts

from .noise import PerceptionNoise
from .vocabulary import known_facts, perceivable_predicates, vocabulary_error

if TYPE_CHECKING:
    from sct_sdk import Sct

#: the scene line of the paper's prompt
SCENE = "a table-top scene"
#: the paper's VLM perception prompt, filled from the task
PERCEPTION_PROMPT = Template("""You are given views of $scene.
Describe the state of every object you see within the PDDL domain. This will be used as the initial state of a pddl problem.

## PDDL Domain ##
A state is defined by a set of predicates.
Possible Predicates in Domain: $predicates
Possible objects: $objects
Possible Actions in Domain:
$actions

Initially, $known.

The goal state of the problem is: $goal

You need to provide the initial state based on the image of this problem.
return you final answers in <FINAL>your final predicates</FINAL>""")
#: what goes back to the model with an unusable answer
RETRY = Template("Your answer cannot be used: $error. Give the whole state again, in <FINAL>[[predicate, object, "
                 "...], ...]</FINAL>, with only the predicates and objects listed above.")


class PerceptionError(SctError):
    """Perception gave no usable state."""

    tool_kind = "perception"


def perception_prompt(task: Task, scene: str = SCENE) -> str:
    """The paper's perception prompt for ``task``."""
    domain = task.domain
    actions = "\n".join(
        f"- [{', '.join((s.name, *(p.name.lstrip('?') for p in s.parameters)))}]: requires "
        f"{format_condition(s.precondition)[1:-1].replace('?', '')}" for s in domain.actions.values())
    known = known_facts(task)
    return PERCEPTION_PROMPT.substitute(
        scene=scene, predicates=", ".join(perceivable_predicates(domain)), objects=", ".join(sorted(task.objects)),
        actions=actions, known=f"these facts hold: {format_state(sorted(known))[1:-1]}" if known else "nothing is known",
        goal=format_condition(task.problem.goal)[1:-1])


def image_url(image: Any) -> str:
    """``image`` (a path, PNG/JPEG bytes, an H x W x 3 uint8 array) as a ``data:`` URL."""
    if isinstance(image, (str, Path)):
        path = Path(image)
        if not path.is_file():
            raise PerceptionError(f"image {str(path)!r}: no such file")
        image = path.read_bytes()
    if isinstance(image, (bytes, bytearray)):
        data = bytes(image)
        kinds = {b"\x89PNG\r\n\x1a\n": "png", b"\xff\xd8\xff": "jpeg"}
        kind = next((k for magic, k in kinds.items() if data.startswith(magic)), None)
        if kind is None:
            raise PerceptionError("image: the bytes are neither PNG nor JPEG")
        return f"data:image/{kind};base64,{base64.b64encode(data).decode()}"
    import numpy as np
    from PIL import Image

    array = np.asarray(image)
    if array.dtype != np.uint8 or array.ndim != 3 or array.shape[2] != 3:
        raise PerceptionError(f"image: expected a path, PNG/JPEG bytes or a uint8 H x W x 3 array, "
                              f"got {type(image).__name__} {getattr(array, 'dtype', '')} {getattr(array, 'shape', '')}")
    buffer = io.BytesIO()
    Image.fromarray(array).save(buffer, format="PNG")
    return image_url(buffer.getvalue())


def read_answer(text: str, task: Task) -> State:
    """The perceived atoms in a model's answer; ``PerceptionError`` says what is wrong with it."""
    final = extract_final_answer(text)
    if final is None:
        raise PerceptionError("it has no <FINAL>...</FINAL>")
    try:
        atoms = read_state_list(f"<FINAL>{final}</FINAL>", task)
    except SctError as exc:
        raise PerceptionError(str(exc)) from None
    errors = [error for atom in sorted(atoms) if (error := vocabulary_error(atom, task))]
    if errors:
        raise PerceptionError("; ".join(errors[:3]) + (f" (and {len(errors) - 3} more)" if len(errors) > 3 else ""))
    return atoms


class VlmPerception:
    """The ``vlm`` perception backend of one ``Sct`` (see the module docstring)."""

    name = "vlm"

    def __init__(self, sct: "Sct", retries: int = 2):
        self.sct, self.retries = sct, retries

    def perceive(self, task: Task, *, model: str | None = None, image: Any = None, scene: str = SCENE,
                 noise: PerceptionNoise | None = None, trial: int = 0, **options: Any) -> State:
        if model is None:
            raise PerceptionError("the vlm perception backend needs a vision model: model=SPEC (a litellm model "
                                  "string such as openai/gpt-4o, or a registered model)")
        if image is None:
            raise PerceptionError("the vlm perception backend needs an image: image=PATH, PNG/JPEG bytes or a uint8 "
                                  "H x W x 3 array")
        chat = self.sct.model(model)
        messages: list[dict[str, Any]] = [{"role": "user", "content": [
            {"type": "text", "text": perception_prompt(task, scene)},
            {"type": "image_url", "image_url": {"url": image_url(image)}}]}]
        errors = []
        for _ in range(self.retries + 1):
            answer = reply_texts(chat.chat(messages, **options))[0]
            try:
                state = known_facts(task) | read_answer(answer, task)
            except PerceptionError as exc:
                errors.append(str(exc))
                messages += [{"role": "assistant", "content": answer},
                             {"role": "user", "content": RETRY.substitute(error=exc)}]
                continue
            return noise.apply(state, task, trial) if noise else state
        raise PerceptionError(f"the vision model {model} gave no usable state in {len(errors)} answers; the last: "
                              f"{errors[-1]}")
