"""Start ``sct serve`` in a child process and wait until it listens (tests, benchmarks, evaluation)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def launch_server(model_dir: str | Path, *options: str, port: int = 0,
                  timeout: float = 10.0) -> tuple[subprocess.Popen, str]:
    """Run ``sct serve MODEL_DIR --port PORT [options]``; return the process and its base URL
    (``http://127.0.0.1:PORT/v1``) once the server listens.  Stop it with ``terminate()``."""
    sct = Path(sys.executable).with_name("sct")
    command = [str(sct) if sct.exists() else "sct", "serve", str(model_dir), "--port", str(port), *options]
    process = subprocess.Popen(command, stderr=subprocess.PIPE, text=True, env={**os.environ, "TQDM_DISABLE": "1"})
    assert process.stderr is not None
    for line in process.stderr:
        if line.startswith("serving "):
            return process, line.split(" at ", 1)[1].split()[0]
    process.wait(timeout=timeout)
    raise RuntimeError(f"sct serve {model_dir} exited with status {process.returncode} before serving")
