"""RGB frames of a sim from a fixed camera (pybullet's ``ER_TINY_RENDERER``: no GPU or EGL needed)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

#: the default frame size (width, height)
SIZE = (320, 240)


class Camera:
    """A camera looking at ``target`` from ``distance`` m at ``yaw`` / ``pitch`` degrees."""

    def __init__(self, client: Any, size: Sequence[int] = SIZE, target: Sequence[float] = (0.4, 0.0, 0.15),
                 distance: float = 1.1, yaw: float = 110.0, pitch: float = -30.0) -> None:
        self.client = client
        self.width, self.height = int(size[0]), int(size[1])
        self._view = client.computeViewMatrixFromYawPitchRoll(list(target), distance, yaw, pitch, 0.0, 2)
        self._projection = client.computeProjectionMatrixFOV(55.0, self.width / self.height, 0.05, 5.0)

    def frame(self) -> np.ndarray:
        """The scene now, ``(height, width, 3)`` uint8."""
        _, _, rgba, _, _ = self.client.getCameraImage(self.width, self.height, self._view, self._projection,
                                                      renderer=self.client.ER_TINY_RENDERER)
        return np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3]
