"""What goes to a policy and what may come back: observations, and action chunks checked before
any motion.

An action is a Cartesian delta of the tool pose and a gripper command, ``[dx, dy, dz, drx, dry,
drz, gripper]`` (metres, radians, 0 open .. 1 closed), as the paper's pi0 fine-tune returns for
the UR5e.  A chunk is refused whole (nothing of it runs) when it has the wrong shape, a value
that is not finite, a step larger than the limits, a gripper command outside 0..1, or a target
outside the workspace.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sct_sdk.errors import SctError

#: the columns of an action, for messages
COLUMNS = ("dx", "dy", "dz", "drx", "dry", "drz", "gripper")


class ChunkError(SctError):
    """An action chunk (or an observation) that must not reach the arm."""


@dataclass(frozen=True)
class ChunkLimits:
    """Bounds on a chunk: per-step translation (m) and rotation (rad), the workspace box."""

    max_step_m: float = 0.05
    max_step_rad: float = 0.25
    workspace_low: tuple[float, float, float] = (-0.8, -0.8, 0.0)
    workspace_high: tuple[float, float, float] = (0.8, 0.8, 0.9)
    max_rows: int = 50


@dataclass(frozen=True)
class ActionChunk:
    """A checked chunk: its deltas (H, 7) and the tool positions they lead to (H, 3)."""

    deltas: np.ndarray
    targets: np.ndarray

    def __len__(self) -> int:
        return len(self.deltas)


def checked_chunk(output: dict[str, Any], start_xyz: tuple[float, float, float],
                  limits: ChunkLimits = ChunkLimits(), key: str = "actions") -> ActionChunk:
    """The chunk under ``key`` of a policy's ``output``, checked from the tool position ``start_xyz``."""
    if key not in output:
        raise ChunkError(f"the policy's output has no {key!r} (keys: {', '.join(map(str, output)) or 'none'})")
    raw = np.asarray(output[key])
    if raw.dtype.kind not in "fiu":
        raise ChunkError(f"action chunk: expected numbers, got dtype {raw.dtype}")
    if raw.ndim != 2 or raw.shape[1] != len(COLUMNS) or not 1 <= raw.shape[0] <= limits.max_rows:
        raise ChunkError(f"action chunk: expected shape (1..{limits.max_rows}, {len(COLUMNS)}), got {raw.shape}")
    deltas = raw.astype(np.float64)
    bad = np.argwhere(~np.isfinite(deltas))
    if len(bad):
        row, column = bad[0]
        raise ChunkError(f"action chunk row {row}, {COLUMNS[column]}: {deltas[row, column]} is not a finite number")
    for row, delta in enumerate(deltas):
        step = float(np.linalg.norm(delta[:3]))
        if step > limits.max_step_m:
            raise ChunkError(f"action chunk row {row}: a step of {step:.3f} m (limit {limits.max_step_m:g} m)")
        turn = float(np.max(np.abs(delta[3:6])))
        if turn > limits.max_step_rad:
            raise ChunkError(f"action chunk row {row}: a turn of {turn:.3f} rad (limit {limits.max_step_rad:g} rad)")
        if not 0.0 <= delta[6] <= 1.0:
            raise ChunkError(f"action chunk row {row}, gripper: {delta[6]:g} is outside 0..1")
    targets = np.asarray(start_xyz, dtype=np.float64) + np.cumsum(deltas[:, :3], axis=0)
    low, high = np.asarray(limits.workspace_low), np.asarray(limits.workspace_high)
    for row, target in enumerate(targets):
        outside = [f"{'xyz'[i]} {target[i]:.3f} not in [{low[i]:g}, {high[i]:g}]"
                   for i in range(3) if not low[i] <= target[i] <= high[i]]
        if outside:
            raise ChunkError(f"action chunk row {row}: the target leaves the workspace ({'; '.join(outside)})")
    return ActionChunk(deltas, targets)


def policy_observation(prompt: str, state: Any, images: dict[str, Any], state_key: str = "observation/state",
                       prompt_key: str = "prompt") -> dict[str, Any]:
    """One observation for the policy: the step's text (``prompt``, e.g. ``(pick-up b1 t1 r0)``),
    the robot state (6 joints + gripper) and camera images by their wire keys (uint8, H x W x 3)."""
    vector = np.asarray(state, dtype=np.float32)
    if vector.shape != (7,) or not np.all(np.isfinite(vector)):
        raise ChunkError(f"observation: the state must be 6 joint angles and the gripper (7 finite numbers), "
                         f"got shape {vector.shape}")
    out: dict[str, Any] = {prompt_key: prompt, state_key: vector}
    for name, image in images.items():
        array = np.asarray(image)
        if array.dtype != np.uint8 or array.ndim != 3 or array.shape[2] != 3:
            raise ChunkError(f"observation: image {name!r} must be uint8 H x W x 3, got {array.dtype} {array.shape}")
        out[name] = array
    return out
