"""Particles that fill a container (water, coffee powder): the scene's fillings and the spheres they become."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ktdsl.errors import RobotError
from ktdsl.robot.sim.scene import PARTICLE_SEPARATOR, body_numerics

PARTICLES_PREFIX = "particles:"
PARTICLE_CONTYPE = 4
"""Collision bit of particles; vessels carry it too, the arm (bit 2) does not (see scenes/kitchen.xml)."""


@dataclass(frozen=True)
class ParticleSpec:
    """How a container is filled: ``count`` spheres of ``radius`` m and ``mass`` kg."""

    count: int
    radius: float
    mass: float


def particle_specs(spec: mujoco.MjSpec) -> dict[str, ParticleSpec]:
    """The ``particles:NAME`` fillings of a scene, checked against its bodies and ``NAME_fill`` sites."""
    fills: dict[str, ParticleSpec] = {}
    for numeric_name, name, data in body_numerics(spec, PARTICLES_PREFIX, "count radius mass"):
        if data[0] < 0 or data[1] <= 0 or data[2] <= 0:
            raise RobotError(f"numeric {numeric_name!r} needs count >= 0, radius and mass > 0")
        if spec.site(f"{name}_fill") is None:
            raise RobotError(f"numeric {numeric_name!r} needs a cylinder site '{name}_fill' in body {name!r}")
        fills[name] = ParticleSpec(int(data[0]), float(data[1]), float(data[2]))
    return fills


def fill_positions(spec: mujoco.MjSpec, container: str, fill: ParticleSpec) -> np.ndarray:
    """World positions, shape (count, 3), of a container's particles on a grid inside its fill site.

    The grid spacing leaves 1 mm between spheres so nothing starts in contact; layers stack from the
    bottom of the site up, and the container's pose (after placement) carries them.
    """
    site = spec.site(f"{container}_fill")
    radius, half_height = float(site.size[0]), float(site.size[1])
    pitch = 2 * fill.radius + 0.001
    reach = radius - fill.radius
    steps = np.arange(-np.floor(reach / pitch), np.floor(reach / pitch) + 1) * pitch
    layer = np.array([(x, y) for x in steps for y in steps if np.hypot(x, y) <= reach])
    n_layers = int(np.floor((2 * half_height - 2 * fill.radius) / pitch)) + 1
    if len(layer) == 0 or len(layer) * n_layers < fill.count:
        raise RobotError(
            f"'{container}_fill' holds {len(layer) * n_layers} particles of radius {fill.radius} m, "
            f"{fill.count} asked for; enlarge the site or lower the count"
        )
    points = []
    for k in range(fill.count):
        x, y = layer[k % len(layer)]
        z = -half_height + fill.radius + (k // len(layer)) * pitch
        points.append(np.array(site.pos) + np.array([x, y, z]))
    body = spec.body(container)
    quat = np.array(body.quat, dtype=float)
    quat /= np.linalg.norm(quat)
    world = np.zeros((fill.count, 3))
    for k, local in enumerate(points):
        rotated = np.zeros(3)
        mujoco.mju_rotVecQuat(rotated, local, quat)
        world[k] = np.array(body.pos) + rotated
    return world


def add_particles(spec: mujoco.MjSpec, container: str, fill: ParticleSpec) -> tuple[str, ...]:
    """Add a container's particles to ``spec`` as free spheres that meet only vessels and each other."""
    names = []
    for k, pos in enumerate(fill_positions(spec, container, fill)):
        name = f"{container}{PARTICLE_SEPARATOR}{k}"
        body = spec.worldbody.add_body(name=name, pos=pos)
        body.add_freejoint()
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[fill.radius, 0, 0],
            mass=fill.mass,
            contype=PARTICLE_CONTYPE,
            conaffinity=PARTICLE_CONTYPE,
            rgba=[0.2, 0.45, 0.95, 1.0] if fill.radius >= 0.004 else [0.35, 0.2, 0.1, 1.0],
        )
        names.append(name)
    return tuple(names)
