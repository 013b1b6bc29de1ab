"""An arm's elbow whose angle is fixed by the wrist centre's distance from the shoulder (spherical shoulder and wrist).

On such an arm (the LWR: joints 1-3 meet at the shoulder, 5-7 at the wrist centre) the elbow joint's
angle θ obeys d² = l₁² + l₂² + 2·l₁·l₂·cos θ, d the shoulder-to-wrist-centre distance, l₁ and l₂ the
upper arm and the forearm. The wrist centre is a point fixed in the TCP frame, so d, and with it θ, is
fixed by the TCP pose alone: no null-space motion can unfold an elbow at its stop, only a TCP pose
whose wrist centre lies farther from the shoulder.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ktdsl.robot.control.arm_model import ArmModel

ELBOW_JOINT = 3
"""Index of the elbow among the 7 arm joints (a4); the shoulder is the next joint's pivot (a2), the wrist a6's."""
SHOULDER_JOINT, WRIST_JOINT = 1, 5
ELBOW_MARGIN = float(np.deg2rad(5.0))
"""rad short of its stop the elbow is kept by far-object motions (the TCP lags them: 1.5° more in coffee)."""
_PROBES = 8
"""Random configurations on which the geometry is checked."""
_TOLERANCE = 1e-6
"""m: how well the checked distances must agree (Pinocchio's arithmetic is exact to ~1e-15)."""


class ElbowGeometry(NamedTuple):
    """Where an arm's shoulder and wrist centre are, in its base frame and its TCP frame."""

    shoulder: np.ndarray
    """The shoulder point (3,), m, in the base frame: the same at every configuration."""
    wrist_in_tcp: np.ndarray
    """The wrist centre (3,), m, in the TCP frame."""
    upper_arm: float
    """l₁, m, shoulder to elbow."""
    forearm: float
    """l₂, m, elbow to wrist centre."""
    elbow_limit: float
    """rad, the elbow's range ends at ±this (the LWR's ±120°)."""

    def distance_at(self, elbow_angle: float) -> float:
        """The shoulder-to-wrist-centre distance, m, with the elbow at ``elbow_angle`` rad."""
        return _wrist_distance(self.upper_arm, self.forearm, elbow_angle)

    def least_wrist_distance(self) -> float:
        """m: the shoulder-to-wrist-centre distance with the elbow :data:`ELBOW_MARGIN` short of its stop."""
        return self.distance_at(self.elbow_limit - ELBOW_MARGIN)

    def elbow_angle(self, tcp: pin.SE3) -> float:
        """|θ|, rad, of the elbow with the TCP at ``tcp`` (base frame); π when the wrist centre is too close."""
        wrist = tcp.act(self.wrist_in_tcp)
        l1, l2 = self.upper_arm, self.forearm
        d = float(np.linalg.norm(wrist - self.shoulder))
        return math.acos(min(1.0, max(-1.0, (d * d - l1 * l1 - l2 * l2) / (2.0 * l1 * l2))))


def elbow_geometry(model: ArmModel, seed: int = 0) -> ElbowGeometry | None:
    """The arm's :class:`ElbowGeometry`, or None when its elbow angle is not fixed by the TCP pose.

    The relation is checked on random configurations within the joint ranges: the shoulder must stay put,
    the wrist centre keep its place in the TCP frame and the elbow obey the law of cosines. The LWR passes;
    the Franka arms, whose elbow and wrist are offset from their axes, do not.
    """
    pin_model, data = model.model, model.data
    rng = np.random.default_rng(seed)
    lower, upper = model.lower, model.upper
    # Pinocchio's joint 0 is the universe: the arm's joint i is its joint i + 1.
    shoulder_id, elbow_id, wrist_id = SHOULDER_JOINT + 1, ELBOW_JOINT + 1, WRIST_JOINT + 1
    found: list[tuple[np.ndarray, np.ndarray, float, float, float]] = []
    for _ in range(_PROBES):
        q = rng.uniform(lower, upper)
        pin.framesForwardKinematics(pin_model, data, q)
        shoulder = data.oMi[shoulder_id].translation.copy()
        elbow = data.oMi[elbow_id].translation
        wrist = data.oMi[wrist_id].translation
        tcp = data.oMf[model.tcp_frame]
        l1, l2 = float(np.linalg.norm(elbow - shoulder)), float(np.linalg.norm(wrist - elbow))
        d = float(np.linalg.norm(wrist - shoulder))
        law = _wrist_distance(l1, l2, q[ELBOW_JOINT])
        found.append((shoulder, tcp.actInv(wrist).copy(), l1, l2, d - law))
    shoulder, wrist_in_tcp, l1, l2, _ = found[0]
    for other_shoulder, other_wrist, other_l1, other_l2, law_error in found:
        agree = (
            np.allclose(other_shoulder, shoulder, atol=_TOLERANCE)
            and np.allclose(other_wrist, wrist_in_tcp, atol=_TOLERANCE)
            and abs(other_l1 - l1) < _TOLERANCE
            and abs(other_l2 - l2) < _TOLERANCE
            and abs(law_error) < _TOLERANCE
        )
        if not agree:
            return None
    limit = float(min(-lower[ELBOW_JOINT], upper[ELBOW_JOINT]))
    return ElbowGeometry(shoulder, wrist_in_tcp, l1, l2, limit)


def _wrist_distance(upper_arm: float, forearm: float, elbow_angle: float) -> float:
    """Shoulder to wrist centre, m, by the law of cosines (links ``upper_arm``, ``forearm``; elbow angle rad)."""
    squared = upper_arm * upper_arm + forearm * forearm + 2.0 * upper_arm * forearm * math.cos(elbow_angle)
    return math.sqrt(max(0.0, squared))
