"""Teaching mode: gravity compensation, which makes the arm weightless under the teacher's hand."""

from __future__ import annotations

import numpy as np

from ktdsl.robot.control.arm_model import ArmModel


class GravityCompensation:
    """Commands τ = g(q) from the Pinocchio model.

    Why Pinocchio and not MuJoCo's ``qfrc_bias``: teaching is the same law on every arm, the simulated one and
    a real one guided by hand, and its model is the one IK and the reach checks use. Pinocchio's g(q) matches
    MuJoCo's to ~1e-14 N·m (tests/robot/control/test_arm_model.py), so the arm still holds its pose. (The
    execution's impedance law is the arm's own: in simulation it runs in the arm's servo on MuJoCo's terms
    of each step, arm_servo.py.) Coriolis terms are deliberately not compensated: a gravity-compensated
    LWR does not compensate them either, and the joint damping keeps the arm calm when let go.
    """

    def __init__(self, model: ArmModel):
        self.model = model
        self._torque_high = model.profile.torque_limits
        self._torque_low = -self._torque_high

    def torque(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Joint torques, N·m, shape (7,), for joint angles ``q`` and velocities ``dq`` (shape (7,))."""
        tau = self.model.gravity(q)
        return np.minimum(np.maximum(tau, self._torque_low, out=tau), self._torque_high, out=tau)
