"""The set-point a stop brakes along: to rest in v/a seconds, v²/2a further on, never backwards."""

from __future__ import annotations

import numpy as np

from ktdsl.robot.franka.braking import ANGULAR_DECELERATION, LINEAR_DECELERATION, Braking
from ktdsl.robot.geometry.rotations import rotation_vector


def test_brakes_to_rest_at_its_deceleration():
    start = np.array([0.4, 0.2, 1.0, 1.0, 0.0, 0.0, 0.0])
    twist = np.array([0.25, 0.0, 0.0, 0.0, 0.0, 1.0])
    braking = Braking(start, twist)
    dt = 0.001
    poses, twists = zip(*(braking.step(dt) for _ in range(200)), strict=True)
    linear = np.array([np.linalg.norm(t[:3]) for t in twists])
    assert np.all(np.diff(linear) <= 1e-12)
    assert np.argmax(linear == 0.0) * dt == np.round(0.25 / LINEAR_DECELERATION, 3) - dt
    assert abs((poses[-1][0] - start[0]) - 0.25**2 / (2 * LINEAR_DECELERATION)) < 1e-4
    turned = np.linalg.norm(rotation_vector(start[3:], poses[-1][3:]))
    assert abs(turned - 1.0 / (2 * ANGULAR_DECELERATION)) < 1e-3
    assert np.allclose(poses[-1], braking.step(dt)[0]) and not braking.step(dt)[1].any()
