"""Perception (issue 12, item 4 b and c): the ``vlm`` backend against a scripted vision model that
receives the image (good, malformed and out-of-vocabulary answers), and seeded perception noise."""

from __future__ import annotations

import base64
import io
import json
import re
from collections import Counter

import numpy as np
import pytest
from PIL import Image

from sct_robot import (PerceptionError, PerceptionNoise, VlmPerception, image_url, known_facts,
                       perceivable_predicates, perception_prompt)
from sct_sdk import Sct, Task, create_plugin_manager, hookimpl
from sct_sdk.errors import SctError
from sct_sdk.listformat import format_state
from sct_sdk.model import Atom
from sct_sdk.suites import domain_text

SCT = Sct()
PIXELS = np.arange(4 * 6 * 3, dtype=np.uint8).reshape(4, 6, 3)


def suite_task(suite: str, index: int = 0) -> Task:
    problem = SCT.suites.get(suite).task(index).task.problem
    return Task(SCT.parse_domain(domain_text(SCT, problem.domain_name + ".pddl")), problem)


TASK = suite_task("bw-classic")
PERCEIVED = sorted(TASK.problem.init - known_facts(TASK))


class Camera:
    """A scripted vision model: it checks each request carries the prompt and the image, records
    the conversation, and answers from the script."""

    name = "scripted/vlm"

    def __init__(self, *answers: str):
        self.answers, self.requests = list(answers), []

    def chat(self, messages, **options):
        self.requests.append(messages)
        text, image = messages[0]["content"]
        assert text["type"] == "text" and text["text"].startswith("You are given views of")
        header, data = image["image_url"]["url"].split(",", 1)
        assert header == "data:image/png;base64"
        assert np.array_equal(np.asarray(Image.open(io.BytesIO(base64.b64decode(data)))), PIXELS)
        assert self.answers, "the backend asked for more answers than scripted"
        return {"choices": [{"message": {"role": "assistant", "content": self.answers.pop(0)}}]}


def final(atoms) -> str:
    return f"I see the blocks. <FINAL>{format_state(atoms)}</FINAL>"


def perceive(camera: Camera, **options):
    class Models:
        @hookimpl
        def sct_register_models(self, register):
            register(camera)

    sct = Sct(create_plugin_manager(plugins=[Models()]))
    return sct.perception_backends.get("vlm").perceive(TASK, model=camera.name, image=PIXELS, **options), sct


def test_the_prompt_is_the_papers_filled_from_the_task():
    prompt = perception_prompt(TASK, scene="a table with blocks")
    assert prompt.startswith("You are given views of a table with blocks.\nDescribe the state of every object")
    assert "Possible Predicates in Domain: on-table, holding, hand_free, top, above\n" in prompt
    assert f"Possible objects: {', '.join(sorted(TASK.objects))}\n" in prompt
    assert ("- [pick-up, b, t, r]: requires [obj, b], [table, t], [robot, r], [on-table, b, t], [top, b], "
            "[hand_free, r]\n") in prompt
    assert "Initially, these facts hold: [obj, b2], " in prompt and "[robot, r0], [table, t1].\n" in prompt
    assert prompt.endswith("return you final answers in <FINAL>your final predicates</FINAL>")
    assert perceivable_predicates(TASK.domain) == ("on-table", "holding", "hand_free", "top", "above")


def test_a_good_answer_is_the_state_with_the_known_facts():
    camera = Camera(final(PERCEIVED))
    state, _ = perceive(camera)
    assert state == TASK.problem.init and len(camera.requests) == 1


def test_objects_may_be_named_by_the_papers_numbers():
    camera = Camera("<FINAL>" + re.sub(r"\b[btr](\d)", r"\1", format_state(PERCEIVED)) + "</FINAL>")  # [top, 2]
    state, _ = perceive(camera)
    assert state == TASK.problem.init


def test_a_bad_answer_goes_back_with_its_error():
    camera = Camera("The blocks are stacked.", final(PERCEIVED))
    state, _ = perceive(camera)
    assert state == TASK.problem.init
    retry = camera.requests[1]
    assert [m["role"] for m in retry] == ["user", "assistant", "user"]
    assert retry[1]["content"] == "The blocks are stacked."
    assert retry[2]["content"].startswith("Your answer cannot be used: it has no <FINAL>...</FINAL>. Give the whole")


@pytest.mark.parametrize("answer, error", [
    (final([Atom("obj", ("b2",))]), "(obj b2): 'obj' is not a predicate to perceive (those are on-table, holding, "
                                    "hand_free, top, above)"),
    ("<FINAL>[[top, b2, b3]]</FINAL>", "(top b2 b3) has 2 argument(s); 'top' takes 1"),
    ("<FINAL>[[top, b9]]</FINAL>", "(top b9) names the unknown object 'b9'"),
    ("<FINAL>[[top, b2</FINAL>", "line 1: the list is not closed (missing ']')"),
])
def test_after_two_retries_perception_gives_up_and_says_why(answer, error):
    camera = Camera(answer, answer, answer)
    with pytest.raises(PerceptionError) as info:
        perceive(camera)
    assert str(info.value).startswith("the vision model scripted/vlm gave no usable state in 3 answers; the last: ")
    assert error in str(info.value) and len(camera.requests) == 3


def test_the_backend_needs_a_model_an_image_it_can_read():
    backend = VlmPerception(SCT)
    with pytest.raises(PerceptionError, match="needs a vision model: model=SPEC"):
        backend.perceive(TASK, image=PIXELS)
    with pytest.raises(PerceptionError, match="needs an image: image=PATH"):
        backend.perceive(TASK, model="scripted/vlm")
    with pytest.raises(PerceptionError, match="image: the bytes are neither PNG nor JPEG"):
        image_url(b"GIF89a")
    with pytest.raises(PerceptionError, match="image 'nowhere.png': no such file"):
        image_url("nowhere.png")
    with pytest.raises(PerceptionError, match="got ndarray float32 \\(4, 6, 3\\)"):
        image_url(PIXELS.astype(np.float32))


def test_perceive_scene_passes_the_backends_options(tmp_path):
    view = tmp_path / "view.png"
    Image.fromarray(PIXELS).save(view)
    _, sct = perceive(Camera(final(PERCEIVED)))
    sct.models.get("scripted/vlm").answers.append(final(PERCEIVED))
    domain, problem = SCT.write_domain(TASK.domain), SCT.write_problem(TASK.problem, TASK.domain)
    result = sct.tools.get("perceive_scene").invoke(
        {"domain": domain, "problem": problem, "backend": "vlm",
         "options": {"model": "scripted/vlm", "image": str(view)}})
    assert result.ok and result.value["state"] == [[a.predicate, *a.args] for a in sorted(TASK.problem.init)]
    missing = sct.tools.get("perceive_scene").invoke({"domain": domain, "problem": problem, "backend": "vlm"})
    error = json.loads(missing.text())["error"]
    assert not missing.ok and error["kind"] == "perception" and "needs a vision model" in error["message"]


# --- noise ---------------------------------------------------------------------------------------
BIG = suite_task("bw-hard", 3)


def test_no_noise_is_the_state_itself():
    assert PerceptionNoise().apply(BIG.problem.init, BIG) == BIG.problem.init


def test_every_kind_of_noise_at_rate_one():
    init, known = BIG.problem.init, known_facts(BIG)
    assert PerceptionNoise(drop=1.0).apply(init, BIG) == known  # known facts are never dropped
    swapped = PerceptionNoise(swap=1.0).apply(init, BIG)
    assert {a for a in swapped - known if len(a.args) == 2} == {
        Atom(a.predicate, a.args[::-1]) for a in init - known if len(a.args) == 2}
    assert {a for a in swapped if len(a.args) < 2} == {a for a in init if len(a.args) < 2}
    added = PerceptionNoise(add=1.0).apply(init, BIG) - init
    assert len(added) == len(init - known)  # one false atom per perceived atom (none failed to draw here)
    assert {a.predicate for a in added} <= set(perceivable_predicates(BIG.domain))
    assert all(arg in BIG.objects for atom in added for arg in atom.args)


def test_noise_is_seeded_and_near_its_rate():
    noise = PerceptionNoise(drop=0.2, add=0.1, swap=0.1, seed=7)
    assert noise.apply(BIG.problem.init, BIG, trial=3) == noise.apply(BIG.problem.init, BIG, trial=3)
    assert noise.apply(BIG.problem.init, BIG, trial=3) != noise.apply(BIG.problem.init, BIG, trial=4)
    perceived = BIG.problem.init - known_facts(BIG)
    dropped = Counter()
    for trial in range(200):
        dropped["missing"] += len(perceived - PerceptionNoise(drop=0.2, seed=1).apply(BIG.problem.init, BIG, trial))
    assert 0.17 < dropped["missing"] / (200 * len(perceived)) < 0.23


@pytest.mark.parametrize("text, message", [
    ("drop=1.5", "perception noise 'drop': 1.5 is not a rate in [0, 1]"),
    ("blur=0.1", "perception noise 'blur=0.1': write NAME=VALUE with NAME one of drop, add, swap, seed"),
    ("add=lots", "perception noise 'add=lots': 'lots' is not a number"),
])
def test_noise_specs_are_checked(text, message):
    with pytest.raises(SctError) as info:
        PerceptionNoise.parse(text)
    assert str(info.value) == message


def test_noise_specs_parse():
    assert PerceptionNoise.parse("drop=0.1, swap=0.05,seed=3") == PerceptionNoise(drop=0.1, swap=0.05, seed=3)


def test_vlm_noise_is_applied_after_the_answer_is_read():
    state, _ = perceive(Camera(final(PERCEIVED)), noise=PerceptionNoise(drop=1.0))
    assert state == known_facts(TASK)
