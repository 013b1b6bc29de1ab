"""The Cartesian impedance law's per-step arithmetic, compiled with numba: it runs at every 2 ms physics step.

Measured on this machine, the law as a dozen NumPy calls cost 16 µs a step against 17 µs for MuJoCo's own
step of the whole kitchen with its particles (``kt bench sim``): each small NumPy call costs about a
microsecond whatever its arithmetic. Compiled, the same arithmetic costs well under one. The kinematics
(Pinocchio) stay outside; the SO(3) maps are so3_kernels.py's, held to Pinocchio's by tests.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ktdsl.robot.geometry.so3_kernels import log3_into, quat_to_matrix_into, times_transpose_into


@njit(cache=True, nogil=True)
def impedance_torque(
    out: np.ndarray,
    tcp: np.ndarray,
    target_rotation: np.ndarray,
    target_translation: np.ndarray,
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

    ``tcp`` (4, 4) is the TCP's homogeneous pose; e = [p_d − p, log3(R_d·Rᵀ)]. Shapes as in
    :class:`~ktdsl.robot.control.cartesian_impedance.CartesianImpedance`, whose docstring derives the law.
    """
    relative = np.empty((3, 3))
    times_transpose_into(relative, target_rotation, tcp[:3, :3])
    rotation_error = np.empty(3)
    log3_into(rotation_error, relative)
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
        error = target_translation[i] - tcp[i, 3] if i < 3 else rotation_error[i - 3]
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


@njit(cache=True, nogil=True)
def reference_to_base(
    rotation: np.ndarray, rest: np.ndarray, pose: np.ndarray, twist: np.ndarray, accel: np.ndarray, base: np.ndarray
) -> None:
    """A world-frame reference in the base frame whose world pose is ``base`` (4, 4).

    ``rotation`` (3, 3) ← Bᵀ·R(q); ``rest`` (15,) ← [Bᵀ(p − b), Bᵀ-turned twist halves, Bᵀ-turned accel halves].
    """
    world = np.empty((3, 3))
    quat_to_matrix_into(world, pose[3:])
    for i in range(3):
        for j in range(3):
            rotation[i, j] = base[0, i] * world[0, j] + base[1, i] * world[1, j] + base[2, i] * world[2, j]
    for i in range(3):
        rest[i] = (
            base[0, i] * (pose[0] - base[0, 3])
            + base[1, i] * (pose[1] - base[1, 3])
            + base[2, i] * (pose[2] - base[2, 3])
        )
        for half in range(0, 6, 3):
            rest[3 + half + i] = base[0, i] * twist[half] + base[1, i] * twist[half + 1] + base[2, i] * twist[half + 2]
            rest[9 + half + i] = base[0, i] * accel[half] + base[1, i] * accel[half + 1] + base[2, i] * accel[half + 2]


@njit(cache=True, nogil=True)
def task_space_design(
    inertia: np.ndarray,
    damping: np.ndarray,
    projector_t: np.ndarray,
    jacobian: np.ndarray,
    mass_inv: np.ndarray,
    sqrt_k: np.ndarray,
    min_omega2: float,
    two_zeta: float,
) -> None:
    """Λ = K^½·V·diag(ω⁻²)·Vᵀ·K^½, D = 2ζ·K^½·V·diag(ω⁻¹)·Vᵀ·K^½ and Nᵀ = I − Jᵀ·Λ·J·M⁻¹, where V·diag(ω²)·Vᵀ
    is the eigen-decomposition of S = K^½·J·M⁻¹·Jᵀ·K^½; modes slower than ``min_omega2`` count as that fast.

    The eigh is LAPACK's (numba's ``np.linalg.eigh``, through SciPy), as NumPy's would be, without the
    10 µs NumPy spends around it.
    """
    rows, joints = jacobian.shape
    gram, jm_inv = np.empty((rows, rows)), np.empty((rows, joints))
    _task_space_gram(gram, jm_inv, jacobian, mass_inv, sqrt_k)
    omega2, modes = np.linalg.eigh(gram)
    inverse_omega2 = np.empty(rows)
    inverse_omega = np.empty(rows)
    for m in range(rows):
        w2 = max(omega2[m], min_omega2)
        inverse_omega2[m] = 1.0 / w2
        inverse_omega[m] = two_zeta / math.sqrt(w2)
    for i in range(rows):
        for j in range(rows):
            lam = 0.0
            dmp = 0.0
            for m in range(rows):
                product = modes[i, m] * modes[j, m]
                lam += product * inverse_omega2[m]
                dmp += product * inverse_omega[m]
            inertia[i, j] = sqrt_k[i] * lam * sqrt_k[j]
            damping[i, j] = sqrt_k[i] * dmp * sqrt_k[j]
    # Nᵀ = I − Jᵀ·(Λ·J·M⁻¹).
    lam_jm = np.empty((rows, joints))
    _product_into(lam_jm, inertia, jm_inv)
    jt_lam_jm = np.empty((joints, joints))
    _product_into(jt_lam_jm, jacobian.T, lam_jm)
    for i in range(joints):
        for j in range(joints):
            projector_t[i, j] = (1.0 if i == j else 0.0) - jt_lam_jm[i, j]


@njit(cache=True, nogil=True)
def _task_space_gram(
    gram: np.ndarray, jm_inv: np.ndarray, jacobian: np.ndarray, mass_inv: np.ndarray, sqrt_k: np.ndarray
) -> None:
    """``jm_inv`` (6, 7) ← J·M⁻¹ and ``gram`` (6, 6) ← K^½·J·M⁻¹·Jᵀ·K^½, the matrix the design diagonalises."""
    rows = jacobian.shape[0]
    _product_into(jm_inv, jacobian, mass_inv)
    _product_into(gram, jm_inv, jacobian.T)
    for i in range(rows):
        for j in range(rows):
            gram[i, j] = sqrt_k[i] * gram[i, j] * sqrt_k[j]


@njit(cache=True, nogil=True)
def _product_into(out: np.ndarray, a: np.ndarray, b: np.ndarray) -> None:
    """``out`` ← a·b, summed in index order (numba's ``@`` would go through BLAS, with its call overhead)."""
    for i in range(a.shape[0]):
        for j in range(b.shape[1]):
            total = 0.0
            for k in range(a.shape[1]):
                total += a[i, k] * b[k, j]
            out[i, j] = total
