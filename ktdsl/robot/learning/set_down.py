"""Where a carried object is set down: a motion's goal moved clear of the objects standing near it.

A motion that ends by putting the held object on the table is learned in the frame of the object it
was near (the cup it poured into), so the place where it puts the object down is wherever that was,
relative to the cup, in the demonstration. In another layout, or once the cup has been pushed and
the goal has followed it, that place may be on or against another object. The goal's position is then
moved, on the table plane, to the nearest place where the held object's (round) footprint keeps
:data:`SET_DOWN_GAP` from every other footprint (paper Sect. 3: the goal adapts to what is perceived).

A DMP's goal shift would also move the middle of its path (the pour over the cup), so it is blended
in only once the demonstrated path has left its frame object: the motion still pours where it
poured, and leaves the cup towards the free place.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from ktdsl.robot.learning.pose_dmp import PoseDMP, PoseDMPState

SET_DOWN_GAP = 0.03
"""Clearance, m, kept between the footprint of the object set down and those of the others (room for a finger,
as in the placement of the scene, sim.placement.MIN_GAP)."""
SET_DOWN_HEIGHT = 0.03
"""m within which the held object's predicted height at a goal must be of where it rested for the goal
to be a set-down."""
SEARCH_STEP = 0.005
"""m between the rings of candidate places searched around a blocked set-down place."""
SEARCH_RADIUS = 0.10
"""m beyond which no other place is searched: the goal then stays as learned."""
SEARCH_DIRECTIONS = 24
"""Candidate places per ring."""
ROLLOUT_STEP = 0.02
"""s between the samples of the demonstrated path that find where it leaves its frame object."""
LEAVING_MARGIN = 0.02
"""m beyond its nearest approach to its frame object at which a path has left it."""
BLEND_TIME = 1.0
"""s over which a DMP's set-down shift is blended in once its path has left its frame object."""


class Obstacle(NamedTuple):
    """What one object standing on the table covers: rounded rectangles in the world's x-y plane."""

    shapes: np.ndarray
    """Shape (k, 5): ``[cx, cy, hx, hy, r]`` in the object's body frame (see ``sim.placement.TableFootprint``)."""
    xy: np.ndarray
    """Where the object stands, shape (2,), world frame, m."""
    yaw: float
    """Its rotation about world z, rad."""


def _clearances(points: np.ndarray, others: Sequence[Obstacle]) -> np.ndarray:
    """Per point (k, 2): the distance to the nearest shape of ``others``, m (0 inside one)."""
    nearest = np.full(len(points), np.inf)
    for other in others:
        c, s = np.cos(other.yaw), np.sin(other.yaw)
        local = (points - other.xy) @ np.array([[c, -s], [s, c]])
        for cx, cy, hx, hy, r in other.shapes:
            outside = np.maximum(np.abs(local - (cx, cy)) - (hx, hy), 0.0)
            nearest = np.minimum(nearest, np.maximum(np.linalg.norm(outside, axis=1) - r, 0.0))
    return nearest


def clear_offset(spot: np.ndarray, radius: float, others: Sequence[Obstacle], gap: float = SET_DOWN_GAP) -> np.ndarray:
    """The shortest shift (2,) of ``spot`` (2,) that keeps a round footprint of ``radius`` clear of ``others``.

    Zeros when ``spot`` is already clear, and when no clear place lies within :data:`SEARCH_RADIUS`
    (pushing the object somewhere unplanned is no better than where it was taught to go). Among the
    places of the nearest clear ring, the one farthest from the others is taken.
    """
    spot = np.asarray(spot, dtype=float)
    needed = radius + gap
    if not others or _clearances(spot[None, :], others)[0] >= needed:
        return np.zeros(2)
    angles = np.arange(SEARCH_DIRECTIONS) * (2.0 * np.pi / SEARCH_DIRECTIONS)
    directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    for ring in np.arange(1, int(round(SEARCH_RADIUS / SEARCH_STEP)) + 1) * SEARCH_STEP:
        spare = _clearances(spot + ring * directions, others)
        best = int(np.argmax(spare))
        if spare[best] >= needed:
            return ring * directions[best]
    return np.zeros(2)


def leaving_fraction(dmp: PoseDMP) -> float:
    """The share of ``dmp``'s duration after which its demonstrated path leaves its frame object for good.

    The path is rolled out from the learned start to the learned goal in the frame itself, where the
    frame object stands at the origin. It leaves once it is last within :data:`LEAVING_MARGIN` of its
    nearest approach on the table plane (a pour stays beside the cup, above it, while the bottle tilts).
    A path that ends as near as it ever comes has nothing in its middle to keep: 0.
    """
    start, goal = dmp.start_pose, dmp.goal_pose
    target = dmp.target(start, goal)
    state = PoseDMPState(start[:3], start[3:], np.zeros(6), np.zeros(6), 1.0)
    steps = max(1, int(np.ceil(dmp.duration / ROLLOUT_STEP)))
    distances = np.empty(steps)
    identity = np.eye(3)
    for i in range(steps):
        state = dmp.step(state, ROLLOUT_STEP, target, 1.0, identity)
        distances[i] = np.linalg.norm(state.p[:2])
    near = np.flatnonzero(distances <= distances.min() + LEAVING_MARGIN)
    if near[-1] == steps - 1:
        return 0.0
    return float((near[-1] + 1) / steps)


def blend(elapsed: float, leaves: float, finish: float) -> float:
    """The share of a set-down shift that applies ``elapsed`` s into a motion of ``finish`` s leaving at ``leaves`` s.

    None before the path leaves, all of it :data:`BLEND_TIME` later (or at the end, if sooner), smoothly
    in between (a smoothstep, so the goal starts and stops moving gently): the way back is low over the
    table, so it must already lead to the free place.
    """
    if elapsed <= leaves:
        return 0.0
    ramp = min(BLEND_TIME, finish - leaves)
    if ramp <= 0.0 or elapsed >= leaves + ramp:
        return 1.0
    s = (elapsed - leaves) / ramp
    return s * s * (3.0 - 2.0 * s)
