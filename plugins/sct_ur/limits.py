"""Motion limits: the TCP speed and acceleration every motion is capped to, and its time-out."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import UrError

#: the most the backend lets a motion ask (m/s, m/s^2): the UR5e's rated TCP speed (1 m/s) and
#: an acceleration the arm reaches that speed with in 0.4 s
MAX_SPEED, MAX_ACCELERATION = 1.0, 2.5
#: time-out of a motion of the expected duration t: FACTOR * t + MARGIN_S
TIMEOUT_FACTOR, TIMEOUT_MARGIN_S = 2.0, 2.0


@dataclass(frozen=True)
class MotionLimits:
    """``speed`` (m/s) and ``acceleration`` (m/s^2) of every straight-line TCP motion;
    ``timeout_s`` of one motion (``None``: twice its expected duration plus 2 s)."""

    speed: float = 0.1
    acceleration: float = 0.5
    timeout_s: float | None = None

    def __post_init__(self) -> None:
        caps = (("speed", self.speed, MAX_SPEED), ("acceleration", self.acceleration, MAX_ACCELERATION))
        for name, value, cap in caps:
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise UrError(f"UR5e {name} {value!r}: give a positive number")
            if value > cap:
                raise UrError(f"UR5e {name} {value} is above the cap of {cap} the backend allows")
        if self.timeout_s is not None and not (isinstance(self.timeout_s, (int, float)) and self.timeout_s > 0):
            raise UrError(f"UR5e motion timeout_s {self.timeout_s!r}: give a positive number of seconds")

    def expected_s(self, distance: float) -> float:
        """How long a straight motion of ``distance`` m takes (trapezoidal speed profile)."""
        ramp = self.speed / self.acceleration  # to full speed and back: ramp * speed metres
        if distance <= ramp * self.speed:
            return 2 * math.sqrt(distance / self.acceleration)
        return distance / self.speed + ramp

    def timeout_for(self, distance: float) -> float:
        """The time-out of a motion of ``distance`` m."""
        if self.timeout_s is not None:
            return float(self.timeout_s)
        return TIMEOUT_FACTOR * self.expected_s(distance) + TIMEOUT_MARGIN_S
