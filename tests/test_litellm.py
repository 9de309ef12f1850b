"""The litellm plugin (plugins/sct_litellm): calls, retries, cache, batches, usage, checks.

Calls go through litellm for real: to litellm's ``mock_response`` (no network), or over HTTP
to a small scripted OpenAI-compatible server on 127.0.0.1 that stands in for a hosted API
and answers with the statuses a test needs (429, 500, slow replies) while counting requests.
The real local model server is exercised in ``test_serve.py``.
"""

from __future__ import annotations

import json
import socket
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest
from click.testing import CliRunner

from sct_cli.main import cli
from sct_litellm import LiteLLMModel, ModelCallError, ModelConfigError
from sct_sdk import Sct, create_plugin_manager
from sct_sdk.tools import Tool

USER = [{"role": "user", "content": "hello"}]


class ScriptedAPI:
    """An OpenAI-compatible endpoint on 127.0.0.1: the i-th request gets ``script[i]``
    (an HTTP status, or ``("slow", seconds)``); past the script, 200 with 'reply N'."""

    def __init__(self, script=(), delay: float = 0.0, models: list[dict] | None = None):
        self.script = list(script)
        self.delay = delay
        self.models = models  # what GET /models lists (None: the route is not there)
        self.requests: list[dict] = []
        self.in_flight = self.max_in_flight = 0
        self._lock = threading.Lock()
        api = self

        class Handler(BaseHTTPRequestHandler):
            protocol_version = "HTTP/1.1"

            def log_message(self, *args):
                pass

            def do_GET(self):
                found = api.models is not None and self.path.endswith("/models")
                data = json.dumps({"object": "list", "data": api.models} if found else {"error": "not found"}).encode()
                self.send_response(200 if found else 404)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                number, status, wait = api._admit(body)
                time.sleep(wait)
                with api._lock:
                    api.in_flight -= 1
                if status == 200:
                    payload = api.completion(number, body)
                else:
                    payload = {"error": {"message": f"scripted {status}", "type": "server_error", "code": None}}
                data = json.dumps(payload).encode()
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.server.server_address[1]}/v1"
        threading.Thread(target=self.server.serve_forever, daemon=True).start()

    def _admit(self, body):
        with self._lock:
            self.requests.append(body)
            self.in_flight += 1
            self.max_in_flight = max(self.max_in_flight, self.in_flight)
            number = len(self.requests)
            step = self.script.pop(0) if self.script else 200
        if isinstance(step, tuple):
            return number, 200, step[1]
        return number, step, self.delay

    @staticmethod
    def completion(number: int, body: dict) -> dict:
        return {
            "id": f"chatcmpl-{number}", "object": "chat.completion", "created": 0, "model": body["model"],
            "choices": [{"index": 0, "message": {"role": "assistant", "content": f"reply {number}"},
                         "finish_reason": "stop"}],
            "usage": {"prompt_tokens": 7, "completion_tokens": 3, "total_tokens": 10},
        }

    def close(self):
        self.server.shutdown()
        self.server.server_close()


@pytest.fixture
def api():
    servers = []

    def start(script=(), delay=0.0, models=None):
        servers.append(ScriptedAPI(script, delay, models))
        return servers[-1]

    yield start
    for server in servers:
        server.close()


def remote(api_server, **kwargs) -> LiteLLMModel:
    kwargs.setdefault("backoff", 0.01)
    return LiteLLMModel("openai/scripted", api_base=api_server.url, api_key="x", **kwargs)


def closed_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


# --- one call ------------------------------------------------------------------------------
def test_chat_returns_litellm_response_and_records_usage():
    model = LiteLLMModel("openai/gpt-4o-mini", api_key="x")
    response = model.chat(USER, mock_response="Hi there")
    assert response.choices[0].message.content == "Hi there"
    (call,) = model.usage.calls
    assert (call.model, call.attempts, call.cached) == ("openai/gpt-4o-mini", 1, False)
    assert call.prompt_tokens == response.usage.prompt_tokens > 0
    assert call.completion_tokens == response.usage.completion_tokens > 0
    assert call.latency_s > 0


def test_default_options_are_sent_and_call_options_override_them(api):
    server = api()
    model = remote(server, temperature=0.6, max_tokens=50)
    model.chat(USER, max_tokens=5)
    sent = server.requests[0]
    assert (sent["model"], sent["temperature"], sent["max_tokens"], sent["messages"]) == ("scripted", 0.6, 5, USER)


def test_usage_log_file_gets_one_json_line_per_call(tmp_path):
    log = tmp_path / "usage.jsonl"
    model = LiteLLMModel("openai/gpt-4o-mini", api_key="x", usage_log=log)
    model.chat(USER, mock_response="a")
    model.chat(USER, mock_response="b")
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    assert [line["cached"] for line in lines] == [False, False]
    assert model.usage.totals()["calls"] == 2
    assert model.usage.totals()["completion_tokens"] == sum(line["completion_tokens"] for line in lines)


# --- tool calling ----------------------------------------------------------------------------
def test_tool_calling_round_trip_looks_at_tool_calls_not_finish_reason():
    added = []
    tool = Tool("add", "Add two integers.",
                {"type": "object", "properties": {"a": {"type": "integer"}, "b": {"type": "integer"}},
                 "required": ["a", "b"]},
                lambda a, b: added.append((a, b)) or a + b)
    model = LiteLLMModel("openai/gpt-4o-mini", api_key="x")
    messages = [{"role": "user", "content": "What is 2 + 3?"}]
    call = {"id": "call_1", "type": "function", "function": {"name": "add", "arguments": '{"a": 2, "b": 3}'}}
    first = model.chat(messages, tools=[tool.openai_schema()], mock_tool_calls=[call])
    message = first.choices[0].message
    assert first.choices[0].finish_reason == "stop"  # litellm's mock: the tool calls are the signal
    assert [c.function.name for c in message.tool_calls] == ["add"]
    messages.append(message.model_dump())
    for tool_call in message.tool_calls:
        messages.append({"role": "tool", "tool_call_id": tool_call.id,
                         "content": tool.call_json(tool_call.function.arguments)})
    final = model.chat(messages, tools=[tool.openai_schema()], mock_response="2 + 3 = 5")
    assert added == [(2, 3)]
    assert messages[-1] == {"role": "tool", "tool_call_id": "call_1", "content": "5"}
    assert final.choices[0].message.content == "2 + 3 = 5" and not final.choices[0].message.tool_calls


# --- retries --------------------------------------------------------------------------------
def test_rate_limit_and_server_errors_are_retried_with_backoff(api):
    server = api(script=[429, 500, 503])
    model = remote(server)
    response = model.chat(USER)
    assert len(server.requests) == 4
    assert response.choices[0].message.content == "reply 4"
    assert model.usage.calls[0].attempts == 4


def test_retries_stop_after_max_retries_with_one_line(api):
    server = api(script=[500, 500, 500])
    with pytest.raises(ModelCallError) as info:
        remote(server, max_retries=1).chat(USER)
    assert len(server.requests) == 2
    assert str(info.value).startswith("model 'openai/scripted': still failing after 2 attempts: InternalServerError")
    assert "\n" not in str(info.value)


def test_time_outs_are_retried(api):
    server = api(script=[("slow", 1.5)])
    model = remote(server, timeout=0.5)
    assert model.chat(USER).choices[0].message.content == "reply 2"
    assert model.usage.calls[0].attempts == 2


def test_client_errors_are_not_retried(api):
    server = api(script=[401])
    with pytest.raises(ModelCallError, match=r"^model 'openai/scripted': AuthenticationError: "):
        remote(server).chat(USER)
    assert len(server.requests) == 1


# --- cache ----------------------------------------------------------------------------------
def test_cache_replays_a_run_without_any_request(api, tmp_path):
    server = api()
    first = remote(server, cache_dir=tmp_path)
    replies = [first.chat(USER).choices[0].message.content for _ in range(2)]
    other = first.chat([{"role": "user", "content": "other"}]).choices[0].message.content
    assert (replies, other) == (["reply 1", "reply 2"], "reply 3")  # repeated requests are new samples

    rerun = LiteLLMModel("openai/scripted", api_base=f"http://127.0.0.1:{closed_port()}/v1", api_key="x",
                         cache_dir=tmp_path, max_retries=0)  # a dead server: any request would fail
    assert [rerun.chat(USER).choices[0].message.content for _ in range(2)] == ["reply 1", "reply 2"]
    assert rerun.chat([{"role": "user", "content": "other"}]).choices[0].message.content == "reply 3"
    assert len(server.requests) == 3
    assert all(c.cached and c.attempts == 0 for c in rerun.usage.calls)
    assert rerun.usage.totals()["prompt_tokens"] == 0  # nothing paid
    assert rerun.usage.calls[0].prompt_tokens == 7  # the cached response keeps its usage

    with pytest.raises(ModelCallError, match="Connection error"):  # a third sample was never drawn
        rerun.chat(USER)


def test_cache_key_depends_on_options_not_credentials(api, tmp_path):
    server = api()
    remote(server, cache_dir=tmp_path).chat(USER, temperature=0.5)
    again = LiteLLMModel("openai/scripted", api_base=server.url, api_key="another-key", cache_dir=tmp_path)
    again.chat(USER, temperature=0.5)
    again.chat(USER, temperature=0.7)
    assert [c.cached for c in again.usage.calls] == [True, False]
    assert len(server.requests) == 2


def test_failed_batch_resumes_paying_only_for_the_failed_call(api, tmp_path):
    server = api(script=[200, 200, 401])  # the third request fails for good
    conversations = [[{"role": "user", "content": f"q{i}"}] for i in range(5)]
    with pytest.raises(ModelCallError, match="AuthenticationError"):
        remote(server, cache_dir=tmp_path).batch(conversations, concurrency=1)
    assert len(server.requests) == 5  # the others still ran, and were cached
    resumed = remote(server, cache_dir=tmp_path)
    replies = [r.choices[0].message.content for r in resumed.batch(conversations, concurrency=1)]
    assert replies == ["reply 1", "reply 2", "reply 6", "reply 4", "reply 5"]
    assert [c.cached for c in resumed.usage.calls] == [True, True, False, True, True]


def test_batch_can_return_errors_in_place(api):
    server = api(script=[200, 400])
    results = remote(server).batch([USER, [{"role": "user", "content": "bad"}], USER], concurrency=1,
                                   return_exceptions=True)
    assert results[0].choices[0].message.content == "reply 1"
    assert isinstance(results[1], ModelCallError) and "BadRequestError" in str(results[1])
    assert results[2].choices[0].message.content == "reply 3"


# --- batches --------------------------------------------------------------------------------
@pytest.mark.parametrize("concurrency", [1, 4])
def test_batch_keeps_order_and_bounds_concurrency(api, concurrency):
    server = api(delay=0.3)
    conversations = [[{"role": "user", "content": f"question {i}"}] for i in range(8)]
    responses = remote(server).batch(conversations, concurrency=concurrency)
    asked = {r["messages"][0]["content"]: i + 1 for i, r in enumerate(server.requests)}
    assert [r.choices[0].message.content for r in responses] == [
        f"reply {asked[f'question {i}']}" for i in range(8)
    ]
    assert server.max_in_flight <= concurrency
    assert server.max_in_flight >= min(concurrency, 2)


def test_batch_works_inside_a_running_event_loop():
    import asyncio

    model = LiteLLMModel("openai/gpt-4o-mini", api_key="x")

    async def caller():
        return model.batch([USER, USER], concurrency=2, mock_response="ok")

    assert [r.choices[0].message.content for r in asyncio.run(caller())] == ["ok", "ok"]


def test_synchronous_calls_share_one_event_loop(api, capfd):
    server = api(delay=0.05)
    model = remote(server)
    threads = [threading.Thread(target=lambda: [model.chat(USER) for _ in range(2)]) for _ in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    model.batch([USER, USER])
    assert len(model.usage.calls) == 8
    assert "event loop changed" not in capfd.readouterr().err  # litellm's complaint when calls hop loops


def test_chat_inside_a_running_event_loop_is_retried_like_any_call(api):
    import asyncio

    server = api(script=[500])
    model = remote(server)

    async def handler():  # a server's request handler calling the synchronous API
        return model.chat(USER)

    assert asyncio.run(handler()).choices[0].message.content == "reply 2"
    assert model.usage.calls[0].attempts == 2


# --- bad input ------------------------------------------------------------------------------
def test_unknown_provider_is_one_line():
    with pytest.raises(ModelConfigError) as info:
        LiteLLMModel("nonsense-model-xyz").check()
    assert str(info.value).startswith(
        "model 'nonsense-model-xyz': litellm cannot tell which provider serves it; write PROVIDER/MODEL"
    )
    assert info.value.exit_code == 2 and "\n" not in str(info.value)


def test_missing_api_key_names_the_variable(monkeypatch):
    monkeypatch.delenv("ANTHROPIC_API_KEY", raising=False)
    with pytest.raises(ModelConfigError) as info:
        LiteLLMModel("anthropic/claude-3-5-haiku-latest").check()
    assert str(info.value) == (
        "model 'anthropic/claude-3-5-haiku-latest': set ANTHROPIC_API_KEY in the environment "
        "(or pass api_key=... / api_base=...)"
    )
    monkeypatch.setenv("ANTHROPIC_API_KEY", "sk-test")
    assert LiteLLMModel("anthropic/claude-3-5-haiku-latest").check()["provider"] == "anthropic"


def test_unreachable_server_says_to_start_it():
    base = f"http://127.0.0.1:{closed_port()}/v1"
    with pytest.raises(ModelConfigError) as info:
        LiteLLMModel("openai/tiny", api_base=base).check()
    assert str(info.value).startswith(f"model 'openai/tiny': cannot reach the server at {base} (")
    assert str(info.value).endswith("start it (e.g. `sct serve MODEL_DIR --port PORT`) or fix api_base")


def test_self_hosted_server_needs_no_api_key(api, monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    server = api()
    model = LiteLLMModel("openai/scripted", api_base=server.url)
    assert model.check() == {"model": "scripted", "provider": "openai", "api_base": server.url, "prompt_style": None,
                             "context_length": None}
    assert model.chat(USER).choices[0].message.content == "reply 1"


def litellm_only() -> Sct:
    import sct_litellm.plugin

    return Sct(create_plugin_manager(load_entrypoints=False, plugins=[sct_litellm.plugin]))


def test_sct_model_resolves_strings_and_server_suffix(api, monkeypatch):
    for variable, value in {"OPENAI_API_KEY": "sk-test", "VERTEXAI_PROJECT": "p", "VERTEXAI_LOCATION": "l"}.items():
        monkeypatch.setenv(variable, value)
    server = api()
    hosted = litellm_only().model("openai/gpt-4o-mini")
    assert isinstance(hosted, LiteLLMModel) and (hosted.spec, hosted.api_base) == ("openai/gpt-4o-mini", None)
    local = litellm_only().model(f"openai/scripted@{server.url}")
    assert (local.spec, local.api_base) == ("openai/scripted", server.url)
    vertex = litellm_only().model("vertex_ai/claude-3-5-sonnet@20240620")  # '@' inside a model name
    assert (vertex.spec, vertex.api_base) == ("vertex_ai/claude-3-5-sonnet@20240620", None)
    with pytest.raises(ModelConfigError):
        litellm_only().model("nonsense-model-xyz")


def test_models_check_command_exit_codes(api):
    server = api()
    runner = CliRunner()
    ok = runner.invoke(cli, ["models", "check", f"openai/scripted@{server.url}"])
    assert ok.exit_code == 0
    assert json.loads(ok.stdout) == {"spec": f"openai/scripted@{server.url}", "ok": True, "model": "scripted",
                                     "provider": "openai", "api_base": server.url, "prompt_style": None,
                                     "context_length": None}
    assert server.requests == []  # checking sends no chat request
    bad = runner.invoke(cli, ["models", "check", f"openai/tiny@http://127.0.0.1:{closed_port()}/v1"])
    assert bad.exit_code == 2
    assert bad.stderr.count("\n") == 1 and bad.stderr.startswith("error: model 'openai/tiny': cannot reach")


def test_a_model_the_server_does_not_list_fails_before_any_request(api):
    server = api(models=[{"id": "tiny", "object": "model", "max_model_len": 512}, {"id": "base", "object": "model"}])
    with pytest.raises(ModelConfigError) as info:
        LiteLLMModel("openai/tinny", api_base=server.url).check()
    assert str(info.value) == f"model 'openai/tinny': the server at {server.url} does not serve 'tinny'; it serves 'tiny', 'base'"
    model = LiteLLMModel("openai/tiny", api_base=server.url)
    assert model.check()["context_length"] == 512 and model.context_length == 512  # vLLM's max_model_len
    runner = CliRunner()
    bad = runner.invoke(cli, ["models", "check", f"openai/tinny@{server.url}"])
    assert bad.exit_code == 2 and bad.stderr.count("\n") == 1 and "does not serve 'tinny'" in bad.stderr
    assert runner.invoke(cli, ["models", "check", f"openai/base@{server.url}"]).exit_code == 0
    assert server.requests == []


def test_a_folder_that_is_no_model_directory_is_named_as_such(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "empty").mkdir()
    (tmp_path / "notes.txt").write_text("x")
    runner = CliRunner()
    for spec, message in [
        (str(tmp_path / "empty"), (f"model '{tmp_path / 'empty'}': no model directory at {tmp_path / 'empty'} "
                                   "(the folder holds no config.json)")),
        ("./missing/model", "model './missing/model': no model directory at missing/model (no such folder)"),
        ("notes.txt", "model 'notes.txt': no model directory at notes.txt (it is a file)"),
        ("runs/models/base", ("model 'runs/models/base': no model directory at runs/models/base, and litellm "
                              "cannot tell which provider serves it")),
    ]:
        result = runner.invoke(cli, ["models", "check", spec])
        assert result.exit_code == 2 and result.stderr.count("\n") == 1, result.stderr
        assert result.stderr.startswith(f"error: {message}"), result.stderr


def test_a_malformed_server_url_is_named_as_such():
    for spec, tail in [("openai/NAME@notaurl", "notaurl"), ("openai/x@127.0.0.1:8000/v1", "127.0.0.1:8000/v1"),
                       ("openai/x@http://h:99999/v1", "http://h:99999/v1")]:
        with pytest.raises(ModelConfigError) as info:
            litellm_only().model(spec)
        assert str(info.value).startswith(f"model '{spec}': the server URL '{tail}' is malformed; write MODEL@http://")
    result = CliRunner().invoke(cli, ["models", "check", "openai/NAME@notaurl"])
    assert result.exit_code == 2 and "the server URL 'notaurl' is malformed" in result.stderr
