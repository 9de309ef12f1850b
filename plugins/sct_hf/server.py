"""An OpenAI-compatible HTTP server for one local model: ``POST /v1/chat/completions``,
``GET /v1/models``, ``GET /v1/models/{id}`` and ``GET /health`` (starlette on uvicorn).

Requests are OpenAI chat-completion bodies, checked against a schema (``schema.ChatOptions``);
replies carry ``usage``, or stream as server-sent events (``stream``).  Requests that arrive
together are generated as one batch (``batching.Batcher``); a request whose client goes away
is cancelled.  Every error, unknown routes and methods included, is JSON in OpenAI's shape,
so OpenAI clients and litellm raise their usual exceptions (and retry only real 5xx).
"""

from __future__ import annotations

import asyncio
import json
import socket
import time
from typing import TYPE_CHECKING, Any, Callable

from .batching import Batcher
from .local import ChatRequestError

if TYPE_CHECKING:
    from starlette.applications import Starlette
    from starlette.requests import Request

    from .local import HFModel

#: the largest request body accepted (a longer one gets 413)
MAX_BODY_BYTES = 4 * 2**20


def _error(status: int, message: str, kind: str = "invalid_request_error", code: str | None = None,
           param: str | None = None) -> Any:
    from starlette.responses import JSONResponse

    return JSONResponse({"error": {"message": message, "type": kind, "param": param, "code": code}}, status_code=status)


class _BodyTooLarge(Exception):
    pass


async def _read_body(request: "Request", limit: int) -> bytes:
    """The request body, or ``_BodyTooLarge`` once it passes ``limit`` bytes (the rest is read
    and dropped, so the client, still sending, gets the answer rather than a reset)."""
    body, size = bytearray(), 0
    async for part in request.stream():
        size += len(part)
        if size <= limit:
            body += part
    if size > limit:
        raise _BodyTooLarge
    return bytes(body)


async def _disconnected(request: "Request") -> None:
    """Return when the client closes its connection (the body has been read)."""
    while (await request.receive())["type"] != "http.disconnect":
        pass


def create_app(model: "HFModel", max_batch: int = 16, max_body_bytes: int = MAX_BODY_BYTES) -> "Starlette":
    """The ASGI application serving ``model`` under the name ``model.name``; requests that
    arrive together are generated in batches of up to ``max_batch``; bodies over
    ``max_body_bytes`` are refused (413)."""
    from contextlib import asynccontextmanager

    from starlette.applications import Starlette
    from starlette.exceptions import HTTPException
    from starlette.responses import JSONResponse, Response, StreamingResponse
    from starlette.routing import Route

    from .schema import check_options
    from .streaming import stream_reply

    created = int(time.time())
    batcher = Batcher(model, max_batch)
    entry = {"id": model.name, "object": "model", "created": created, "owned_by": "sct"}
    if model.prompt_style:  # how the model was trained to be asked (sct clients read it)
        entry["prompt_style"] = model.prompt_style

    @asynccontextmanager
    async def lifespan(app: Starlette):
        batcher.start()
        yield
        await batcher.stop()

    async def chat_completions(request: Request) -> Response:
        try:
            body = json.loads(await _read_body(request, max_body_bytes))
        except _BodyTooLarge:
            return _error(413, f"the request body is larger than this server's limit of {max_body_bytes} bytes",
                          code="request_too_large")
        except ValueError:
            return _error(400, "the request body is not JSON")
        if not isinstance(body, dict) or not isinstance(body.get("messages"), list):
            return _error(400, "the request needs 'messages', a list of chat messages", param="messages")
        requested = body.get("model")
        if requested not in (None, model.name):
            return _error(404, f"model '{requested}' is not served here; this server serves '{model.name}'",
                          code="model_not_found", param="model")
        options = {key: value for key, value in body.items() if key not in ("model", "messages")}
        try:
            checked = check_options(options)
            options = {key: value for key, value in options.items() if key not in ("stream", "stream_options")}
            prompt = await batcher.encode(body["messages"], **options)
        except ChatRequestError as exc:
            return _error(400, str(exc), code=exc.code, param=exc.param)
        if checked.stream:
            include_usage = bool((checked.stream_options or {}).get("include_usage"))
            events = stream_reply(batcher, prompt, options, include_usage)
            return StreamingResponse(events, media_type="text/event-stream", headers={"Cache-Control": "no-cache"})
        reply = asyncio.ensure_future(batcher.generate(prompt, **options))
        gone = asyncio.ensure_future(_disconnected(request))
        await asyncio.wait({reply, gone}, return_when=asyncio.FIRST_COMPLETED)
        gone.cancel()
        if not reply.done():  # the client went away: nobody reads the reply
            reply.cancel()
            return Response(status_code=499)
        try:
            return JSONResponse(reply.result())
        except ChatRequestError as exc:
            return _error(400, str(exc), code=exc.code, param=exc.param)
        except Exception as exc:  # a server-side failure: 500 in the shape clients read
            return _error(500, f"{type(exc).__name__}: {exc}", kind="server_error")

    def described() -> dict:
        """The model's entry, with its context (vLLM's ``max_model_len``: clients check ``max_tokens`` by it)."""
        context = model.context_length
        return {**entry, "max_model_len": context} if context else entry

    async def list_models(request: Request) -> JSONResponse:
        return JSONResponse({"object": "list", "data": [described()]})

    async def get_model(request: Request) -> JSONResponse:
        requested = request.path_params["model"]
        if requested != model.name:
            return _error(404, f"model '{requested}' is not served here; this server serves '{model.name}'",
                          code="model_not_found", param="model")
        return JSONResponse(described())

    async def health(request: Request) -> JSONResponse:
        sizes = batcher.batch_sizes
        return JSONResponse({"status": "ok", "model": model.name, "requests": sum(sizes), "batches": len(sizes),
                             "cancelled": batcher.cancelled})

    async def http_error(request: Request, exc: Exception) -> Response:
        assert isinstance(exc, HTTPException)
        if exc.status_code == 405:
            message = f"{request.method} is not allowed on {request.url.path}"
        else:
            message = f"no route {request.method} {request.url.path}; this server serves /v1/chat/completions, " \
                      f"/v1/models and /health"
        return _error(exc.status_code, message, code="method_not_allowed" if exc.status_code == 405 else "not_found")

    async def server_error(request: Request, exc: Exception) -> Response:  # a bug: still JSON clients read
        return _error(500, f"{type(exc).__name__}: {exc}", kind="server_error")

    return Starlette(
        lifespan=lifespan,
        routes=[
            Route("/v1/chat/completions", chat_completions, methods=["POST"]),
            Route("/v1/models", list_models, methods=["GET"]),
            Route("/v1/models/{model:path}", get_model, methods=["GET"]),
            Route("/health", health, methods=["GET"]),
        ],
        exception_handlers={HTTPException: http_error, Exception: server_error},
    )


def serve(model: "HFModel", host: str = "127.0.0.1", port: int = 8000, max_batch: int = 16,
          max_body_bytes: int = MAX_BODY_BYTES, on_ready: Callable[[str], None] | None = None) -> None:
    """Load ``model``, bind ``host:port`` (0: a free port) and serve until interrupted.

    ``on_ready`` receives the base URL (``http://HOST:PORT/v1``) once the socket listens.
    """
    import uvicorn

    model.load()
    sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    # accepted connections inherit it: without it every reply waits ~40 ms for a delayed ACK
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    sock.bind((host, port))
    sock.listen(128)
    bound = sock.getsockname()[1]
    app = create_app(model, max_batch, max_body_bytes)
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", access_log=False))
    if on_ready is not None:
        shown = f"[{host}]" if ":" in host else host
        on_ready(f"http://{shown}:{bound}/v1")
    server.run(sockets=[sock])
