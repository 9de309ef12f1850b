"""The openpi policy-server wire format: msgpack with NumPy arrays as tagged maps.

An array travels as ``{b"__ndarray__": True, b"data": raw bytes, b"dtype": dtype.str, b"shape":
shape}`` and a NumPy scalar as ``{b"__npgeneric__": True, b"data": value, b"dtype": dtype.str}``,
byte for byte what ``openpi_client.msgpack_numpy`` writes (written here because
``openpi-client`` pins ``numpy<2``).  Object, void and complex arrays are refused.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sct_sdk.errors import SctError

from .extra import need

#: dtype kinds the format cannot carry (openpi refuses the same)
REFUSED_KINDS = ("V", "O", "c")


def _encode(obj: Any) -> Any:
    if isinstance(obj, (np.ndarray, np.generic)) and obj.dtype.kind in REFUSED_KINDS:
        raise SctError(f"policy wire format: arrays of dtype {obj.dtype} cannot be sent")
    if isinstance(obj, np.ndarray):
        return {b"__ndarray__": True, b"data": obj.tobytes(), b"dtype": obj.dtype.str, b"shape": obj.shape}
    if isinstance(obj, np.generic):
        return {b"__npgeneric__": True, b"data": obj.item(), b"dtype": obj.dtype.str}
    raise TypeError(f"cannot pack {type(obj).__name__}")


def _decode(obj: dict) -> Any:
    if b"__ndarray__" in obj:
        return np.frombuffer(obj[b"data"], dtype=np.dtype(obj[b"dtype"])).reshape(obj[b"shape"]).copy()
    if b"__npgeneric__" in obj:
        return np.dtype(obj[b"dtype"]).type(obj[b"data"])
    return obj


def pack(obj: Any) -> bytes:
    """``obj`` (dicts, lists, numbers, text, NumPy arrays and scalars) as one binary frame."""
    return need("msgpack").packb(obj, default=_encode)


def unpack(data: bytes) -> Any:
    """A binary frame back to Python objects, arrays as writable ``np.ndarray``."""
    msgpack = need("msgpack")
    try:
        return msgpack.unpackb(data, object_hook=_decode)
    except (ValueError, TypeError, msgpack.UnpackException) as exc:
        raise SctError(f"policy wire format: cannot read a frame of {len(data)} bytes ({exc})") from None
