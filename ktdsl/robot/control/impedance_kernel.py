"""The Cartesian impedance law's per-step arithmetic, compiled with numba: it runs at every 2 ms physics step.

Measured on this machine, the law as a dozen NumPy calls cost 16 µs a step against 17 µs for MuJoCo's own
step of the whole kitchen with its particles (``kt bench sim``): each small NumPy call costs about a
microsecond whatever its arithmetic. Compiled, the same arithmetic costs well under one. The kinematics
(Pinocchio) and the rotation error (``pin.log3``) stay outside; what is here is products and sums.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def impedance_torque(
    out: np.ndarray,
    position_error: np.ndarray,
    rotation_error: np.ndarray,
    jacobian: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray,
    dj_dq: np.ndarray,
    nle: np.ndarray,
    twist_wanted: np.ndarray,
    accel_wanted: np.ndarray,
    inertia: np.ndarray,
    damping: np.ndarray,
    projector_t: np.ndarray,
    posture_damping: np.ndarray,
    stiffness: np.ndarray,
    posture_stiffness: float,
    posture: np.ndarray,
    torque_limits: np.ndarray,
) -> None:
    """``out`` (7,) ← Jᵀ[Λ(a_d − J̇q̇) + K·e + D(ẋ_d − J·q̇)] + nle + Nᵀ[K₀(q₀ − q) − D₀q̇], clipped at ±limits.

    ``e`` is [``position_error``, ``rotation_error``]; shapes as in :class:`~ktdsl.robot.control.
    cartesian_impedance.CartesianImpedance`, whose docstring derives the law.
    """
    rows, joints = jacobian.shape
    accel_error = np.empty(rows)
    twist_error = np.empty(rows)
    wrench = np.empty(rows)
    for i in range(rows):
        twist = 0.0
        for j in range(joints):
            twist += jacobian[i, j] * dq[j]
        accel_error[i] = accel_wanted[i] - dj_dq[i]
        twist_error[i] = twist_wanted[i] - twist
    for i in range(rows):
        error = position_error[i] if i < 3 else rotation_error[i - 3]
        total = stiffness[i] * error
        for k in range(rows):
            total += inertia[i, k] * accel_error[k] + damping[i, k] * twist_error[k]
        wrench[i] = total
    tau_posture = np.empty(joints)
    for j in range(joints):
        tau_posture[j] = posture_stiffness * (posture[j] - q[j]) - posture_damping[j] * dq[j]
    for j in range(joints):
        total = nle[j]
        for i in range(rows):
            total += jacobian[i, j] * wrench[i]
        for k in range(joints):
            total += projector_t[j, k] * tau_posture[k]
        out[j] = min(max(total, -torque_limits[j]), torque_limits[j])
