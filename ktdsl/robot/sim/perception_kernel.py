"""Perception's per-sample arithmetic over every object at once, compiled with numba.

A sample turns each object's simulated pose into a noisy belief in the world and in the robot's base
frame. As a loop of NumPy and MuJoCo calls that cost about 13 µs an object, some 80 µs a sample of the
kitchen at 30 Hz, a fifth of what the whole control loop may spend beside the physics (``kt bench sim``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ktdsl.robot.geometry.so3_kernels import quat_multiply_into


@njit(cache=True, nogil=True)
def perceived_poses(
    pos: np.ndarray,
    quat: np.ndarray,
    pos_base: np.ndarray,
    quat_base: np.ndarray,
    xpos: np.ndarray,
    xquat: np.ndarray,
    bodies: np.ndarray,
    noise_pos: np.ndarray,
    jitter: np.ndarray,
    noise_rot: np.ndarray,
    base_pos: np.ndarray,
    base_rot: np.ndarray,
    base_inverse: np.ndarray,
) -> None:
    """Row k of ``pos``, ``quat`` (world) and ``pos_base``, ``quat_base`` (base frame) for body ``bodies[k]``.

    Position: the true one plus ``noise_pos[k]`` plus ``jitter[k]`` (an injected burst; zeros if none).
    Orientation: the true one turned by the rotation vector ``noise_rot[k]`` (skipped when all zero, i.e.
    no rotation noise). In the base: Bᵀ(p − b) with ``base_rot`` (3, 3) as MuJoCo stores it, and
    ``base_inverse`` ⊗ q.
    """
    delta = np.empty(4)
    for k in range(bodies.shape[0]):
        body = bodies[k]
        for c in range(3):
            pos[k, c] = (xpos[body, c] + noise_pos[k, c]) + jitter[k, c]
        nx, ny, nz = noise_rot[k, 0], noise_rot[k, 1], noise_rot[k, 2]
        angle = math.sqrt(nx * nx + ny * ny + nz * nz)
        if angle > 0.0:
            half = math.sin(0.5 * angle)
            delta[0] = math.cos(0.5 * angle)
            delta[1], delta[2], delta[3] = (nx / angle) * half, (ny / angle) * half, (nz / angle) * half
            quat_multiply_into(quat[k], delta, xquat[body])
        else:
            for c in range(4):
                quat[k, c] = xquat[body, c]
        for i in range(3):
            pos_base[k, i] = (
                base_rot[0, i] * (pos[k, 0] - base_pos[0])
                + base_rot[1, i] * (pos[k, 1] - base_pos[1])
                + base_rot[2, i] * (pos[k, 2] - base_pos[2])
            )
        quat_multiply_into(quat_base[k], base_inverse, quat[k])
