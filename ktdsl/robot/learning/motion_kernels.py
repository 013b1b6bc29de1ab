"""The per-step arithmetic of the two motion laws, compiled with numba: each runs at every 2 ms physics step.

As NumPy calls, a pose DMP's step or the FOA's cost about 15 µs, most of it the fixed cost of some twenty
small calls, against 17 µs for MuJoCo's step of the whole kitchen (``kt bench sim``). The SO(3) maps
(``pin.log3``, ``pin.exp3``) and the quaternion conversions stay in Pinocchio; what is here is the
vector arithmetic between them, written as the modules that call it describe it (pose_dmp.py, linear_ds.py).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def pose_dmp_rates(
    out: np.ndarray,
    s: float,
    centers: np.ndarray,
    widths: np.ndarray,
    weights: np.ndarray,
    frame_rotation: np.ndarray,
    goal_offset: np.ndarray,
    rotation_error: np.ndarray,
    twist: np.ndarray,
    start_error: np.ndarray,
    stiffness: float,
    damping: float,
    tau: float,
    dt: float,
) -> None:
    """One explicit step of Eq. 3 on [position, rotation vector]: ``out`` (18,) ← [move, twist, accel].

    ``weights`` (6, N), rows 3 of position then 3 of orientation, in the primitive's frame, which
    ``frame_rotation`` (3, 3) turns into the world; ``goal_offset`` (3,) is g − p; ``rotation_error`` (3,)
    is log(R_g Rᵀ); ``twist`` (6,) is the real-time rate, so ``v = twist / τ``.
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
    for r in range(6):
        acc = 0.0
        for i in range(n):
            acc += weights[r, i] * psi[i]
        local[r] = scale * acc
    for r in range(6):
        half = 3 * (r // 3)
        forcing = 0.0
        for c in range(3):
            forcing += frame_rotation[r - half, c] * local[half + c]
        error = goal_offset[r] if r < 3 else rotation_error[r - 3]
        v = twist[r] / tau
        vd = stiffness * error - damping * v - start_error[r] * s + stiffness * forcing
        v = v + tau * vd * dt
        out[r] = tau * v * dt
        out[6 + r] = tau * v
        out[12 + r] = tau * tau * vd


@njit(cache=True, nogil=True)
def fixed_speed_rates(
    out: np.ndarray,
    offset: np.ndarray,
    turn: np.ndarray,
    twist: np.ndarray,
    speed: float,
    settle_time: float,
    max_angular_speed: float,
    dt: float,
) -> None:
    """The FOA's next rates: ``out`` (8,) ← [velocity (3), ω (3), distance, angle].

    ``offset`` (3,) is g − p, ``turn`` (3,) log(R_g Rᵀ), ``twist`` (6,) the reference's current rate.
    Wanted speeds as linear_ds.py's docstring gives them, each reached under an acceleration limit.
    """
    distance = math.sqrt(offset[0] * offset[0] + offset[1] * offset[1] + offset[2] * offset[2])
    angle = math.sqrt(turn[0] * turn[0] + turn[1] * turn[1] + turn[2] * turn[2])
    linear_gain = min(speed, distance / settle_time) / distance if distance > 0.0 else 0.0
    # The time the position still needs: cruise to the braking radius, then about one T_s.
    remaining = max(distance - speed * settle_time, 0.0) / speed + settle_time
    angular_gain = min(max_angular_speed, angle / remaining) / angle if angle > 0.0 else 0.0
    _toward(out, 0, offset, linear_gain, twist, speed / settle_time * dt)
    _toward(out, 3, turn, angular_gain, twist, max_angular_speed / settle_time * dt)
    out[6] = distance
    out[7] = angle


@njit(cache=True, nogil=True)
def _toward(out: np.ndarray, at: int, direction: np.ndarray, gain: float, twist: np.ndarray, limit: float) -> None:
    """``out[at:at+3]`` ← the rate ``twist[at:at+3]`` moved toward ``gain·direction`` by at most ``limit``."""
    change = np.empty(3)
    for i in range(3):
        change[i] = direction[i] * gain - twist[at + i]
    size = math.sqrt(change[0] * change[0] + change[1] * change[1] + change[2] * change[2])
    shrink = 1.0 if size <= limit else limit / size
    for i in range(3):
        out[at + i] = twist[at + i] + change[i] * shrink
