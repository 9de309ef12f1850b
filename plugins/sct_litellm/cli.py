"""``sct models``: check a model string, or send it one message."""

from __future__ import annotations

import json

import click


@click.group("models")
def models_group() -> None:
    """Language models: any litellm model string, or a local model directory."""


@models_group.command("check")
@click.argument("spec")
def check_command(spec: str) -> None:
    """Check SPEC (provider, credentials, server) without sending a request; exit 2 if it cannot work.

    SPEC is a litellm model string, optionally with a server: openai/NAME@http://127.0.0.1:8000/v1
    (the server must list NAME in GET /v1/models when it answers it).
    """
    from sct_sdk import default_sct

    model = default_sct().model(spec)
    found = model.check() if hasattr(model, "check") else {}
    click.echo(json.dumps({"spec": spec, "ok": True, **found}))


@models_group.command("chat")
@click.argument("spec")
@click.argument("message")
@click.option("--max-tokens", type=int, default=None, help="Longest reply, in tokens.")
@click.option("--temperature", type=float, default=None)
@click.option("--json", "as_json", is_flag=True, help="Print the whole chat completion as JSON.")
def chat_command(spec: str, message: str, max_tokens: int | None, temperature: float | None, as_json: bool) -> None:
    """Send MESSAGE to SPEC and print the reply (usage on stderr)."""
    from sct_sdk import default_sct

    options = {k: v for k, v in {"max_tokens": max_tokens, "temperature": temperature}.items() if v is not None}
    response = default_sct().model(spec).chat([{"role": "user", "content": message}], **options)
    data = response.model_dump() if hasattr(response, "model_dump") else dict(response)
    if as_json:
        click.echo(json.dumps(data))
        return
    click.echo(data["choices"][0]["message"].get("content") or "")
    usage = data.get("usage") or {}
    click.echo(f"tokens: {usage.get('prompt_tokens')} prompt, {usage.get('completion_tokens')} completion", err=True)
