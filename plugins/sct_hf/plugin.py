"""Hook implementations of the sct_hf plugin: local model directories and ``sct serve``."""

from __future__ import annotations

from pathlib import Path

from sct_sdk import hookimpl
from sct_sdk.lazycli import lazy_command
from sct_sdk.errors import SctError

PREFIX = "hf:"


@hookimpl
def sct_resolve_model(spec):
    """Claim ``hf:PATH`` and existing model directories; leave every other string alone."""
    from .local import HFModel, is_model_dir

    if spec.startswith(PREFIX):
        path = Path(spec[len(PREFIX):]).expanduser()
        if not path.is_dir():
            raise SctError(f"model '{spec}': no such directory {path}")
        return HFModel(path)
    if is_model_dir(Path(spec).expanduser()):
        return HFModel(Path(spec).expanduser())
    return None


@hookimpl
def sct_register_commands(cli):
    cli.add_command(lazy_command(
        "serve", "sct_hf.cli:serve_command", "Serve MODEL_DIR at http://HOST:PORT/v1 (chat completions, models)."))
