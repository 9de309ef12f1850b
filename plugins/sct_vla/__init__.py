"""The VLA executor (pi0 and kin, paper .tex 1460-1465): the openpi wire format, a policy-server
client, observations, action chunks checked before any motion, and the ``vla`` robot backend,
which runs a plan's steps as the policy's chunks on the PyBullet simulator (docs/robot.md).

Needs the ``vla`` extra (``pip install 'sct[vla]'``: websockets, msgpack) and, for the backend,
the ``robot`` extra.  Names load on first use: importing this package loads no NumPy.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

_EXPORTS = {
    "COLUMNS": "chunks", "ActionChunk": "chunks", "ChunkError": "chunks", "ChunkLimits": "chunks",
    "checked_chunk": "chunks", "policy_observation": "chunks", "PolicyClient": "client", "PolicyError": "client",
    "pack": "wire", "unpack": "wire", "VlaBackend": "backend", "Episode": "episode", "EpisodeSettings": "episode",
    "SimArm": "motion",
}

__all__ = ["COLUMNS", "ActionChunk", "ChunkError", "ChunkLimits", "Episode", "EpisodeSettings", "PolicyClient",
           "PolicyError", "SimArm", "VlaBackend", "checked_chunk", "pack", "policy_observation", "unpack"]

if TYPE_CHECKING:
    from .backend import VlaBackend
    from .chunks import (
        COLUMNS,
        ActionChunk,
        ChunkError,
        ChunkLimits,
        checked_chunk,
        policy_observation,
    )
    from .client import PolicyClient, PolicyError
    from .episode import Episode, EpisodeSettings
    from .motion import SimArm
    from .wire import pack, unpack


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'sct_vla' has no attribute '{name}'")
