"""Far-object motions the elbow can follow: the FOA's reference keeps the wrist centre out of a ball round the shoulder.

The FOA (linear_ds.py) runs a straight line to its goal while it turns the TCP. Between two objects
at the sides of the table that line passes in front of the base at shoulder height; with the hand
turning to a side grasp, its wrist centre (a point fixed in the TCP frame, 0.235 m behind the LWR's
TCP) comes so close to the shoulder that the elbow would have to fold past its stop: up to 138°
against the LWR's 120° in coffee's runs, where the arm then rests on the stop and the TCP lags its
reference. On an arm whose elbow angle follows from that distance alone (control/elbow_geometry.py),
no null-space motion helps; the reference itself must stay where the elbow can take it.

So after each FOA step the reference is lifted out of the ball (``shoulder``, ``radius``) that the
wrist centre must not enter: its position rises by just as much as puts the wrist centre on the ball's
surface, the orientation is kept, and the parts of its velocity and acceleration into the ball are
dropped. The FOA then goes on from there towards its goal, so it passes over the ball, as a teacher's
hand goes up between two objects. Up, not straight out from the shoulder: outwards is where the
objects on the table stand (pushed out, coffee's hand swept the bottle's top over). The radius used is
never more than the start's or the goal's own distance, so a motion that starts or ends folded still
leaves and arrives; motions that stay clear of the ball are not changed at all.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ktdsl.robot.geometry.so3_kernels import quat_to_matrix_into
from ktdsl.robot.learning.linear_ds import LinearDSState
from ktdsl.robot.learning.motion_kernels import FOA_OUT


class WristClearance(NamedTuple):
    """The ball, in the world, the wrist centre of a FOA's reference must stay out of."""

    shoulder: np.ndarray
    """The ball's centre (3,), m, world frame: the arm's shoulder."""
    wrist_in_tcp: np.ndarray
    """The wrist centre (3,), m, in the TCP frame."""
    radius: float
    """m: the wrist centre's least distance from the shoulder (the elbow's fold short of its stop)."""

    def distance(self, pose: np.ndarray) -> float:
        """The wrist centre's distance, m, from the shoulder with the TCP at ``pose`` (7,)."""
        return wrist_distance(np.asarray(pose, dtype=float), self.shoulder, self.wrist_in_tcp)

    def keep(self, state: LinearDSState, radius: float) -> LinearDSState:
        """``state`` lifted out of the ball of ``radius`` (at most :attr:`radius`); itself when it is outside."""
        out = np.empty(FOA_OUT)
        if not keep_clear(out, state.pose, state.twist, state.accel, self.shoulder, self.wrist_in_tcp, radius):
            return state
        return LinearDSState(out[:7], out[7:13], out[13:])


@njit(cache=True, nogil=True)
def wrist_distance(pose: np.ndarray, shoulder: np.ndarray, wrist_in_tcp: np.ndarray) -> float:
    """|p + R(q)·w − s|: the wrist centre's distance from the shoulder, TCP pose ``pose`` (7,)."""
    rotation = np.empty((3, 3))
    quat_to_matrix_into(rotation, pose[3:])
    total = 0.0
    for i in range(3):
        offset = pose[i] - shoulder[i]
        for j in range(3):
            offset += rotation[i, j] * wrist_in_tcp[j]
        total += offset * offset
    return math.sqrt(total)


@njit(cache=True, nogil=True)
def keep_clear(
    out: np.ndarray,
    pose: np.ndarray,
    twist: np.ndarray,
    accel: np.ndarray,
    shoulder: np.ndarray,
    wrist_in_tcp: np.ndarray,
    radius: float,
) -> bool:
    """``out`` (19,) ← the reference [pose, twist, accel] lifted out of the ball; False (``out`` unset) if clear."""
    rotation = np.empty((3, 3))
    quat_to_matrix_into(rotation, pose[3:])
    normal = np.empty(3)
    for i in range(3):
        offset = pose[i] - shoulder[i]
        for j in range(3):
            offset += rotation[i, j] * wrist_in_tcp[j]
        normal[i] = offset
    distance = math.sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2])
    if distance >= radius:
        return False
    # The lift h puts the wrist centre on the sphere straight above where it is: (dz + h)² + ρ² = r².
    lift = math.sqrt(radius * radius - normal[0] * normal[0] - normal[1] * normal[1]) - normal[2]
    normal[2] += lift
    for i in range(3):
        normal[i] /= radius
    inward_speed = min(0.0, twist[0] * normal[0] + twist[1] * normal[1] + twist[2] * normal[2])
    inward_accel = min(0.0, accel[0] * normal[0] + accel[1] * normal[1] + accel[2] * normal[2])
    for i in range(7):
        out[i] = pose[i]
    for i in range(6):
        out[7 + i] = twist[i]
        out[13 + i] = accel[i]
    out[2] += lift
    for i in range(3):
        out[7 + i] -= inward_speed * normal[i]
        out[13 + i] -= inward_accel * normal[i]
    return True
