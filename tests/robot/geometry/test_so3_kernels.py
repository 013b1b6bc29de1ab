"""The compiled SO(3) maps against Pinocchio's, over random rotations and the edge cases."""

import numpy as np
import pinocchio as pin

from ktdsl.robot.geometry.rotations import matrix_to_quat, quat_to_matrix
from ktdsl.robot.geometry.so3_kernels import exp3_into, log3_into, matrix_to_quat_into, quat_to_matrix_into

TOLERANCE = {"rtol": 0.0, "atol": 1e-12}


def rotation_vectors(seed: int = 0) -> np.ndarray:
    """Random axes at angles from 0 to π, those near 0, 1e-4 (the Taylor switch) and π crowded in."""
    rng = np.random.default_rng(seed)
    axes = rng.normal(size=(600, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.concatenate(
        [
            rng.uniform(0.0, np.pi, 300),
            10.0 ** rng.uniform(-9, -2, 100),
            1e-4 * (1.0 + rng.uniform(-1e-3, 1e-3, 50)),
            np.pi - 10.0 ** rng.uniform(-8, -2, 140),
            [0.0] * 5 + [np.pi] * 5,
        ]
    )
    return axes * angles[:, None]


def test_exp_and_log_are_pinocchios():
    for v in rotation_vectors():
        check_exp_and_log(v)


def check_exp_and_log(v: np.ndarray) -> None:
    rotation = np.empty((3, 3))
    exp3_into(rotation, v)
    np.testing.assert_allclose(rotation, pin.exp3(v), **TOLERANCE)
    back = np.empty(3)
    log3_into(back, pin.exp3(v))
    angle = np.linalg.norm(v)
    if angle > np.pi - 1e-6:
        # There R's axis is known to ~1e-8 only (R − Rᵀ ≈ 0), and at π, v and −v are the same turn.
        np.testing.assert_allclose(np.linalg.norm(back), angle, **TOLERANCE)
        np.testing.assert_allclose(abs(back @ v) / angle**2, 1.0, rtol=0.0, atol=1e-12)
    else:
        # The round trip, not pin.log3, is the reference: within 0.01 rad of π Pinocchio's log3 is off
        # the true vector by up to 3e-11, this one (θ from atan2 of both parts) by under 1e-13.
        np.testing.assert_allclose(back, v, **TOLERANCE)
        np.testing.assert_allclose(back, pin.log3(pin.exp3(v)), rtol=0.0, atol=1e-10)


def test_quaternion_conversions_are_pinocchios():
    rng = np.random.default_rng(1)
    matrix, quat = np.empty((3, 3)), np.empty(4)
    for v in rotation_vectors(2):
        q = matrix_to_quat(pin.exp3(v))
        unnormalised = q * rng.uniform(0.9, 1.1)
        quat_to_matrix_into(matrix, unnormalised)
        np.testing.assert_allclose(matrix, quat_to_matrix(unnormalised), **TOLERANCE)
        near = q * rng.choice([-1.0, 1.0])
        matrix_to_quat_into(quat, pin.exp3(v), near)
        np.testing.assert_allclose(quat, matrix_to_quat(pin.exp3(v), near=near), **TOLERANCE)
