"""Seeded placement of the scene's objects on the table: ranges, footprints, sampling, applying to a spec."""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

import mujoco
import numpy as np

from ktdsl.errors import RobotError
from ktdsl.robot.sim.scene import body_numerics

PLACE_PREFIX = "place:"
MIN_GAP = 0.03
"""Clearance, m, between the footprint circles of two placed objects (room for a finger)."""
REACH = (0.50, 0.80)
"""Horizontal distance, m, from the robot mount that a placed object's origin must keep."""
MAX_TRIES = 2000


class PlacementRange(NamedTuple):
    """Where an object's origin may be drawn from, in the world frame."""

    x: tuple[float, float]
    """Bounds on x, m."""
    y: tuple[float, float]
    """Bounds on y, m."""
    yaw: tuple[float, float]
    """Bounds on the rotation about z, rad."""


class Pose2D(NamedTuple):
    """A placed object's origin on the table plane and its yaw."""

    x: float
    y: float
    yaw: float
    """Rotation about the world z axis, rad."""


def read_ranges(spec: mujoco.MjSpec) -> dict[str, PlacementRange]:
    """The ``place:NAME`` ranges of a scene spec, checked against its bodies."""
    ranges: dict[str, PlacementRange] = {}
    for numeric_name, name, data in body_numerics(spec, PLACE_PREFIX, "xmin xmax ymin ymax yawmin yawmax"):
        xmin, xmax, ymin, ymax, yawmin, yawmax = data
        if xmin > xmax or ymin > ymax or yawmin > yawmax:
            raise RobotError(f"numeric {numeric_name!r} has a minimum above its maximum")
        ranges[name] = PlacementRange((xmin, xmax), (ymin, ymax), (np.deg2rad(yawmin), np.deg2rad(yawmax)))
    return ranges


def footprint_radii(model: mujoco.MjModel, names: tuple[str, ...]) -> dict[str, float]:
    """Radius, m, of a circle about each body's origin that holds its geoms seen from above.

    Uses each geom's bounding sphere, so it is conservative for long bodies (the spoon).
    """
    radii: dict[str, float] = {}
    for name in names:
        body = model.body(name).id
        geoms = np.flatnonzero(model.geom_bodyid == body)
        radii[name] = float(max(np.linalg.norm(model.geom_pos[g][:2]) + model.geom_rbound[g] for g in geoms))
    return radii


class TableFootprint(NamedTuple):
    """What an object covers of the table seen from above, in its body frame, from its colliding geoms only."""

    shapes: np.ndarray
    """Shape (k, 5): rounded rectangles ``[cx, cy, hx, hy, r]`` (centre, half-extents, corner radius), m;
    a round object is one circle (``hx = hy = 0``)."""
    round_radius: float | None
    """For an object standing on a vertical cylinder that holds its whole footprint (within
    :data:`ROUND_SLACK`): the radius of that footprint; else None."""


ROUND_SLACK = 0.005
"""m a round object's walls may reach beyond its base cylinder."""


def table_footprints(model: mujoco.MjModel, names: tuple[str, ...]) -> dict[str, TableFootprint]:
    """Each body's :class:`TableFootprint`, for telling whether two objects standing on the table would touch.

    Drawn-only geoms (a tea bag's string) are left out. A vertical cylinder is a circle; any other geom is
    the rectangle, in the body's x-y axes, around the corners of its bounding box.
    """
    corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
    footprints: dict[str, TableFootprint] = {}
    for name in names:
        body = model.body(name).id
        shapes, bases, reach = [], [], 0.0
        for g in np.flatnonzero(model.geom_bodyid == body):
            if not (model.geom_contype[g] or model.geom_conaffinity[g]):
                continue
            rotation = np.empty(9)
            mujoco.mju_quat2Mat(rotation, model.geom_quat[g])
            rotation = rotation.reshape(3, 3)
            centre = model.geom_pos[g]
            if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER and abs(rotation[2, 2]) > 1.0 - 1e-9:
                radius = float(model.geom_size[g][0])
                shapes.append([centre[0], centre[1], 0.0, 0.0, radius])
                bases.append(radius + float(np.linalg.norm(centre[:2])))
                reach = max(reach, bases[-1])
                continue
            box_centre, half = model.geom_aabb[g][:3], model.geom_aabb[g][3:]
            points = (centre + (box_centre + corners * half) @ rotation.T)[:, :2]
            low, high = points.min(axis=0), points.max(axis=0)
            shapes.append([*(low + high) / 2, *(high - low) / 2, 0.0])
            reach = max(reach, float(np.linalg.norm(points, axis=1).max()))
        round_radius = reach if bases and reach <= max(bases) + ROUND_SLACK else None
        if round_radius is not None:
            shapes = [[0.0, 0.0, 0.0, 0.0, round_radius]]
        footprints[name] = TableFootprint(np.array(shapes, dtype=float).reshape(-1, 5), round_radius)
    return footprints


def sample_placement(
    ranges: Mapping[str, PlacementRange],
    radii: Mapping[str, float],
    seed: int,
    mount_xy: np.ndarray,
    min_gap: float = MIN_GAP,
    reach: tuple[float, float] = REACH,
    unreached: frozenset[str] = frozenset(),
) -> dict[str, Pose2D]:
    """Draw every ranged object's pose so footprints keep ``min_gap`` apart and origins stay in ``reach``.

    mount_xy : array, shape (2,)
        The robot mount's position on the table plane.
    unreached : objects the robot never handles (a loose cap, which the person puts on and takes
        off): they may lie out of its reach, away from its paths.

    Objects are drawn in sorted name order from one generator, so a seed gives one layout on every machine.
    """
    rng = np.random.default_rng(seed)
    names = sorted(ranges)
    for _ in range(MAX_TRIES):
        placed: dict[str, Pose2D] = {}
        for name in names:
            limits = (0.0, np.inf) if name in unreached else reach
            pose = _draw_one(rng, ranges[name], radii[name], placed, radii, mount_xy, min_gap, limits)
            if pose is None:
                break
            placed[name] = pose
        else:
            return placed
    raise RobotError(f"no collision-free placement found for seed {seed} in {MAX_TRIES} tries; widen the ranges")


def _draw_one(
    rng: np.random.Generator,
    box: PlacementRange,
    radius: float,
    placed: Mapping[str, Pose2D],
    radii: Mapping[str, float],
    mount_xy: np.ndarray,
    min_gap: float,
    reach: tuple[float, float],
) -> Pose2D | None:
    for _ in range(50):
        pose = Pose2D(rng.uniform(*box.x), rng.uniform(*box.y), rng.uniform(*box.yaw))
        xy = np.array([pose.x, pose.y])
        if not reach[0] <= np.linalg.norm(xy - mount_xy) <= reach[1]:
            continue
        if all(
            np.hypot(pose.x - other.x, pose.y - other.y) >= radius + radii[name] + min_gap
            for name, other in placed.items()
        ):
            return pose
    return None


def yaw_quat(yaw: float) -> np.ndarray:
    """The quaternion, shape (4,) wxyz, of a rotation by ``yaw`` rad about z."""
    return np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])


def apply_placement(spec: mujoco.MjSpec, placement: Mapping[str, Pose2D], riders: Mapping[str, str]) -> None:
    """Move each placed body in ``spec`` to its pose, and each rider rigidly with the body it rides on.

    riders : maps a rider body (the cap) to the placed body it is welded to (the bottle).
    The bodies keep their authored height; only x, y and yaw change.
    """
    moves: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for name, pose in placement.items():
        body = spec.body(name)
        old_pos = np.array(body.pos, dtype=float)
        old_quat = np.array(body.quat, dtype=float)
        new_pos = np.array([pose.x, pose.y, old_pos[2]])
        new_quat = yaw_quat(pose.yaw)
        moves[name] = (new_pos, new_quat)
        for rider, host in riders.items():
            if host != name:
                continue
            rbody = spec.body(rider)
            rel_pos, rel_quat = _relative(old_pos, old_quat, np.array(rbody.pos), np.array(rbody.quat))
            rpos = np.zeros(3)
            mujoco.mju_rotVecQuat(rpos, rel_pos, new_quat)
            rquat = np.zeros(4)
            mujoco.mju_mulQuat(rquat, new_quat, rel_quat)
            moves[rider] = (new_pos + rpos, rquat)
    for name, (pos, quat) in moves.items():
        spec.body(name).pos = pos
        spec.body(name).quat = quat


def _relative(
    pos: np.ndarray, quat: np.ndarray, other_pos: np.ndarray, other_quat: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The pose of ``other`` in the frame of (pos, quat)."""
    quat = quat / np.linalg.norm(quat)
    inv = np.zeros(4)
    mujoco.mju_negQuat(inv, quat)
    rel_pos = np.zeros(3)
    mujoco.mju_rotVecQuat(rel_pos, other_pos - pos, inv)
    rel_quat = np.zeros(4)
    mujoco.mju_mulQuat(rel_quat, inv, other_quat / np.linalg.norm(other_quat))
    return rel_pos, rel_quat
