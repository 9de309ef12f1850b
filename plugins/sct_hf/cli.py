"""``sct serve``: a local Hugging Face model behind an OpenAI-compatible chat-completions API."""

from __future__ import annotations

import click


@click.command("serve")
@click.argument("model_dir", type=click.Path(file_okay=False, exists=True))
@click.option("--port", type=int, default=8000, show_default=True, help="TCP port (0: any free port).")
@click.option("--host", default="127.0.0.1", show_default=True, help="Address to listen on.")
@click.option("--name", default=None, help="Model name clients send (default: the directory name).")
@click.option("--device", default=None, help="torch device (default: cuda when available, else cpu).")
@click.option("--dtype", default="auto", show_default=True,
              help="torch dtype, e.g. bfloat16 (auto: the checkpoint's).")
@click.option("--max-batch", type=click.IntRange(min=1), default=16, show_default=True,
              help="Most requests generated together.")
@click.option("--max-body-mb", type=click.FloatRange(min=0, min_open=True), default=4, show_default=True,
              help="Largest request body accepted, in MiB (a larger one gets 413).")
def serve_command(model_dir: str, port: int, host: str, name: str | None, device: str | None, dtype: str,
                  max_batch: int, max_body_mb: float) -> None:
    """Serve MODEL_DIR at http://HOST:PORT/v1 (chat completions, models).

    Use it from litellm as model "openai/NAME" with api_base "http://HOST:PORT/v1".
    """
    from .local import HFModel
    from .server import serve

    model = HFModel(model_dir, name=name, device=device, dtype=dtype)
    click.echo(f"loading {model_dir} ...", err=True)

    def ready(url: str) -> None:
        hint = f"litellm: model='openai/{model.name}', api_base='{url}'"
        click.echo(f"serving '{model.name}' at {url} ({hint})", err=True)

    serve(model, host=host, port=port, max_batch=max_batch, max_body_bytes=int(max_body_mb * 2**20), on_ready=ready)
