"""Physical judges of success, read from the simulator state rather than from the robot's beliefs.

A vessel ``V`` (the cup) declares its inner volume as a cylinder site ``V_inside``; a point is inside the
vessel when it lies within that cylinder (radially inside the wall, above the floor and below the rim).
"""

from __future__ import annotations

from collections.abc import Iterable

import mujoco
import numpy as np

from ktdsl.errors import RobotError
from ktdsl.robot.sim.world import World

TABLE_GEOM = "table_top"
KNOCKED_TILT = np.deg2rad(45.0)
"""An object whose up axis leans further than this from vertical has been knocked over."""
DROP_MARGIN = 0.02
"""An object whose origin is this far below the table top (or off its edge) has been dropped."""


def points_inside(world: World, points: np.ndarray, vessel: str = "cup") -> np.ndarray:
    """Which world points, shape (n, 3), are inside ``vessel``'s inner cylinder; returns shape (n,) bool."""
    return VesselInside(world, vessel)(np.atleast_2d(points))


class VesselInside:
    """:func:`points_inside` for one vessel, with its site looked up once: a judge asks at every physics step,
    and a site's lookup by name costs more than the test itself."""

    def __init__(self, world: World, vessel: str = "cup"):
        site = world.site_id(f"{vessel}_inside")
        if world.model.site_type[site] != mujoco.mjtGeom.mjGEOM_CYLINDER:
            raise RobotError(f"site '{vessel}_inside' must be a cylinder")
        self._radius, self._half_height = world.model.site_size[site][:2]
        # Views into the simulator's state: they follow the vessel as it moves.
        self._centre = world.data.site_xpos[site]
        self._frame = world.data.site_xmat[site].reshape(3, 3)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """Which world points, shape (n, 3), are inside; returns shape (n,) bool."""
        # Site frame: origin at the cylinder's centre, z along its axis (xmat is row-major world-from-site).
        local = (points - self._centre) @ self._frame
        return (np.hypot(local[:, 0], local[:, 1]) <= self._radius) & (np.abs(local[:, 2]) <= self._half_height)


def where_in_vessel(world: World, point: np.ndarray, vessel: str = "cup") -> tuple[float, float, float, float]:
    """A world point (3,) in ``vessel``'s inner cylinder: distance from its axis and height over its centre, m,
    and the cylinder's radius and half height (so a judge can say how far outside the point is)."""
    site = world.site_id(f"{vessel}_inside")
    radius, half_height = world.model.site_size[site][:2]
    local = (np.asarray(point, dtype=float) - world.data.site_xpos[site]) @ world.data.site_xmat[site].reshape(3, 3)
    return float(np.hypot(local[0], local[1])), float(local[2]), float(radius), float(half_height)


def fraction_inside(world: World, container: str, vessel: str = "cup") -> float:
    """The fraction of ``container``'s particles (water, coffee) whose centres are inside ``vessel``."""
    ids = world.particle_ids(container)
    if len(ids) == 0:
        return 0.0
    return float(points_inside(world, world.data.xpos[ids], vessel).mean())


def body_inside(world: World, body: str, vessel: str = "cup") -> bool:
    """Whether ``body``'s centre of mass is inside ``vessel`` (the tea bag in the cup)."""
    return bool(points_inside(world, world.data.xipos[world.body_id(body)], vessel)[0])


def tilt(world: World, body: str) -> float:
    """The angle, rad, between ``body``'s z axis and the world's vertical."""
    zz = world.data.xmat[world.body_id(body)][8]
    return float(np.arccos(np.clip(zz, -1.0, 1.0)))


def knocked_over(
    world: World, names: Iterable[str] | None = None, exclude: Iterable[str] = (), max_tilt: float = KNOCKED_TILT
) -> tuple[str, ...]:
    """The objects (default: all, minus ``exclude``, e.g. the held one) leaning more than ``max_tilt`` rad."""
    skip = set(exclude)
    return tuple(n for n in (world.objects if names is None else names) if n not in skip and tilt(world, n) > max_tilt)


def dropped(world: World, names: Iterable[str] | None = None, exclude: Iterable[str] = ()) -> tuple[str, ...]:
    """The objects (default: all, minus ``exclude``) below the table top or off its edge."""
    geom = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_GEOM, TABLE_GEOM)
    if geom < 0:
        raise RobotError(f"the scene has no geom {TABLE_GEOM!r}, needed to judge dropped objects")
    centre = world.data.geom_xpos[geom]
    half = world.model.geom_size[geom]
    top = centre[2] + half[2]
    skip = set(exclude)
    out = []
    for name in world.objects if names is None else names:
        if name in skip:
            continue
        pos = world.data.xpos[world.body_id(name)]
        off_edge = np.any(np.abs(pos[:2] - centre[:2]) > half[:2])
        if pos[2] < top - DROP_MARGIN or off_edge:
            out.append(name)
    return tuple(out)


class StirJudge:
    """Accumulates the path a point (the spoon's tip) travels inside a vessel, to judge stirring.

    Call :meth:`sample` at a steady rate (every control step or at the perception rate); it keeps
    the time and position of each sample, and whether the point was inside.
    """

    def __init__(self, world: World, tip_site: str = "spoon_tip", vessel: str = "cup"):
        self._world = world
        self._tip = world.data.site_xpos[world.site_id(tip_site)]
        """A view of the tip's position in the simulator's state."""
        self._inside_vessel = VesselInside(world, vessel)
        self._times: list[float] = []
        self._points: list[np.ndarray] = []
        self._inside: list[bool] = []

    def sample(self) -> None:
        """Record the tip's current position."""
        point = self._tip.copy()
        self._times.append(float(self._world.data.time))
        self._points.append(point)
        self._inside.append(bool(self._inside_vessel(point[None])[0]))

    def path_inside(self, window: float | None = None) -> float:
        """Path length, m, travelled with both ends of a step inside the vessel, over the last ``window`` s."""
        if len(self._times) < 2:
            return 0.0
        times = np.array(self._times)
        points = np.array(self._points)
        inside = np.array(self._inside)
        steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        keep = inside[1:] & inside[:-1]
        if window is not None:
            keep &= times[:-1] >= times[-1] - window - 1e-9
        return float(steps[keep].sum())

    def stirred(self, min_path: float = 0.15, window: float | None = None) -> bool:
        """Whether the tip moved at least ``min_path`` m inside the vessel (about two turns in the cup)."""
        return self.path_inside(window) >= min_path
