"""Teaching mode: gravity compensation, which makes the arm weightless under the teacher's hand."""

from __future__ import annotations

import numpy as np

from ktdsl.robot.control.arm_model import ArmModel


class GravityCompensation:
    """Commands τ = g(q) from the Pinocchio model.

    Why Pinocchio and not MuJoCo's ``qfrc_bias``: the controller must run unchanged on a real arm, where
    no simulator state exists, and it shares its model with the impedance law so a mode switch compares
    like with like. Pinocchio's g(q) matches MuJoCo's to ~1e-14 N·m (tests/robot/control/test_arm_model.py), so
    the arm still holds its pose. Coriolis terms are deliberately not compensated: a gravity-compensated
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
