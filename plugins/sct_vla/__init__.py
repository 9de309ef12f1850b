"""The VLA executor's link to a policy (pi0 and kin, paper .tex 1460-1465): the openpi wire
format, a policy-server client, observations, and action chunks checked before any motion.

Needs the ``vla`` extra (``pip install 'sct[vla]'``: websockets, msgpack).  The ``vla`` robot
backend, which runs the chunks on PyBullet or the UR5e step by step, builds on these.
"""

from .chunks import (
           COLUMNS,
           ActionChunk,
           ChunkError,
           ChunkLimits,
           checked_chunk,
           policy_observation,
)
from .client import PolicyClient, PolicyError
from .wire import pack, unpack

__all__ = ["COLUMNS", "ActionChunk", "ChunkError", "ChunkLimits", "PolicyClient", "PolicyError", "checked_chunk",
           "pack", "policy_observation", "unpack"]
