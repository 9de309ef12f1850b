"""``sct eval`` on models that generate batches (``chat_batch`` + ``max_batch``): local HF models.

Batched greedy evaluation must give the records one call per task gives, in
ceil(n / max_batch) ``generate`` calls; a failing batch is run again one task at a time; a run
killed between batches resumes; a hung batch times out as a whole.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import pytest

from sct_sdk import Sct, SctError

from sct_eval import EvalOptions, Method, evaluate
from sct_eval.sources import load_tasks

from .test_eval_models import Oracle, ScriptedModel, final, scripted_sct

N = 6
MAX_BATCH = 4
OPTIONS = EvalOptions(max_tokens=12)


class Killed(BaseException):
    """What a kill looks like to the evaluation: not an ``Exception``, so not a scored outcome."""


@pytest.fixture(scope="module")
def prompts() -> list[list[dict]]:
    """The direct prompts of the first ``N`` bw-classic tasks, in task order."""
    return [Method("direct").messages(t.task) for t in load_tasks(Sct(), "bw-classic", N, 0)]


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory, prompts) -> Path:
    """A tiny model whose weight matrices are drawn wide (std 0.3): at the usual 0.02 its greedy
    reply is the same for every prompt, which would hide replies handed to the wrong task."""
    torch = pytest.importorskip("torch")
    from transformers import AutoModelForCausalLM

    from sct_hf import build_tiny_model

    texts = [m["content"] for messages in prompts for m in messages]
    path = build_tiny_model(tmp_path_factory.mktemp("tiny") / "tiny", texts, hidden_size=32, num_layers=2,
                            num_heads=2, max_position_embeddings=2048)
    model = AutoModelForCausalLM.from_pretrained(path)
    torch.manual_seed(1)
    with torch.no_grad():
        for weight in model.parameters():
            if weight.dim() == 2:
                weight.normal_(0.0, 0.3)
    model.save_pretrained(path)
    return path


def hf_model(model_dir: Path, name: str, max_batch: int = MAX_BATCH) -> tuple[Any, list[int]]:
    """A local model called ``name`` and the sizes of its ``chat_batch`` calls (one per ``generate``)."""
    from sct_hf import HFModel

    model = HFModel(model_dir, name=name)
    model.max_batch = max_batch
    sizes: list[int] = []
    inner = model.chat_batch

    def chat_batch(conversations: list[list[dict]], **options: Any) -> list[Any]:
        sizes.append(len(conversations))
        return inner(conversations, **options)

    model.chat_batch = chat_batch  # ``chat`` goes through it too
    return model, sizes


def answers(records: list[dict]) -> dict[str, tuple]:
    """What a record says about the answer, by task."""
    return {r["task"]: (r["completion"], r["completion_tokens"], r["prompt_tokens"], r["category"]) for r in records}


@pytest.fixture(scope="module")
def single(model_dir, tmp_path_factory) -> dict[str, tuple]:
    """The records of one ``generate`` per task."""
    model, sizes = hf_model(model_dir, "single", max_batch=1)
    result = evaluate(scripted_sct(model), ["single"], ["bw-classic"], [Method("direct")],
                      tmp_path_factory.mktemp("single"), n=N, options=OPTIONS, plots=False)
    assert sizes == [1] * N
    assert len({r["completion"] for r in result.records}) == N  # each task its own reply
    return answers(result.records)


def test_batched_greedy_records_are_those_of_single_calls(model_dir, single, tmp_path: Path):
    model, sizes = hf_model(model_dir, "batched")
    result = evaluate(scripted_sct(model), ["batched"], ["bw-classic"], [Method("direct")], tmp_path, n=N,
                      options=OPTIONS, plots=False)
    assert answers(result.records) == single
    assert sizes == [MAX_BATCH, N - MAX_BATCH] and len(sizes) == math.ceil(N / MAX_BATCH)
    assert len({r["prompt_tokens"] for r in result.records}) > 1  # the batches were padded
    assert all(r["category"] is not None for r in result.records)  # an untrained model solves nothing


def test_a_failing_batch_is_run_again_one_task_at_a_time(model_dir, single, prompts, tmp_path: Path):
    from sct_hf import ChatRequestError

    bad = min(prompts, key=lambda messages: sum(len(m["content"]) for m in messages))  # in the first batch
    model, sizes = hf_model(model_dir, "flaky")
    inner = model.chat_batch

    def chat_batch(conversations: list[list[dict]], **options: Any) -> list[Any]:
        if bad in conversations:
            raise ChatRequestError("this prompt breaks the model")
        return inner(conversations, **options)

    model.chat_batch = chat_batch
    result = evaluate(scripted_sct(model), ["flaky"], ["bw-classic"], [Method("direct")], tmp_path, n=N,
                      options=OPTIONS, plots=False)
    assert sizes == [1] * (MAX_BATCH - 1) + [N - MAX_BATCH]  # the bad batch never reached generate
    bad_task = f"bw-classic-{prompts.index(bad):04d}"
    got = answers(result.records)
    by_task = {r["task"]: r for r in result.records}
    assert (by_task[bad_task]["category"], by_task[bad_task]["detail"]) == (
        "model-error", "ChatRequestError: this prompt breaks the model")
    assert {task: a for task, a in got.items() if task != bad_task} == {
        task: a for task, a in single.items() if task != bad_task}


def test_a_run_killed_after_a_batch_resumes_without_duplicates(model_dir, single, tmp_path: Path):
    model, sizes = hf_model(model_dir, "killed")
    inner = model.chat_batch

    def chat_batch(conversations: list[list[dict]], **options: Any) -> list[Any]:
        if sizes:  # the first batch is done (and logged): die in the second
            raise Killed()
        return inner(conversations, **options)

    model.chat_batch = chat_batch
    sct = scripted_sct(model)
    with pytest.raises(Killed):
        evaluate(sct, ["killed"], ["bw-classic"], [Method("direct")], tmp_path, n=N, options=OPTIONS, plots=False)
    assert len((tmp_path / "results.jsonl").read_text().splitlines()) == MAX_BATCH

    model.chat_batch = inner
    sizes.clear()
    result = evaluate(sct, ["killed"], ["bw-classic"], [Method("direct")], tmp_path, n=N, options=OPTIONS,
                      plots=False)
    assert result.ran == N - MAX_BATCH and sizes == [N - MAX_BATCH]
    assert answers(result.records) == single
    ids = [json.loads(line)["id"] for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert len(ids) == len(set(ids)) == N


class BatchingModel(ScriptedModel):
    """A scripted model with ``chat_batch``: each batch's task indices are kept in ``batches``."""

    def __init__(self, *args: Any, max_batch: int = 2, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.max_batch = max_batch
        self.batches: list[list[int]] = []

    def chat_batch(self, conversations: list[list[dict]], **options: Any) -> list[Any]:
        self.batches.append([self.oracle.lookup(messages).index for messages in conversations])
        return [self.chat(messages, **options) for messages in conversations]


@pytest.fixture(scope="module")
def oracle() -> Oracle:
    return Oracle(Sct(), {"bw-classic": 4})


def test_a_hung_batch_times_out_as_a_whole(oracle, tmp_path: Path):
    def answer(info, sample):
        if info.index == 1:
            time.sleep(3)
        return final(info.plan)

    model = BatchingModel("hangs", oracle, answer)
    started = time.perf_counter()
    result = evaluate(scripted_sct(model), ["hangs"], ["bw-classic"], [Method("direct")], tmp_path, n=4,
                      options=EvalOptions(timeout=0.3), plots=False)
    assert time.perf_counter() - started < 2.5
    hung = next(batch for batch in model.batches if 1 in batch)
    assert len(model.batches) == 2 and len(hung) == 2
    for record in result.records:
        if record["index"] in hung:
            assert (record["category"], record["detail"]) == ("model-error", "timeout: no reply within 0.3 s")
        else:
            assert record["success"]


def test_majority_vote_batches_the_samples(oracle, tmp_path: Path):
    model = BatchingModel("voter", oracle, lambda info, sample: final(info.plan), max_batch=4)
    result = evaluate(scripted_sct(model), ["voter"], ["bw-classic"], [Method("majority-vote", 3)], tmp_path, n=2,
                      plots=False)
    assert [len(batch) for batch in model.batches] == [4, 2]
    assert all(o["temperature"] == 0.7 for o in model.options)
    assert all(r["success"] and r["votes"] == 3 and len(r["samples"]) == 3 for r in result.records)


def test_a_bad_max_batch_is_refused_before_any_call(oracle, tmp_path: Path):
    model = BatchingModel("odd", oracle, lambda info, sample: final(info.plan), max_batch=0)
    with pytest.raises(SctError, match="^model 'odd': max_batch must be a positive integer, not 0$"):
        evaluate(scripted_sct(model), ["odd"], ["bw-classic"], [Method("direct")], tmp_path, n=2, plots=False)
    assert model.options == []
