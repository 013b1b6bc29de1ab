"""The simulated world: a scene file compiled with the arm, its particles and a seeded placement, settled."""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from ktdsl.errors import RobotError
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.arms.profile import RobotProfile
from ktdsl.robot.sim import placement as placing
from ktdsl.robot.sim.arm import attach_arm
from ktdsl.robot.sim.particles import ParticleSpec, add_particles, particle_specs
from ktdsl.robot.sim.scene import (
    MOUNT_SITE,
    compile_scene,
    load_scene_spec,
    scene_objects,
    set_welds,
    weld_riders,
    weldable_riders,
    welded,
)

PROXIMITY_PREFIX = "proximity:"
REACH_FRAME_PREFIX = "reach_frame:"
SETTLE_STEPS = 300


@dataclass(frozen=True)
class World:
    """A compiled, placed and settled scene. ``data`` is live; everything else is fixed at build time."""

    model: mujoco.MjModel
    data: mujoco.MjData
    objects: tuple[str, ...]
    """The perceivable objects: top-level bodies with a free joint declared in the scene file."""
    particles: dict[str, tuple[str, ...]]
    """Particle body names per container object."""
    placement: dict[str, placing.Pose2D]
    scene_path: Path
    seed: int
    has_arm: bool
    robot: RobotProfile = LWR
    """The arm on the pedestal (when ``has_arm``)."""

    def proximity_radii(self) -> dict[str, float]:
        """Per-object proximity radii from ``<numeric name="proximity:NAME" data="r"/>``, m."""
        return self._object_numerics(PROXIMITY_PREFIX)

    def reach_frame_objects(self) -> frozenset[str]:
        """Objects whose taught goals live in their reach frame (``<numeric name="reach_frame:NAME" data="1"/>``)."""
        return frozenset(obj for obj, on in self._object_numerics(REACH_FRAME_PREFIX).items() if on)

    def _object_numerics(self, prefix: str) -> dict[str, float]:
        """The first value of each ``<numeric name="PREFIXNAME">``, by object NAME; a non-object is an error."""
        values: dict[str, float] = {}
        for i in range(self.model.nnumeric):
            name = self.model.numeric(i).name
            if name.startswith(prefix):
                obj = name[len(prefix) :]
                if obj not in self.objects:
                    raise RobotError(f"numeric {name!r} names no object; objects: {', '.join(self.objects)}")
                values[obj] = float(self.model.numeric(i).data[0])
        return values

    def body_id(self, name: str) -> int:
        """The body id of an object (or any body), with the valid object names on a miss."""
        body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if body < 0:
            raise RobotError(f"no body {name!r} in {self.scene_path}; objects: {', '.join(self.objects)}")
        return body

    def body_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """The world pose of body ``name``: position, shape (3,), and quaternion, shape (4,) wxyz (copies)."""
        body = self.body_id(name)
        return self.data.xpos[body].copy(), self.data.xquat[body].copy()

    def set_body_pose(self, name: str, pos: np.ndarray, quat: np.ndarray | None = None) -> None:
        """Teleport a free body to ``pos``, shape (3,), and ``quat``, shape (4,) wxyz, at rest; then forward.

        For building test states and for scripted scene changes (moving a removed cap away).
        """
        body = self.body_id(name)
        joint = self.model.body_jntadr[body]
        if joint < 0 or self.model.jnt_type[joint] != mujoco.mjtJoint.mjJNT_FREE:
            raise RobotError(f"body {name!r} has no free joint; objects: {', '.join(self.objects)}")
        qadr, vadr = self.model.jnt_qposadr[joint], self.model.jnt_dofadr[joint]
        self.data.qpos[qadr : qadr + 3] = pos
        if quat is not None:
            self.data.qpos[qadr + 3 : qadr + 7] = np.asarray(quat) / np.linalg.norm(quat)
        self.data.qvel[vadr : vadr + 6] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def particle_ids(self, container: str) -> np.ndarray:
        """Body ids, shape (n,), of the particles that started in ``container``."""
        if container not in self.particles:
            valid = ", ".join(sorted(self.particles)) or "none"
            raise RobotError(f"{container!r} holds no particles; containers with particles: {valid}")
        return np.array([self.body_id(name) for name in self.particles[container]], dtype=int)

    def site_id(self, name: str) -> int:
        """The id of site ``name``, with the valid site names on a miss."""
        site = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, name)
        if site < 0:
            names = sorted(self.model.site(i).name for i in range(self.model.nsite) if self.model.site(i).name)
            raise RobotError(f"no site {name!r} in {self.scene_path}; sites: {', '.join(names)}")
        return site


def compose_spec(
    scene_path: str | Path,
    seed: int = 0,
    particles: bool = True,
    arm: bool = True,
    fills: Mapping[str, ParticleSpec] | None = None,
    welds: Mapping[str, bool] | None = None,
    robot: RobotProfile = LWR,
) -> tuple[mujoco.MjSpec, tuple[str, ...], dict[str, tuple[str, ...]], dict[str, placing.Pose2D], bool]:
    """The scene spec with objects placed under ``seed``, particles added and ``robot``'s arm attached (if any).

    fills : overrides the scene's ``particles:NAME`` numerics per container (count, radius, mass).

    Returns the spec, the object names, particle names per container, the placement and whether an arm
    was attached.
    """
    spec = load_scene_spec(scene_path)
    objects = scene_objects(spec)
    if spec.site(MOUNT_SITE) is None and arm:
        raise RobotError(f"{scene_path}: the scene has no site {MOUNT_SITE!r} for the arm's base")
    set_welds(spec, welds or {})
    ranges = placing.read_ranges(spec)
    unknown = sorted(set(ranges) - set(objects))
    if unknown:
        raise RobotError(f"placement ranges for non-objects {unknown}; objects: {', '.join(objects)}")
    # An object welded on (the cap on its bottle) rides its host, wherever its own range would put it.
    for rider in weld_riders(spec, tuple(name for name in ranges if name not in welded(spec))):
        ranges.pop(rider, None)
    radii = _footprints(str(Path(scene_path).resolve()), Path(scene_path).stat().st_mtime_ns, tuple(ranges))
    mount = np.array(spec.site(MOUNT_SITE).pos[:2]) if spec.site(MOUNT_SITE) is not None else np.zeros(2)
    layout = placing.sample_placement(ranges, radii, seed, mount, unreached=weldable_riders(spec, objects))
    placing.apply_placement(spec, layout, weld_riders(spec, tuple(layout)))
    filled: dict[str, tuple[str, ...]] = {}
    if particles:
        declared = particle_specs(spec)
        unknown = sorted(set(fills or {}) - set(declared))
        if unknown:
            raise RobotError(f"no particles:NAME filling for {unknown}; containers: {', '.join(declared)}")
        for container, fill in {**declared, **(fills or {})}.items():
            filled[container] = add_particles(spec, container, fill)
    if arm:
        attach_arm(spec, mount_site=MOUNT_SITE, profile=robot)
    return spec, objects, filled, layout, arm


def settle(model: mujoco.MjModel, data: mujoco.MjData, steps: int, has_arm: bool, robot: RobotProfile = LWR) -> None:
    """Step ``steps`` times so objects and particles come to rest; the arm (if any) holds its pose.

    The arm is held by gravity compensation from MuJoCo's own bias forces (exact at rest), so settling
    needs no controller and leaves the arm where it started.
    """
    if not has_arm:
        mujoco.mj_step(model, data, steps)
        return
    dofs = np.array([model.jnt_dofadr[model.joint(name).id] for name in robot.joints])
    motors = np.array([model.actuator(name).id for name in robot.joints])
    for _ in range(steps):
        mujoco.mj_step1(model, data)
        data.ctrl[motors] = data.qfrc_bias[dofs]
        mujoco.mj_step2(model, data)


@functools.lru_cache(maxsize=8)
def _footprints(path: str, mtime_ns: int, names: tuple[str, ...]) -> dict[str, float]:
    """Footprints from the authored scene alone (no particles, no arm), cached per file version."""
    del mtime_ns  # part of the cache key only: an edited file gets new footprints
    return placing.footprint_radii(compile_scene(path), names)


def build_world(
    scene_path: str | Path,
    seed: int = 0,
    particles: bool = True,
    arm: bool = True,
    settle_steps: int = SETTLE_STEPS,
    edit: Callable[[mujoco.MjSpec], None] | None = None,
    fills: Mapping[str, ParticleSpec] | None = None,
    welds: Mapping[str, bool] | None = None,
    robot: RobotProfile = LWR,
) -> World:
    """Compile ``scene_path`` with a seeded placement, particles and ``robot``'s arm, and let it settle.

    edit : called with the composed spec just before compiling, to add what a caller needs (a co-worker's
        mocap hand, a test fixture's weld); bodies it adds are not objects.
    fills : per-container particle count, radius and mass, overriding the scene file's.
    welds : weld equalities to switch on or off at the start (``{"cap_on": True}`` closes the bottle).

    The placement lives in the model's ``qpos0``, so ``mj_resetData`` returns to the unsettled layout
    (with the arm at zero angles; the built world starts it at the profile's ``home_q``).
    """
    spec, objects, filled, layout, has_arm = compose_spec(scene_path, seed, particles, arm, fills, welds, robot)
    if edit is not None:
        edit(spec)
    try:
        model = spec.compile()
    except ValueError as exc:
        raise RobotError(f"{scene_path}: the scene does not compile: {exc}") from exc
    data = mujoco.MjData(model)
    if has_arm:
        # The arm starts at its ready posture with the gripper open, clear of the table.
        for name, angle in zip(robot.joints, robot.home_q, strict=True):
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = angle
        for name in robot.fingers:
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = robot.gripper.max_width / 2
        data.ctrl[model.actuator(robot.gripper.actuator).id] = robot.gripper.max_width
    mujoco.mj_forward(model, data)
    settle(model, data, settle_steps, has_arm, robot)
    return World(model, data, objects, filled, layout, Path(scene_path), seed, has_arm, robot)
