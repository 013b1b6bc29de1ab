"""One step of each motion law, compiled with numba: each runs at every 2 ms physics step.

As NumPy and Pinocchio calls, a pose DMP's step or the FOA's cost about 12-15 µs, nearly all of it the
fixed cost of some twenty small calls, against 17 µs for MuJoCo's step of the whole kitchen (``kt bench
sim``). Here the same arithmetic, as pose_dmp.py and linear_ds.py describe it, is one call of about a
microsecond; the SO(3) maps are so3_kernels.py's, held to Pinocchio's by tests.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ktdsl.robot.geometry.so3_kernels import (
    exp3_into,
    log3_into,
    matrix_to_quat_into,
    quat_to_matrix_into,
    times_transpose_into,
)

POSE_DMP_OUT = 20
"""Length of :func:`pose_dmp_step`'s output: p (3), q (4), twist (6), accel (6), s."""
FOA_OUT = 19
"""Length of :func:`fixed_speed_step`'s output: pose (7), twist (6), accel (6)."""


@njit(cache=True, nogil=True)
def pose_dmp_step(
    out: np.ndarray,
    p: np.ndarray,
    q: np.ndarray,
    twist: np.ndarray,
    s: float,
    centers: np.ndarray,
    widths: np.ndarray,
    weights: np.ndarray,
    frame_rotation: np.ndarray,
    goal: np.ndarray,
    goal_rotation: np.ndarray,
    start_error: np.ndarray,
    stiffness: float,
    damping: float,
    gamma: float,
    tau: float,
    dt: float,
) -> None:
    """One explicit step of Eq. 3 on [position, rotation vector]; ``out`` (:data:`POSE_DMP_OUT`,) ← the next state.

    ``weights`` (6, N), 3 rows of position then 3 of orientation, are in the primitive's frame, which
    ``frame_rotation`` (3, 3) turns into the world; ``goal`` (7,) and ``goal_rotation`` (3, 3) are the
    world goal; ``twist`` (6,) is the real-time rate, so v = twist / τ. The phase decays exactly:
    s ← s·exp(−τγ·dt).
    """
    n = centers.shape[0]
    psi = np.empty(n)
    total = 0.0
    for i in range(n):
        d = s - centers[i]
        psi[i] = math.exp(-widths[i] * d * d)
        total += psi[i]
    scale = s / max(total, 1e-300)
    local = np.empty(6)
    for row in range(6):
        acc = 0.0
        for i in range(n):
            acc += weights[row, i] * psi[i]
        local[row] = scale * acc
    r = np.empty((3, 3))
    quat_to_matrix_into(r, q)
    relative = np.empty((3, 3))
    times_transpose_into(relative, goal_rotation, r)
    rotation_error = np.empty(3)
    log3_into(rotation_error, relative)
    move = np.empty(6)
    for row in range(6):
        half = 3 * (row // 3)
        forcing = 0.0
        for c in range(3):
            forcing += frame_rotation[row - half, c] * local[half + c]
        error = goal[row] - p[row] if row < 3 else rotation_error[row - 3]
        v = twist[row] / tau
        vd = stiffness * error - damping * v - start_error[row] * s + stiffness * forcing
        v = v + tau * vd * dt
        move[row] = tau * v * dt
        out[7 + row] = tau * v
        out[13 + row] = tau * tau * vd
    for c in range(3):
        out[c] = p[c] + move[c]
    _turned_quat(out, 3, move, r, q)
    out[19] = s * math.exp(-tau * gamma * dt)


@njit(cache=True, nogil=True)
def pose_dmp_steps(
    out, p, q, twist, s, centers, widths, weights, frame_rotation, goal, goal_rotation, start_error, stiffness,
    damping, gamma, tau, dt, steps,
):  # fmt: skip
    """``steps`` (≥ 1) steps of :func:`pose_dmp_step` in one call: a set-point period's, at the physics step."""
    pose_dmp_step(
        out, p, q, twist, s, centers, widths, weights, frame_rotation, goal, goal_rotation, start_error, stiffness,
        damping, gamma, tau, dt,
    )  # fmt: skip
    for _ in range(steps - 1):
        state = out.copy()
        pose_dmp_step(
            out, state[:3], state[3:7], state[7:13], state[19], centers, widths, weights, frame_rotation, goal,
            goal_rotation, start_error, stiffness, damping, gamma, tau, dt,
        )  # fmt: skip


@njit(cache=True, nogil=True)
def fixed_speed_steps(out, pose, twist, goal, speed, settle_time, max_angular_speed, dt, steps):
    """``steps`` (≥ 1) steps of :func:`fixed_speed_step` in one call: a set-point period's, at the physics step."""
    fixed_speed_step(out, pose, twist, goal, speed, settle_time, max_angular_speed, dt)
    for _ in range(steps - 1):
        state = out.copy()
        fixed_speed_step(out, state[:7], state[7:13], goal, speed, settle_time, max_angular_speed, dt)


@njit(cache=True, nogil=True)
def fixed_speed_step(
    out: np.ndarray,
    pose: np.ndarray,
    twist: np.ndarray,
    goal: np.ndarray,
    speed: float,
    settle_time: float,
    max_angular_speed: float,
    dt: float,
) -> None:
    """One step of the FOA toward ``goal`` (7,) from ``pose`` (7,) at rate ``twist`` (6,); ``out`` (:data:`FOA_OUT`,).

    Wanted speeds as linear_ds.py's docstring gives them, each reached under an acceleration limit; the
    step lands on the goal rather than stepping over it.
    """
    offset = np.empty(3)
    for c in range(3):
        offset[c] = goal[c] - pose[c]
    r = np.empty((3, 3))
    quat_to_matrix_into(r, pose[3:])
    goal_rotation = np.empty((3, 3))
    quat_to_matrix_into(goal_rotation, goal[3:])
    relative = np.empty((3, 3))
    times_transpose_into(relative, goal_rotation, r)
    turn = np.empty(3)
    log3_into(turn, relative)
    distance = _norm3(offset, 0)
    angle = _norm3(turn, 0)
    linear_gain = min(speed, distance / settle_time) / distance if distance > 0.0 else 0.0
    # The time the position still needs: cruise to the braking radius, then about one T_s.
    remaining = max(distance - speed * settle_time, 0.0) / speed + settle_time
    angular_gain = min(max_angular_speed, angle / remaining) / angle if angle > 0.0 else 0.0
    _toward(out, 7, offset, linear_gain, twist, 0, speed / settle_time * dt)
    _toward(out, 10, turn, angular_gain, twist, 3, max_angular_speed / settle_time * dt)
    if _norm3(out, 7) * dt >= distance:
        for c in range(3):
            out[c] = goal[c]
    else:
        for c in range(3):
            out[c] = pose[c] + out[7 + c] * dt
    if _norm3(out, 10) * dt >= angle:
        for c in range(4):
            out[3 + c] = goal[3 + c]
    else:
        move = np.empty(6)
        for c in range(3):
            move[3 + c] = out[10 + c] * dt
        _turned_quat(out, 3, move, r, pose[3:])
    for c in range(6):
        out[13 + c] = (out[7 + c] - twist[c]) / dt


@njit(cache=True, nogil=True)
def _turned_quat(out: np.ndarray, at: int, move: np.ndarray, r: np.ndarray, near: np.ndarray) -> None:
    """``out[at:at+4]`` ← the quaternion of exp(move[3:6])·r, in the hemisphere of ``near``."""
    turn = np.empty((3, 3))
    exp3_into(turn, move[3:])
    turned = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            turned[i, j] = turn[i, 0] * r[0, j] + turn[i, 1] * r[1, j] + turn[i, 2] * r[2, j]
    quat = np.empty(4)
    matrix_to_quat_into(quat, turned, near)
    for c in range(4):
        out[at + c] = quat[c]


@njit(cache=True, nogil=True)
def _norm3(v: np.ndarray, at: int) -> float:
    return math.sqrt(v[at] * v[at] + v[at + 1] * v[at + 1] + v[at + 2] * v[at + 2])


@njit(cache=True, nogil=True)
def _toward(
    out: np.ndarray, at: int, direction: np.ndarray, gain: float, twist: np.ndarray, rate_at: int, limit: float
) -> None:
    """``out[at:at+3]`` ← the rate ``twist[rate_at:rate_at+3]`` moved toward ``gain·direction`` by at most ``limit``."""
    change = np.empty(3)
    for i in range(3):
        change[i] = direction[i] * gain - twist[rate_at + i]
    size = _norm3(change, 0)
    shrink = 1.0 if size <= limit else limit / size
    for i in range(3):
        out[at + i] = twist[rate_at + i] + change[i] * shrink
