"""An OpenAI-compatible HTTP server for one local model: ``POST /v1/chat/completions``,
``GET /v1/models`` and ``GET /health`` (starlette on uvicorn).

Requests are OpenAI chat-completion bodies (``messages``, ``tools``, ``max_tokens``, ``n``,
``temperature``, ``top_p``, ``stop``, ``seed``); replies carry ``usage``.  Requests that
arrive together are generated as one batch (``batching.Batcher``).  Errors use the
OpenAI error shape, so OpenAI clients and litellm raise their usual exceptions.
"""

from __future__ import annotations

import socket
import time
from typing import TYPE_CHECKING, Any, Callable

from .batching import Batcher
from .local import ChatRequestError

if TYPE_CHECKING:
    from starlette.applications import Starlette

    from .local import HFModel


def _error(status: int, message: str, kind: str, code: str | None = None) -> Any:
    from starlette.responses import JSONResponse

    return JSONResponse({"error": {"message": message, "type": kind, "param": None, "code": code}}, status_code=status)


def create_app(model: "HFModel", max_batch: int = 16) -> "Starlette":
    """The ASGI application serving ``model`` under the name ``model.name``; requests that
    arrive together are generated in batches of up to ``max_batch``."""
    from contextlib import asynccontextmanager

    from starlette.applications import Starlette
    from starlette.requests import Request
    from starlette.responses import JSONResponse
    from starlette.routing import Route

    created = int(time.time())
    batcher = Batcher(model, max_batch)

    @asynccontextmanager
    async def lifespan(app: Starlette):
        batcher.start()
        yield
        await batcher.stop()

    async def chat_completions(request: Request) -> JSONResponse:
        try:
            body = await request.json()
        except ValueError:
            return _error(400, "the request body is not JSON", "invalid_request_error")
        if not isinstance(body, dict) or not isinstance(body.get("messages"), list):
            return _error(400, "the request needs 'messages', a list of chat messages", "invalid_request_error")
        requested = body.get("model")
        if requested not in (None, model.name):
            return _error(404, f"model '{requested}' is not served here; this server serves '{model.name}'",
                          "invalid_request_error", "model_not_found")
        options = {key: value for key, value in body.items() if key not in ("model", "messages")}
        try:
            return JSONResponse(await batcher.chat(body["messages"], **options))
        except ChatRequestError as exc:
            return _error(400, str(exc), "invalid_request_error")
        except Exception as exc:  # a server-side failure: 500 in the shape clients read
            return _error(500, f"{type(exc).__name__}: {exc}", "server_error")

    async def list_models(request: Request) -> JSONResponse:
        entry = {"id": model.name, "object": "model", "created": created, "owned_by": "sct"}
        if model.prompt_style:  # how the model was trained to be asked (sct clients read it)
            entry["prompt_style"] = model.prompt_style
        return JSONResponse({"object": "list", "data": [entry]})

    async def health(request: Request) -> JSONResponse:
        sizes = batcher.batch_sizes
        return JSONResponse({"status": "ok", "model": model.name, "requests": sum(sizes), "batches": len(sizes)})

    return Starlette(
        lifespan=lifespan,
        routes=[
            Route("/v1/chat/completions", chat_completions, methods=["POST"]),
            Route("/v1/models", list_models, methods=["GET"]),
            Route("/health", health, methods=["GET"]),
        ]
    )


def serve(model: "HFModel", host: str = "127.0.0.1", port: int = 8000, max_batch: int = 16,
          on_ready: Callable[[str], None] | None = None) -> None:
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
    server = uvicorn.Server(uvicorn.Config(create_app(model, max_batch), log_level="warning", access_log=False))
    if on_ready is not None:
        shown = f"[{host}]" if ":" in host else host
        on_ready(f"http://{shown}:{bound}/v1")
    server.run(sockets=[sock])
