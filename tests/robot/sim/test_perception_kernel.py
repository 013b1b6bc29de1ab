"""The compiled perception sample against the same poses made with MuJoCo's own quaternion functions."""

import mujoco
import numpy as np

from ktdsl.robot.sim.perception_kernel import perceived_poses


def mujoco_pose(xpos, xquat, noise_pos, jitter, noise_rot, base_pos, base_rot, base_inverse):
    """One object's belief, as perception made it before it was compiled: per object, MuJoCo calls."""
    pos = xpos + noise_pos + jitter
    quat = xquat.copy()
    angle = float(np.linalg.norm(noise_rot))
    if angle > 0:
        delta = np.zeros(4)
        mujoco.mju_axisAngle2Quat(delta, noise_rot / angle, angle)
        mujoco.mju_mulQuat(quat, delta, xquat)
    quat_base = np.zeros(4)
    mujoco.mju_mulQuat(quat_base, base_inverse, quat)
    return pos, quat, base_rot.T @ (pos - base_pos), quat_base


def test_every_object_as_mujoco_makes_it():
    rng = np.random.default_rng(4)
    n_bodies, n = 9, 6
    xpos = rng.normal(size=(n_bodies, 3))
    xquat = rng.normal(size=(n_bodies, 4))
    xquat /= np.linalg.norm(xquat, axis=1, keepdims=True)
    bodies = np.array([1, 2, 4, 5, 7, 8])
    noise_pos, jitter, noise_rot = rng.normal(0, 0.01, (n, 3)), np.zeros((n, 3)), rng.normal(0, 0.05, (n, 3))
    jitter[2] = rng.normal(0, 0.02, 3)
    noise_rot[3] = 0.0  # no rotation noise drawn for this one: the true orientation
    base_quat = rng.normal(size=4)
    base_quat /= np.linalg.norm(base_quat)
    base_rot, base_inverse = np.zeros(9), np.zeros(4)
    mujoco.mju_quat2Mat(base_rot, base_quat)
    mujoco.mju_negQuat(base_inverse, base_quat)
    base_rot, base_pos = base_rot.reshape(3, 3), rng.normal(size=3)
    out = [np.empty((n, 3)), np.empty((n, 4)), np.empty((n, 3)), np.empty((n, 4))]
    perceived_poses(*out, xpos, xquat, bodies, noise_pos, jitter, noise_rot, base_pos, base_rot, base_inverse)
    for k, body in enumerate(bodies):
        expected = mujoco_pose(
            xpos[body], xquat[body], noise_pos[k], jitter[k], noise_rot[k], base_pos, base_rot, base_inverse
        )
        for got, want in zip((o[k] for o in out), expected, strict=True):
            np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-15)
    np.testing.assert_array_equal(out[1][3], xquat[bodies[3]])
