"""The ``robot`` extra's modules, imported when first used: a clear error where one is missing."""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from types import ModuleType

from sct_sdk.extras import need as need_extra


def need(module: str) -> ModuleType:
    """``module`` (its C code silenced), or an ``SctError`` naming the install (``pip install 'sct[robot]'``)."""
    with quiet():
        return need_extra(module, "the pybullet robot backend", "robot")


@contextmanager
def quiet() -> Iterator[None]:
    """Standard output and error closed at the file-descriptor level: pybullet's C code prints its
    build time on import and ``argv[0]=`` on connecting, which would end up in ``--json`` output."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
            os.dup2(null.fileno(), 2)
        yield
    finally:
        _flush_c_stdout()
        for fd, copy in zip((1, 2), saved):
            os.dup2(copy, fd)
            os.close(copy)


def _flush_c_stdout() -> None:
    """Flush the C library's buffered output (what the C code printed goes to the null device,
    not to the real output at exit)."""
    import ctypes

    ctypes.CDLL(None).fflush(None)
