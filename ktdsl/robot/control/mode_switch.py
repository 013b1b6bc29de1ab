"""The arm's control mode (teach, execute, hold) and the bumpless switch between them."""

from __future__ import annotations

import numpy as np

from ktdsl.errors import RobotError
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.arm_servo import BLEND_IMPEDANCE, BLEND_TORQUE, ArmServo
from ktdsl.robot.control.cartesian_impedance import CartesianImpedance, CartesianReference
from ktdsl.robot.control.gravity_compensation import GravityCompensation
from ktdsl.runtime.interface import ControlMode

BLEND_TIME = 0.2
"""s over which the torque of the previous mode fades into the new one."""


def _smoothstep(s: float) -> float:
    """Minimum-jerk ramp 0→1 on s∈[0, 1], with zero slope and curvature at both ends."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


class ModeSwitch:
    """Runs the control law of the current mode and makes mode changes bumpless; starts in ``TEACH``.

    ``TEACH`` is gravity compensation; ``EXECUTE`` is Cartesian impedance tracking the reference given
    by :meth:`track`; ``HOLD`` is the same impedance law holding a fixed pose. On every switch into an
    impedance mode the set-point becomes the current TCP pose at zero velocity and the posture the
    current joints, so the new law starts with zero spring force; then, over ``blend_time`` seconds,
    the commanded torque moves from the old law's to the new law's along a minimum-jerk ramp, which
    also absorbs the damping torque when the arm is moving at the switch.

    With the simulated arm's ``servo``, :meth:`step` runs the physics step under the current law, and the
    impedance law takes its terms from MuJoCo's pass of that step (arm_servo.py); a set-point given to
    :meth:`track` with its time is carried on along its twist until the next.
    """

    def __init__(
        self,
        model: ArmModel,
        impedance: CartesianImpedance | None = None,
        blend_time: float = BLEND_TIME,
        servo: ArmServo | None = None,
    ):
        self.model = model
        self.servo = servo
        self.gravity = GravityCompensation(model)
        self.impedance = CartesianImpedance(model, dynamics=servo) if impedance is None else impedance
        self.blend_time = blend_time
        self._mode = ControlMode.TEACH
        self._blending = False
        self._previous: ControlMode | None = None
        self._previous_reference: CartesianReference | None = None
        self._switch_time = -float("inf")
        self.reference: CartesianReference | None = None
        """The impedance set-point (base frame), ``None`` until an impedance mode is entered."""
        self._packed: np.ndarray | None = None
        """The set-point as the servo reads it (:meth:`CartesianReference.packed`)."""
        self._reference_time: float | None = None
        """When the set-point is exactly the reference (None: always, it is not carried on)."""
        self._previous_packed: np.ndarray | None = None
        """The faded-out law's set-point, packed, for the servo's blend."""

    @property
    def mode(self) -> ControlMode:
        return self._mode

    @property
    def blending(self) -> bool:
        """Whether the last :meth:`torque` call mixed two laws."""
        return self._blending

    def switch(self, mode: ControlMode, t: float, q: np.ndarray, dq: np.ndarray) -> None:
        """Change to ``mode`` at time ``t`` (s) with the arm at ``q``, ``dq`` (shape (7,)); no-op if unchanged."""
        if mode is self._mode:
            return
        # The law being faded out tracks its set-point where it was at the switch.
        self._previous, self._previous_reference = self._mode, self._reference_at(t)
        self._switch_time = t
        self._mode = mode
        if mode is not ControlMode.TEACH:
            self._set_reference(CartesianReference.hold(self.model.fk(q)), None)
            self.impedance.posture = np.array(q, dtype=float)
        if self._previous is ControlMode.EXECUTE and mode is ControlMode.HOLD:
            # Holding after executing is a stop: the law being faded out must brake towards the hold
            # set-point too, not keep tracking the abandoned motion for the whole blend.
            self._previous_reference = self.reference
        self._previous_packed = None if self._previous_reference is None else self._previous_reference.packed()

    def track(self, reference: CartesianReference, at: float | None = None) -> None:
        """Set the impedance set-point for ``EXECUTE`` (the next primitive sample, base frame).

        ``at``: the time, s, at which ``reference`` is exact; :meth:`torque` and :meth:`step` carry it on along
        its twist and acceleration from there (for ``MAX_EXTRAPOLATION`` at most). Without it, it is used as it is.
        """
        if self._mode is not ControlMode.EXECUTE:
            raise RobotError(f"A reference can only be tracked in execute mode; the arm is in {self._mode.value}")
        self._set_reference(reference, at)

    def _set_reference(self, reference: CartesianReference, at: float | None) -> None:
        self.reference, self._reference_time, self._packed = reference, at, reference.packed()

    def _age(self, t: float) -> float:
        """s the set-point is carried on at ``t``."""
        at = self._reference_time
        return 0.0 if at is None else t - at

    def _reference_at(self, t: float) -> CartesianReference | None:
        """The set-point carried on to ``t``."""
        if self._reference_time is None or self._packed is None:
            return self.reference
        return CartesianReference.carried_on(self._packed, self._age(t))

    def _blend_progress(self, t: float) -> float:
        """How far the blend is at ``t``, 0 to 1 (1 and beyond: one law alone acts); sets :attr:`blending`."""
        s = (t - self._switch_time) / self.blend_time if self.blend_time > 0 else 1.0
        self._blending = self._previous is not None and s < 1.0
        return s

    def step(self, t: float) -> None:
        """One physics step of the simulated arm at time ``t`` under the current law (the torque applied is then
        the arm's ``tau``): the same torque as :meth:`torque`, to the bit. The impedance law, alone or blending
        another out, is one compiled call; teaching (gravity compensation) is the general step."""
        servo = self.servo
        if servo is None:
            raise RobotError("ModeSwitch.step needs the simulated arm's servo")
        arm = servo.arm
        if self._mode is ControlMode.TEACH or self._packed is None:
            servo.begin()
            servo.finish(self.torque(t, arm.q, arm.dq))
            return
        held, age = self._packed, self._age(t)
        s = self._blend_progress(t)
        if not self._blending:
            self.impedance.step(held, age, t)
        elif self._previous is ControlMode.TEACH or self._previous_packed is None:
            gravity = self.gravity.torque(arm.q, arm.dq)
            self.impedance.step(held, age, t, _smoothstep(s), BLEND_TORQUE, before_torque=gravity)
        else:
            self.impedance.step(held, age, t, _smoothstep(s), BLEND_IMPEDANCE, before_held=self._previous_packed)

    def torque(self, t: float, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Joint torques, N·m, shape (7,), at time ``t`` for joint state ``q``, ``dq`` (shape (7,))."""
        tau = self._law(self._mode, self._reference_at(t), t, q, dq)
        s = self._blend_progress(t)
        if not self._blending:
            return tau
        alpha = _smoothstep(s)
        before = self._law(self._previous, self._previous_reference, t, q, dq)
        return alpha * tau + (1.0 - alpha) * before

    def _law(
        self, mode: ControlMode | None, reference: CartesianReference | None, t: float, q: np.ndarray, dq: np.ndarray
    ) -> np.ndarray:
        if mode is ControlMode.TEACH or reference is None:
            return self.gravity.torque(q, dq)
        return self.impedance.torque(q, dq, reference, t)
