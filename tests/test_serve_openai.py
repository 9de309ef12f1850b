"""``sct serve`` hardened for real clients (issue 14, items 1-6), through the official ``openai``
client and raw HTTP: client errors are 400 naming the field, stop sequences end generation,
abandoned requests stop, large requests are refused early, every error is OpenAI-shaped JSON,
and replies stream as OpenAI chunks (also through litellm).
"""

from __future__ import annotations

import asyncio
import json
import shutil
import socket
import time
import urllib.error
import urllib.request

import openai
import pytest

from sct_hf import ChatRequestError, HFModel, build_tiny_model
from sct_hf.batching import Batcher
from sct_hf.launch import launch_server
from sct_hf.stopping import Listener
from sct_hf.streaming import stream_reply

CORPUS = ["(on a b) (clear a) (ontable b)", "<FINAL>[[unstack, a, b], [put-down, a]]</FINAL>", "stack unstack plan"]
USER = [{"role": "user", "content": "unstack a b"}]
TOOL = {"type": "function", "function": {"name": "validate_plan", "parameters": {"type": "object", "properties": {}}}}


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory):
    return build_tiny_model(tmp_path_factory.mktemp("serve-openai") / "tiny", CORPUS, hidden_size=32, num_heads=2,
                            max_position_embeddings=512)


@pytest.fixture(scope="module")
def server(model_dir):
    process, url = launch_server(model_dir, "--max-body-mb", "1")
    yield url
    process.terminate()
    process.wait(timeout=10)


@pytest.fixture(scope="module")
def client(server):
    return openai.OpenAI(base_url=server, api_key="x", max_retries=0, timeout=60)


def request(url: str, body: bytes | None = None, method: str = "POST") -> tuple[int, str, dict]:
    """Status, content type and JSON body of one raw HTTP request."""
    try:
        with urllib.request.urlopen(urllib.request.Request(url, data=body, method=method), timeout=60) as response:
            return response.status, response.headers["content-type"], json.loads(response.read())
    except urllib.error.HTTPError as error:
        return error.code, error.headers["content-type"], json.loads(error.read())


def health(server: str) -> dict:
    return request(server.removesuffix("/v1") + "/health", method="GET")[2]


@pytest.mark.parametrize(("options", "param", "message"), [
    ({"stop": 5}, "stop", "stop: must be a string or a list of at most 4 strings, none of them empty, got 5"),
    ({"stop": [1]}, "stop", "stop: must be a string or a list of at most 4 strings, none of them empty, got [1]"),
    ({"tool_choice": ["required"]}, "tool_choice", (
        'tool_choice: must be "none", "auto", "required" or {"type": "function", "function": {"name": ...}}, '
        "got ['required']")),
    ({"seed": "abc"}, "seed", "seed: input should be a valid integer, got 'abc'"),
    ({"seed": 2**70}, "seed", "seed: input should be less than 9223372036854775808, got 1180591620717411303424"),
    ({"tools": "notalist"}, "tools", "tools: input should be a valid list, got 'notalist'"),
    ({"tools": [1, 2]}, "tools[0]", "tools[0]: input should be a valid dictionary, got 1"),
    ({"max_tokens": True}, "max_tokens", "max_tokens: input should be a valid integer, got True"),
    ({"temperature": True}, "temperature", "temperature: input should be a valid number, got True"),
    ({"n": 20000}, "n", "n: input should be less than or equal to 128, got 20000"),
    ({"tool_choice": "required"}, "tool_choice", "tool_choice: 'required' needs tools"),
    ({"response_format": {"type": "json_object"}}, "response_format", (
        "response_format: only {'type': 'text'} is supported; this server does not constrain replies to JSON, "
        "got {'type': 'json_object'}")),
])
def test_client_errors_are_400_naming_the_field(client, options, param, message):
    with pytest.raises(openai.BadRequestError) as info:
        client.chat.completions.create(model="tiny", messages=USER, **{"max_tokens": 2, **options})
    assert info.value.status_code == 400
    assert (info.value.body["message"], info.value.body["param"]) == (message, param)


@pytest.mark.parametrize(("call", "message"), [
    ("not a call", "messages[0].tool_calls[0] needs a 'function' with a 'name'"),
    ({"id": "c", "type": "function", "function": {}}, "messages[0].tool_calls[0] needs a 'function' with a 'name'"),
])
def test_malformed_tool_calls_in_the_history_are_400(client, call, message):
    with pytest.raises(openai.BadRequestError, match=message.replace("[", r"\[").replace("]", r"\]")):
        client.chat.completions.create(model="tiny", max_tokens=2,
                                       messages=[{"role": "assistant", "content": "x", "tool_calls": [call]}])
    assert client.chat.completions.create(model="tiny", messages=USER, max_tokens=1).usage.completion_tokens == 1


def test_stop_sequences_end_generation_and_count_only_what_was_returned(client):
    free = client.chat.completions.create(model="tiny", messages=USER, max_tokens=12, temperature=0, logprobs=True)
    tokens = [t.token for t in free.choices[0].logprobs.content]
    assert "".join(tokens) == free.choices[0].message.content and free.usage.completion_tokens == 12
    stop = tokens[2] + tokens[3]
    needed = next(k for k in range(1, 13) if stop in "".join(tokens[:k]))  # the token that completes the stop
    stopped = client.chat.completions.create(model="tiny", messages=USER, max_tokens=60, temperature=0, stop=[stop])
    text = "".join(tokens)
    assert stopped.choices[0].message.content == text[: text.index(stop)]
    assert (stopped.choices[0].finish_reason, stopped.usage.completion_tokens) == ("stop", needed)


def test_a_cancelled_listener_ends_its_rows_in_the_batch(model_dir):
    model = HFModel(model_dir).load()
    prompts = [model.encode(m, max_tokens=300, temperature=0) for m in (USER, [{"role": "user", "content": "stack"}])]
    deltas = []
    listener = Listener()

    def on_text(index: int, delta: str) -> None:
        deltas.append(delta)
        if len(deltas) == 3:
            listener.cancelled.set()

    listener.on_text = on_text
    abandoned, kept = model.generate_batch(prompts, [listener, Listener()], max_tokens=300, temperature=0)
    assert abandoned.usage.completion_tokens <= 4 < kept.usage.completion_tokens


def test_a_request_cancelled_by_its_caller_stops_generating(model_dir, monkeypatch):
    model = HFModel(model_dir).load()
    generated = []
    generate_batch = model.generate_batch

    def recording(prompts, listeners, **options):
        replies = generate_batch(prompts, listeners, **options)
        generated.extend(r.usage.completion_tokens for r in replies)
        return replies

    monkeypatch.setattr(model, "generate_batch", recording)

    async def scenario():
        batcher = Batcher(model)
        batcher.start()
        started = asyncio.Event()
        prompt = await batcher.encode(USER, max_tokens=400, temperature=0)
        dropped = asyncio.ensure_future(batcher.generate(prompt, on_text=lambda i, d: started.set(),
                                                         max_tokens=400, temperature=0))
        await started.wait()
        dropped.cancel()
        short = await batcher.chat(USER, max_tokens=4, temperature=0)
        await batcher.stop()
        return batcher.cancelled, short

    cancelled, short = asyncio.run(scenario())
    assert cancelled == 1 and short.usage.completion_tokens == 4
    assert generated[0] < 100 and generated[1] == 4  # the dropped one ended early, long before 400


def test_a_client_that_disconnects_has_its_request_cancelled(server, client):
    before = health(server)["cancelled"]
    host, port = server.removeprefix("http://").removesuffix("/v1").split(":")
    body = json.dumps({"model": "tiny", "messages": USER, "max_tokens": 450, "temperature": 0}).encode()
    with socket.create_connection((host, int(port))) as sock:
        sock.sendall(b"POST /v1/chat/completions HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                     b"Content-Length: %d\r\n\r\n%s" % (len(body), body))
        time.sleep(0.3)
    stream = client.chat.completions.create(model="tiny", messages=USER, max_tokens=450, temperature=0, stream=True)
    next(iter(stream))
    stream.close()
    deadline = time.monotonic() + 20
    while health(server)["cancelled"] < before + 2 and time.monotonic() < deadline:
        time.sleep(0.1)
    assert health(server)["cancelled"] == before + 2
    assert client.chat.completions.create(model="tiny", messages=USER, max_tokens=2).usage.completion_tokens == 2


def test_a_body_over_the_limit_is_413_and_a_long_prompt_is_refused_before_tokenising(server, client):
    status, kind, body = request(server + "/chat/completions", json.dumps(
        {"messages": [{"role": "user", "content": "stack " * 400_000}]}).encode())
    assert (status, kind) == (413, "application/json")
    assert body["error"]["message"] == "the request body is larger than this server's limit of 1048576 bytes"
    start = time.perf_counter()
    with pytest.raises(openai.BadRequestError) as info:
        client.chat.completions.create(model="tiny", messages=[{"role": "user", "content": "stack " * 150_000}])
    assert time.perf_counter() - start < 5
    assert info.value.code == "context_length_exceeded"
    assert info.value.body["message"].startswith("the prompt has 900")
    assert info.value.body["message"].endswith("tokens: more than the model's context of 512 tokens")


def test_a_long_prompt_names_its_length_and_the_context_not_a_max_tokens_never_sent(client):
    with pytest.raises(openai.BadRequestError) as info:
        client.chat.completions.create(model="tiny", messages=[{"role": "user", "content": "stack " * 600}])
    assert info.value.code == "context_length_exceeded" and info.value.param == "messages"
    assert info.value.body["message"] == ("the prompt has 607 tokens: more than the model's context of 512 tokens "
                                          "less one for the reply")
    with pytest.raises(openai.BadRequestError) as info:
        client.chat.completions.create(model="tiny", messages=USER, max_tokens=510)
    assert info.value.body["message"] == "the prompt has 9 tokens and max_tokens is 510: more than the model's " \
                                         "context of 512 tokens"


def test_the_served_model_names_its_context_and_a_max_tokens_past_it_fails_before_the_run(server, client, tmp_path):
    assert client.models.retrieve("tiny").model_extra["max_model_len"] == 512
    assert request(server + "/models", method="GET")[2]["data"][0]["max_model_len"] == 512
    from sct_eval import EvalOptions, Method, evaluate
    from sct_sdk import Sct
    from sct_sdk.errors import SctError

    spec = f"openai/tiny@{server}"
    with pytest.raises(SctError, match=rf"^model '{spec}': --max-tokens 600 leaves no room for the prompt in its "
                                       r"context of 512 tokens"):
        evaluate(Sct(), [spec], ["bw-classic"], [Method("direct")], tmp_path, n=1, options=EvalOptions(max_tokens=600))


def test_errors_are_openai_json_everywhere(server, client):
    assert client.models.retrieve("tiny").id == "tiny"
    with pytest.raises(openai.NotFoundError, match="model 'other' is not served here; this server serves 'tiny'"):
        client.models.retrieve("other")
    status, kind, body = request(server + "/nowhere", method="GET")
    assert (status, kind, body["error"]["code"]) == (404, "application/json", "not_found")
    status, kind, body = request(server + "/chat/completions", method="GET")
    assert (status, kind) == (405, "application/json")
    assert body["error"]["message"] == "GET is not allowed on /v1/chat/completions"
    status, _, body = request(server + "/chat/completions", b"{not json")
    assert (status, body["error"]["message"]) == (400, "the request body is not JSON")


def test_streaming_through_the_openai_client(client):
    whole = client.chat.completions.create(model="tiny", messages=USER, max_tokens=6, temperature=0)
    chunks = list(client.chat.completions.create(model="tiny", messages=USER, max_tokens=6, temperature=0,
                                                 stream=True, stream_options={"include_usage": True}))
    assert chunks[0].choices[0].delta.role == "assistant"
    assert len({c.id for c in chunks}) == 1 and chunks[0].object == "chat.completion.chunk"
    content = "".join(c.choices[0].delta.content or "" for c in chunks if c.choices)
    assert content == whole.choices[0].message.content
    assert [c.choices[0].finish_reason for c in chunks if c.choices][-1] == whole.choices[0].finish_reason
    assert chunks[-1].choices == [] and chunks[-1].usage == whole.usage
    assert all(c.usage is None for c in chunks[:-1])
    plain = list(client.chat.completions.create(model="tiny", messages=USER, max_tokens=3, n=2, stream=True))
    assert {c.choices[0].index for c in plain if c.choices} == {0, 1} and all(c.usage is None for c in plain)


def test_streaming_through_litellm(server, client):
    import litellm

    whole = client.chat.completions.create(model="tiny", messages=USER, max_tokens=5, temperature=0)
    stream = litellm.completion(model="openai/tiny", api_base=server, api_key="x", messages=USER, max_tokens=5,
                                temperature=0, stream=True)
    content = "".join(chunk.choices[0].delta.content or "" for chunk in stream)
    assert content == whole.choices[0].message.content


def test_streamed_tool_calls_come_whole_before_the_finish():
    call = {"id": "call_1", "type": "function", "function": {"name": "validate_plan", "arguments": "{}"}}
    reply = {"choices": [{"index": 0, "message": {"role": "assistant", "content": "Checking.", "tool_calls": [call]},
                          "finish_reason": "tool_calls"}], "usage": {"prompt_tokens": 3, "completion_tokens": 4}}

    class Scripted:  # what ``Batcher.generate`` does, its text fixed
        model = type("Model", (), {"name": "tiny"})

        async def generate(self, prompt, on_text, **options):
            on_text(0, "Check")
            on_text(0, "ing. ")
            return reply

    async def collect():
        return [e async for e in stream_reply(Scripted(), None, {}, include_usage=False)]

    events = b"".join(asyncio.run(collect())).decode().removesuffix("\n\n").split("\n\n")
    assert events[-1] == "data: [DONE]"
    chunks = [json.loads(e.removeprefix("data: ")) for e in events[:-1]]
    deltas = [c["choices"][0]["delta"] for c in chunks]
    assert deltas == [{"role": "assistant", "content": ""}, {"content": "Check"}, {"content": "ing. "},
                      {"tool_calls": [{"index": 0, **call}]}, {}]
    assert chunks[-1]["choices"][0]["finish_reason"] == "tool_calls"


def test_a_required_or_named_tool_call_starts_the_reply(client):
    required = client.chat.completions.create(model="tiny", messages=USER, max_tokens=8, tools=[TOOL],
                                              tool_choice="required")
    assert required.choices[0].message.content.startswith('<tool_call>{"name": "')
    named = client.chat.completions.create(model="tiny", messages=USER, max_tokens=20, temperature=0, tools=[TOOL],
                                           tool_choice={"type": "function", "function": {"name": "validate_plan"}})
    assert named.choices[0].message.content.startswith('<tool_call>{"name": "validate_plan", "arguments": ')
    assert named.usage.completion_tokens == 20
    with pytest.raises(openai.BadRequestError, match="tool_choice: no tool is named 'other'; the tools are "
                                                     "validate_plan"):
        client.chat.completions.create(model="tiny", messages=USER, tools=[TOOL],
                                       tool_choice={"type": "function", "function": {"name": "other"}})


def test_a_template_without_tool_call_blocks_refuses_a_required_call(model_dir, tmp_path):
    copy = shutil.copytree(model_dir, tmp_path / "plain")
    (copy / "chat_template.jinja").write_text("{% for m in messages %}{{ m['content'] }}{% endfor %}")
    with pytest.raises(ChatRequestError, match="tool_choice: the model's chat template writes no <tool_call> blocks"):
        HFModel(copy).chat(USER, max_tokens=4, tools=[TOOL], tool_choice="required")


def test_logprobs_are_returned_for_every_generated_token(client):
    reply = client.chat.completions.create(model="tiny", messages=USER, max_tokens=5, temperature=0, logprobs=True,
                                           top_logprobs=3)
    content = reply.choices[0].logprobs.content
    assert len(content) == reply.usage.completion_tokens == 5
    assert all(len(t.top_logprobs) == 3 and t.logprob <= 0 for t in content)
    assert all(t.top_logprobs[0].logprob >= t.logprob for t in content)
    assert content[0].token == content[0].top_logprobs[0].token  # greedy takes the likeliest
    with pytest.raises(openai.BadRequestError, match="top_logprobs: needs logprobs=true"):
        client.chat.completions.create(model="tiny", messages=USER, top_logprobs=2)


def test_a_stream_carries_the_logprobs_of_its_tokens(client):
    whole = client.chat.completions.create(model="tiny", messages=USER, max_tokens=6, temperature=0, logprobs=True,
                                           top_logprobs=2)
    chunks = list(client.chat.completions.create(model="tiny", messages=USER, max_tokens=6, temperature=0,
                                                 logprobs=True, top_logprobs=2, stream=True))
    streamed = [t for c in chunks for choice in c.choices if choice.logprobs for t in choice.logprobs.content]
    expected = whole.choices[0].logprobs.content
    assert [(t.token, [x.token for x in t.top_logprobs]) for t in streamed] == [
        (t.token, [x.token for x in t.top_logprobs]) for t in expected]
    assert [t.logprob for t in streamed] == pytest.approx([t.logprob for t in expected], abs=1e-5)
    assert "".join(c.choices[0].delta.content or "" for c in chunks if c.choices) == whole.choices[0].message.content
    assert [c.choices[0].finish_reason for c in chunks if c.choices[0].logprobs] == [whole.choices[0].finish_reason]


ODD_VALUES = [None, True, -1, 0, 1.5, "x", "", [], [1], ["a", 2], {}, {"type": 1}, 2**70]


def test_no_option_value_gives_a_server_error(server):
    """Every option the server reads and every message field, with values of every JSON kind:
    200 or a 4xx, always JSON."""
    from sct_hf.schema import ChatOptions

    for field in [*ChatOptions.model_fields, "messages"]:
        for value in ODD_VALUES:
            if (field, value) == ("stream", True):  # a valid stream: tested above
                continue
            body = {"messages": USER, "max_completion_tokens": 1, "max_tokens": 1, field: value}
            status, kind, reply = request(server + "/chat/completions", json.dumps(body).encode())
            assert kind == "application/json", (field, value)
            assert status == 200 or 400 <= status < 500 and reply["error"]["message"], (field, value, status, reply)
    for key in ("role", "content", "tool_calls", "name", "tool_call_id"):
        for value in ODD_VALUES:
            message = {"role": "assistant", "content": "x", key: value}
            body = {"messages": [*USER, message, *USER], "max_tokens": 1}
            status, kind, reply = request(server + "/chat/completions", json.dumps(body).encode())
            assert kind == "application/json" and (status == 200 or 400 <= status < 500), (key, value, status, reply)
