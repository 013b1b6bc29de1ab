"""The arm's parallel gripper: force-limited open and close, its state, and whether it holds something."""

from __future__ import annotations

from enum import Enum

from ktdsl.errors import RobotError
from ktdsl.robot.sim.arm import Arm

DEFAULT_FORCE = 40.0
"""Grip force for ``close()``, N; 30 N or more holds a 0.3 kg bottle under an elliptic friction cone."""
# The servo's set-point when closing: beyond the mechanical stop, so kp·error exceeds any force limit
# (kp 2000 N/m · 0.05 m = 100 N) and the fingers always squeeze with exactly the chosen force.
_CLOSE_TARGET = -0.05


class GripperState(Enum):
    """What the fingers are doing."""

    OPEN = "open"
    """Commanded open and at rest."""
    CLOSED = "closed"
    """Commanded closed and at rest: on an object (see ``Gripper.holding``) or fully shut."""
    MOVING = "moving"
    """The fingers are moving, or a command was given less than ``settle_time`` ago."""


class Gripper:
    """Commands the ``gripper`` servo of an :class:`Arm` and reads its fingers.

    Parameters
    ----------
    speed_tol : the width rate, m/s, under which the fingers count as still.
    settle_time : s after a command during which the state is ``MOVING`` whatever the fingers do
        (they start from rest, so "still" right after a command means nothing yet).
    empty_width : the pad distance, m, under which closed fingers hold nothing.
    """

    def __init__(self, arm: Arm, speed_tol: float = 0.005, settle_time: float = 0.05, empty_width: float = 0.003):
        self.arm = arm
        self.speed_tol = speed_tol
        self.settle_time = settle_time
        self.empty_width = empty_width
        self._actuator = arm.gripper_actuator_id
        self._finger_bodies = tuple(int(arm.model.jnt_bodyid[j]) for j in arm.finger_joint_ids)
        self._command = "open" if arm.data.ctrl[self._actuator] > 0 else "close"
        self._command_time = -float("inf")

    @property
    def command(self) -> str:
        """The last command, ``open`` or ``close``."""
        return self._command

    @property
    def width(self) -> float:
        """Distance between the pads, m."""
        return float(self.arm.finger_q.sum())

    @property
    def width_rate(self) -> float:
        """d(width)/dt, m/s."""
        return float(self.arm.finger_dq.sum())

    @property
    def force(self) -> float:
        """The servo's current force, N; negative while squeezing."""
        return float(self.arm.data.actuator_force[self._actuator])

    def open(self, width: float | None = None, force: float = DEFAULT_FORCE) -> None:
        """Move the pads to ``width`` m apart (default: fully open), pushing with at most ``force`` N."""
        max_width = self.arm.profile.gripper.max_width
        width = max_width if width is None else width
        if not 0.0 <= width <= max_width:
            raise RobotError(f"Gripper width must be within [0, {max_width}] m, got {width}")
        self._command_with("open", width, force)

    def close(self, force: float = DEFAULT_FORCE) -> None:
        """Close until the fingers stop, on an object or shut, squeezing with ``force`` N (up to the hand's maximum)."""
        self._command_with("close", _CLOSE_TARGET, force)

    def _command_with(self, command: str, target: float, force: float) -> None:
        max_force = self.arm.profile.gripper.max_force
        if not 0.0 < force <= max_force:
            raise RobotError(f"Gripper force must be within (0, {max_force:g}] N, got {force}")
        model, data = self.arm.model, self.arm.data
        # forcerange is a model field read at every step; changing it needs no recompilation.
        model.actuator_forcerange[self._actuator] = (-force, force)
        data.ctrl[self._actuator] = target
        self._command = command
        self._command_time = data.time

    @property
    def state(self) -> GripperState:
        settling = self.arm.data.time - self._command_time < self.settle_time
        if settling or abs(self.width_rate) > self.speed_tol:
            return GripperState.MOVING
        return GripperState.OPEN if self._command == "open" else GripperState.CLOSED

    @property
    def holding(self) -> bool:
        """Closed and at rest with the pads apart: something is between the fingers."""
        return self.state is GripperState.CLOSED and self.width > self.empty_width

    def held_body(self) -> str | None:
        """The name of the top-level body touching both fingers while :attr:`holding`, else ``None``.

        Top-level, because objects are the scene's free bodies; a part welded inside one (a cap's
        child geoms) names its object.
        """
        if not self.holding:
            return None
        model, data = self.arm.model, self.arm.data
        touching: list[set[int]] = [set(), set()]
        for contact in data.contact[: data.ncon]:
            bodies = int(model.geom_bodyid[contact.geom1]), int(model.geom_bodyid[contact.geom2])
            for side, finger in enumerate(self._finger_bodies):
                if finger in bodies:
                    other = bodies[1] if bodies[0] == finger else bodies[0]
                    touching[side].add(int(model.body_rootid[other]))
        both = sorted(touching[0] & touching[1])
        return model.body(both[0]).name if both else None
