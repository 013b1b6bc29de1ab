"""A stop's set-point: from the moving reference to rest at a fixed deceleration, then held there.

Holding the pose where ``stop`` was heard would make the impedance spring catch the arm from full speed
and pull it back over its overshoot, so it comes still only after a few tenths of a second. The arm follows
a set-point that brakes instead as closely as it followed the motion: at ``LINEAR_DECELERATION`` it is
still within 0.1 s from the paper's far-object speed and stops a few millimetres further on.
"""

from __future__ import annotations

import numpy as np

from ktdsl.robot.geometry.rotations import rotate

LINEAR_DECELERATION = 5.0
"""m/s², a Franka's TCP brakes at up to 13 m/s² (its Cartesian acceleration limit)."""
ANGULAR_DECELERATION = 25.0
"""rad/s², against its 25 rad/s² limit for rotation."""


class Braking:
    """Set-points (pose (7,), twist (6,)) from ``pose`` moving at ``twist`` to rest, in the world frame."""

    def __init__(self, pose: np.ndarray, twist: np.ndarray):
        self._pose = np.asarray(pose, dtype=float).copy()
        self._twist = np.asarray(twist, dtype=float).copy()

    def step(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Advance ``dt`` s; each half of the twist shrinks along itself until it is zero."""
        before = self._twist.copy()
        for half, deceleration in ((slice(0, 3), LINEAR_DECELERATION), (slice(3, 6), ANGULAR_DECELERATION)):
            speed = float(np.linalg.norm(self._twist[half]))
            slower = max(0.0, speed - deceleration * dt)
            self._twist[half] = 0.0 if speed == 0.0 else self._twist[half] * (slower / speed)
        mean = 0.5 * (before + self._twist)
        self._pose[:3] += mean[:3] * dt
        self._pose[3:] = rotate(self._pose[3:], mean[3:] * dt)
        return self._pose.copy(), self._twist.copy()
