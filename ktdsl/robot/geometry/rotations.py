"""Unit quaternions ``(w, x, y, z)`` and rotation vectors, on top of Pinocchio's SO(3) maps."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

_XYZW_TO_WXYZ = np.array([3, 0, 1, 2])
"""Eigen stores a quaternion's coefficients as (x, y, z, w)."""


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrix (3, 3) of the quaternion ``q`` (4,) ``(w, x, y, z)``; ``q`` need not be unit."""
    w, x, y, z = np.asarray(q, dtype=float).tolist()
    return pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()


def matrix_to_quat(rotation: np.ndarray, near: np.ndarray | None = None) -> np.ndarray:
    """Unit quaternion (4,) ``(w, x, y, z)`` of ``rotation`` (3, 3).

    The sign is chosen in the hemisphere of ``near`` (so a trajectory stays continuous),
    or with ``w >= 0`` when ``near`` is None (so a stored pose has one spelling).
    """
    # Column-major, as Eigen stores it: eigenpy (3.13) converts a row-major (C-order) matrix for this
    # constructor through a heap copy it never frees, 72 bytes a call (0.45 MiB a pour run in the soak).
    q = pin.Quaternion(np.asfortranarray(rotation, dtype=float)).coeffs()[_XYZW_TO_WXYZ]
    flip = q[0] < 0.0 if near is None else q.dot(near) < 0.0
    return -q if flip else q


def rotation_vector(q_from: np.ndarray, q_to: np.ndarray) -> np.ndarray:
    """Rotation vector (3,) in the world frame that turns ``q_from`` into ``q_to``: log(R_to R_fromᵀ).

    This is Ude et al.'s ``2 log(q_to * conj(q_from))``.
    """
    return pin.log3(quat_to_matrix(q_to) @ quat_to_matrix(q_from).T)


def rotate(q: np.ndarray, rotvec: np.ndarray) -> np.ndarray:
    """``q`` (4,) turned by the world-frame rotation vector ``rotvec`` (3,): exp(rotvec) R_q."""
    return matrix_to_quat(pin.exp3(np.asarray(rotvec, dtype=float)) @ quat_to_matrix(q), near=q)


def normalized(q: np.ndarray) -> np.ndarray:
    """``q`` scaled to unit norm (after 4-decimal rounding a stored quaternion is off by ~1e-4)."""
    return np.asarray(q, dtype=float) / float(np.linalg.norm(q))


def se3_to_pose(transform: pin.SE3, near: np.ndarray | None = None) -> np.ndarray:
    """The pose (7,) ``[x, y, z, qw, qx, qy, qz]`` of a ``pin.SE3``."""
    return np.concatenate([transform.translation, matrix_to_quat(transform.rotation, near)])


def pose_to_se3(pose: np.ndarray) -> pin.SE3:
    """The ``pin.SE3`` of a pose (7,) ``[x, y, z, qw, qx, qy, qz]``."""
    return pin.SE3(quat_to_matrix(pose[3:]), np.asarray(pose[:3], dtype=float))
