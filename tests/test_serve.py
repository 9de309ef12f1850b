"""``sct serve`` (plugins/sct_hf) over real HTTP on 127.0.0.1, reached through litellm.

A tiny model is built in a temporary directory, served by ``sct serve`` in a subprocess, and
called with ``LiteLLMModel("openai/tiny", api_base=...)``: the same path as vLLM or Ollama.
"""

from __future__ import annotations

import asyncio
import json
import urllib.error
import urllib.request

import pytest
from click.testing import CliRunner

from sct_cli.main import cli
from sct_hf import HFModel, build_tiny_model
from sct_hf.batching import Batcher
from sct_hf.launch import launch_server
from sct_hf.local import ChatRequestError
from sct_litellm import LiteLLMModel, ModelCallError
from sct_tools.plugin import validate_tool

CORPUS = ["(on a b) (clear a) (ontable b)", "<FINAL>[[unstack, a, b], [put-down, a]]</FINAL>", "stack unstack plan"]


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory):
    return build_tiny_model(tmp_path_factory.mktemp("serve") / "tiny", CORPUS, hidden_size=32, num_heads=2,
                            max_position_embeddings=512)


@pytest.fixture(scope="module")
def server(model_dir):
    process, url = launch_server(model_dir)
    yield url
    process.terminate()
    process.wait(timeout=10)


def tiny(url: str, **kwargs) -> LiteLLMModel:
    return LiteLLMModel("openai/tiny", api_base=url, api_key="x", **kwargs)


def get_json(url: str) -> dict:
    with urllib.request.urlopen(url, timeout=10) as response:
        return json.loads(response.read())


def test_models_endpoint_lists_the_served_model(server):
    assert [m["id"] for m in get_json(server + "/models")["data"]] == ["tiny"]
    health = get_json(server.removesuffix("/v1") + "/health")
    assert (health["status"], health["model"]) == ("ok", "tiny")
    assert health["batches"] <= health["requests"]


def test_chat_through_litellm_over_http_records_usage(server):
    model = tiny(server)
    response = model.chat([{"role": "user", "content": "unstack a b"}], max_tokens=5, temperature=0)
    assert isinstance(response.choices[0].message.content, str)
    assert response.choices[0].finish_reason in ("stop", "length")
    # prompt: <|user|> \n unstack " a" " b" </s> \n <|assistant|> \n (the template's newlines are tokens)
    assert (response.usage.prompt_tokens, response.model) == (9, "tiny")
    assert 1 <= response.usage.completion_tokens <= 5
    (call,) = model.usage.calls
    assert (call.prompt_tokens, call.completion_tokens, call.attempts, call.cached) == (
        9, response.usage.completion_tokens, 1, False)


def test_tool_schema_reaches_the_chat_template(server):
    schema = validate_tool(None).openai_schema()
    model = tiny(server)
    messages = [{"role": "user", "content": "unstack a b"}]
    with_tools = model.chat(messages, max_tokens=2, tools=[schema])
    hidden = model.chat(messages, max_tokens=2, tools=[schema], tool_choice="none")
    assert with_tools.usage.prompt_tokens > hidden.usage.prompt_tokens == 9


def test_second_identical_call_is_served_from_the_cache(server, tmp_path):
    messages = [{"role": "user", "content": "stack a b"}]
    first = tiny(server, cache_dir=tmp_path).chat(messages, max_tokens=4, temperature=0)
    dead = tiny("http://127.0.0.1:9/v1", cache_dir=tmp_path, max_retries=0)  # nothing listens: no HTTP
    again = dead.chat(messages, max_tokens=4, temperature=0)
    assert again.choices[0].message.content == first.choices[0].message.content
    assert again.usage.completion_tokens == first.usage.completion_tokens
    assert dead.usage.calls[0].cached


def test_batch_with_concurrency_matches_one_by_one(server):
    conversations = [[{"role": "user", "content": f"unstack a b {word}"}] for word in ("plan", "stack", "clear", "on")]
    model = tiny(server)
    batched = model.batch(conversations, concurrency=4, max_tokens=4, temperature=0)
    single = [model.chat(c, max_tokens=4, temperature=0) for c in conversations]
    assert [r.choices[0].message.content for r in batched] == [r.choices[0].message.content for r in single]
    assert len(model.usage.calls) == 8


def test_server_errors_reach_the_caller_as_one_line(server):
    with pytest.raises(ModelCallError, match=r"^model 'openai/other': NotFoundError: .*this server serves 'tiny'"):
        LiteLLMModel("openai/other", api_base=server, api_key="x").chat([{"role": "user", "content": "a"}])
    with pytest.raises(ModelCallError, match="more than the model's context of 512 tokens"):
        tiny(server).chat([{"role": "user", "content": "a"}], max_tokens=1000)
    model = tiny(server)
    with pytest.raises(ModelCallError, match=r"BadRequestError: messages\[0\] needs a 'role'"):
        model.chat([{"role": "robot", "content": "a"}])


def test_streaming_and_bad_bodies_get_openai_errors(server):
    request = urllib.request.Request(server + "/chat/completions", data=b'{"messages": 3}', method="POST")
    with pytest.raises(urllib.error.HTTPError) as info:
        urllib.request.urlopen(request, timeout=10)
    assert info.value.code == 400
    assert json.loads(info.value.read())["error"]["message"] == "the request needs 'messages', a list of chat messages"


def test_models_check_and_chat_commands_against_the_server(server):
    runner = CliRunner()
    checked = runner.invoke(cli, ["models", "check", f"openai/tiny@{server}"])
    assert checked.exit_code == 0 and json.loads(checked.stdout)["api_base"] == server
    chatted = runner.invoke(cli, ["models", "chat", f"openai/tiny@{server}", "unstack a b", "--max-tokens", "3",
                                  "--json"])
    assert chatted.exit_code == 0
    assert json.loads(chatted.stdout)["usage"]["prompt_tokens"] == 9


def test_serve_refuses_a_directory_that_is_not_a_model(tmp_path):
    result = CliRunner().invoke(cli, ["serve", str(tmp_path)])
    assert result.exit_code == 2
    assert result.stderr == f"error: {tmp_path}: not a Hugging Face model directory (no config.json there)\n"


def test_requests_that_arrive_together_are_generated_together(model_dir):
    model = HFModel(model_dir).load()
    short = [[{"role": "user", "content": f"unstack a {w}"}] for w in ("b", "plan", "clear")]
    too_long = [{"role": "user", "content": "stack " * 600}]

    async def scenario():
        batcher = Batcher(model, max_batch=8)
        batcher.start()
        requests = [(m, {"max_tokens": 4, "temperature": 0}) for m in short]
        requests.append((short[0], {"max_tokens": 3, "temperature": 0}))  # other options
        requests.append((short[1], {"max_tokens": 4, "temperature": 1.0, "seed": 3}))  # seeded: alone
        prompts = [await batcher.encode(m, **options) for m, options in requests]
        results = await asyncio.gather(*(batcher.generate(p, **o) for p, (_, o) in zip(prompts, requests)))
        with pytest.raises(ChatRequestError, match="more than the model's context"):  # refused before any batch
            await batcher.chat(too_long, max_tokens=4, temperature=0)
        await batcher.stop()
        return batcher.batch_sizes, results

    sizes, results = asyncio.run(scenario())
    assert sizes == [3, 1, 1]
    expected = [model.chat(m, max_tokens=4, temperature=0) for m in short]
    assert [r.choices[0].message for r in results[:3]] == [e.choices[0].message for e in expected]
    assert results[3].usage.completion_tokens <= 3
    alone = model.chat(short[1], max_tokens=4, temperature=1.0, seed=3)
    assert results[4].choices[0].message == alone.choices[0].message


def test_a_failing_batch_is_rerun_one_request_at_a_time(model_dir, monkeypatch):
    model = HFModel(model_dir).load()
    conversations = [[{"role": "user", "content": f"stack a {w}"}] for w in ("b", "b plan", "clear")]
    generate_batch = model.generate_batch

    def failing_on_plan(prompts, listeners, **options):  # a failure of one request's own (out of memory, ...)
        if any(len(p.ids) == 10 for p in prompts):
            raise RuntimeError("out of memory")
        return generate_batch(prompts, listeners, **options)

    monkeypatch.setattr(model, "generate_batch", failing_on_plan)

    async def scenario():
        batcher = Batcher(model, max_batch=8)
        batcher.start()
        prompts = [await batcher.encode(m, max_tokens=3, temperature=0) for m in conversations]
        assert [len(p.ids) for p in prompts] == [9, 10, 9]
        results = await asyncio.gather(*(batcher.generate(p, max_tokens=3, temperature=0) for p in prompts),
                                       return_exceptions=True)
        await batcher.stop()
        return batcher.batch_sizes, results

    sizes, results = asyncio.run(scenario())
    assert sizes == [3, 1, 1, 1]
    assert isinstance(results[1], RuntimeError)
    assert [r.usage.prompt_tokens for r in (results[0], results[2])] == [9, 9]


def test_valid_requests_batch_without_a_failing_one(model_dir):
    model = HFModel(model_dir).load()
    conversations = [[{"role": "user", "content": f"stack a {w}"}] for w in ("b", "plan", "clear", "on", "a")]

    async def scenario():
        batcher = Batcher(model, max_batch=4)
        batcher.start()
        # encoded first (in a worker thread, as the server does), so that all five wait together
        prompts = [await batcher.encode(m, max_tokens=3, temperature=0) for m in conversations]
        replies = await asyncio.gather(*(batcher.generate(p, max_tokens=3, temperature=0) for p in prompts))
        await batcher.stop()
        return batcher.batch_sizes, replies

    sizes, replies = asyncio.run(scenario())
    assert sizes == [4, 1]
    assert [r.usage.prompt_tokens for r in replies] == [9, 9, 9, 9, 9]


@pytest.mark.slow  # a second server in a child process, for a model that records its style (about 10 s of CPU)
def test_a_served_model_tells_sct_clients_its_prompt_style(model_dir, tmp_path):
    import shutil

    from sct_eval.runner import prompt_style_of, prompt_style_record
    from sct_sdk.prompts import record_prompt_style

    compact = shutil.copytree(model_dir, tmp_path / "compact")
    record_prompt_style(compact, "compact")
    process, url = launch_server(compact)
    try:
        assert get_json(url + "/models")["data"][0]["prompt_style"] == "compact"
        model = LiteLLMModel("openai/compact", api_base=url, api_key="x")
        assert prompt_style_of(model) == "paper"  # before the check nothing is known
        assert model.check()["prompt_style"] == "compact"
        assert prompt_style_of(model) == "compact"
        assert prompt_style_record(model) == {"style": "compact", "recorded": True}
    finally:
        process.terminate()
        process.wait(timeout=10)


def test_a_model_without_a_recorded_style_is_listed_without_one(server):
    assert "prompt_style" not in get_json(server + "/models")["data"][0]
