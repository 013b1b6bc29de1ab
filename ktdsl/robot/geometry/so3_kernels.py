"""SO(3) maps for compiled code: quaternion ↔ matrix, exp, log and a·bᵀ, callable from numba kernels.

Everywhere else these are Pinocchio's (rotations.py). A numba kernel cannot call Pinocchio, and from
Python each Pinocchio call with its array conversions costs 1-2 µs: at every 2 ms physics step the
motion laws and the impedance law make about ten of them, more than MuJoCo's step of the kitchen. So the
kernels that run per step (motion_kernels.py, impedance_kernel.py) use these instead;
tests/robot/geometry/test_so3_kernels.py holds them to Pinocchio's to 1e-12 over random rotations,
angles near 0 and near π included.
Quaternions are ``(w, x, y, z)``; rotation vectors are in the frame the matrices map into.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SMALL_ANGLE = 1e-4
"""rad below which exp and log use their Taylor series: 3 terms are exact to double precision there."""
NEAR_PI = 1e-3
"""rad from π within which log takes the axis from the symmetric part, where sin θ no longer tells it."""


@njit(cache=True, nogil=True)
def quat_to_matrix_into(out: np.ndarray, q: np.ndarray) -> None:
    """``out`` (3, 3) ← R of the quaternion ``q`` (4,), normalised first (as Eigen's toRotationMatrix)."""
    inv = 1.0 / math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = q[0] * inv, q[1] * inv, q[2] * inv, q[3] * inv
    tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
    twx, twy, twz = tx * w, ty * w, tz * w
    txx, txy, txz = tx * x, ty * x, tz * x
    tyy, tyz, tzz = ty * y, tz * y, tz * z
    out[0, 0] = 1.0 - (tyy + tzz)
    out[0, 1] = txy - twz
    out[0, 2] = txz + twy
    out[1, 0] = txy + twz
    out[1, 1] = 1.0 - (txx + tzz)
    out[1, 2] = tyz - twx
    out[2, 0] = txz - twy
    out[2, 1] = tyz + twx
    out[2, 2] = 1.0 - (txx + tyy)


@njit(cache=True, nogil=True)
def matrix_to_quat_into(out: np.ndarray, r: np.ndarray, near: np.ndarray) -> None:
    """``out`` (4,) ← the unit quaternion of ``r`` (3, 3) in the hemisphere of ``near`` (4,).

    Shepperd's method, as Eigen's: from the largest of the trace and the diagonal, so no square root
    is taken of a small number.
    """
    trace = r[0, 0] + r[1, 1] + r[2, 2]
    if trace > 0.0:
        t = math.sqrt(trace + 1.0)
        out[0] = 0.5 * t
        t = 0.5 / t
        out[1] = (r[2, 1] - r[1, 2]) * t
        out[2] = (r[0, 2] - r[2, 0]) * t
        out[3] = (r[1, 0] - r[0, 1]) * t
    else:
        i = _largest_diagonal(r)
        j = (i + 1) % 3
        k = (j + 1) % 3
        t = math.sqrt(r[i, i] - r[j, j] - r[k, k] + 1.0)
        out[1 + i] = 0.5 * t
        t = 0.5 / t
        out[0] = (r[k, j] - r[j, k]) * t
        out[1 + j] = (r[j, i] + r[i, j]) * t
        out[1 + k] = (r[k, i] + r[i, k]) * t
    if out[0] * near[0] + out[1] * near[1] + out[2] * near[2] + out[3] * near[3] < 0.0:
        for c in range(4):
            out[c] = -out[c]


@njit(cache=True, nogil=True)
def exp3_into(out: np.ndarray, v: np.ndarray) -> None:
    """``out`` (3, 3) ← exp([v]×), Rodrigues' formula, for the rotation vector ``v`` (3,)."""
    theta2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    theta = math.sqrt(theta2)
    if theta < SMALL_ANGLE:
        a = 1.0 - theta2 / 6.0
        b = 0.5 - theta2 / 24.0
    else:
        a = math.sin(theta) / theta
        b = (1.0 - math.cos(theta)) / theta2
    x, y, z = v[0], v[1], v[2]
    out[0, 0] = 1.0 - b * (y * y + z * z)
    out[1, 1] = 1.0 - b * (x * x + z * z)
    out[2, 2] = 1.0 - b * (x * x + y * y)
    out[0, 1] = b * x * y - a * z
    out[1, 0] = b * x * y + a * z
    out[0, 2] = b * x * z + a * y
    out[2, 0] = b * x * z - a * y
    out[1, 2] = b * y * z - a * x
    out[2, 1] = b * y * z + a * x


@njit(cache=True, nogil=True)
def log3_into(out: np.ndarray, r: np.ndarray) -> None:
    """``out`` (3,) ← the rotation vector θ·n of ``r`` (3, 3), θ in [0, π]."""
    sx = r[2, 1] - r[1, 2]
    sy = r[0, 2] - r[2, 0]
    sz = r[1, 0] - r[0, 1]
    cos_theta = min(max(0.5 * (r[0, 0] + r[1, 1] + r[2, 2] - 1.0), -1.0), 1.0)
    sin_theta = 0.5 * math.sqrt(sx * sx + sy * sy + sz * sz)
    theta = math.atan2(sin_theta, cos_theta)
    if theta < SMALL_ANGLE:
        scale = 0.5 + theta * theta / 12.0
        out[0], out[1], out[2] = scale * sx, scale * sy, scale * sz
    elif math.pi - theta > NEAR_PI:
        scale = theta / (2.0 * sin_theta)
        out[0], out[1], out[2] = scale * sx, scale * sy, scale * sz
    else:
        # R + Rᵀ = 2cos θ·I + 2(1 − cos θ)·n·nᵀ: the axis from the largest diagonal entry, its sign
        # from the skew part (2 sin θ·n), which still points the right way this close to π.
        i = _largest_diagonal(r)
        one_minus_cos = 1.0 - cos_theta
        axis = np.empty(3)
        axis[i] = math.sqrt(max((r[i, i] - cos_theta) / one_minus_cos, 0.0))
        for k in range(3):
            if k != i:
                axis[k] = (r[i, k] + r[k, i]) / (2.0 * one_minus_cos * axis[i])
        skew = (sx, sy, sz)
        sign = 1.0 if axis[0] * skew[0] + axis[1] * skew[1] + axis[2] * skew[2] >= 0.0 else -1.0
        norm = math.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
        for k in range(3):
            out[k] = sign * theta * axis[k] / norm


@njit(cache=True, nogil=True)
def times_transpose_into(out: np.ndarray, a: np.ndarray, b: np.ndarray) -> None:
    """``out`` (3, 3) ← a·bᵀ."""
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[j, 0] + a[i, 1] * b[j, 1] + a[i, 2] * b[j, 2]


@njit(cache=True, nogil=True)
def quat_multiply_into(out: np.ndarray, a: np.ndarray, b: np.ndarray) -> None:
    """``out`` (4,) ← the Hamilton product a ⊗ b, term for term as MuJoCo's ``mju_mulQuat``."""
    w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3]
    x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2]
    y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1]
    z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]
    out[0], out[1], out[2], out[3] = w, x, y, z


@njit(cache=True, nogil=True)
def _largest_diagonal(r: np.ndarray) -> int:
    """The index of the largest of r's diagonal entries (the first of equals)."""
    i = 0
    if r[1, 1] > r[0, 0]:
        i = 1
    if r[2, 2] > r[i, i]:
        i = 2
    return i
