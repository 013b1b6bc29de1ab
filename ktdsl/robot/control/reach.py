"""Whether the arm can grasp an object where it stands: grasp poses, IK on the Pinocchio model, a clearance check.

An object ``NAME`` declares where the TCP closes on it with a site ``NAME_grasp``. If the site's z axis
points down, the grasp is from above with the site's own frame as the TCP frame (the spoon: fingers
across the handle). Otherwise the grasp is from the side: the TCP approaches along the line from the
robot mount to the site or up to 60 degrees either side of it, level or pitched down by 20 degrees,
fingers closing horizontally (bottle, jar, cup): whichever of these the arm can take first.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np
import pinocchio as pin

from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.inverse_kinematics import solve_ik
from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.scene import MOUNT_SITE
from ktdsl.robot.sim.world import World

POSITION_TOL = 2e-3
"""m: an IK solution must put the TCP this close to the grasp point."""
ROTATION_TOL = 0.02
"""rad: and its orientation this close to the grasp orientation."""
PENETRATION_TOL = 1e-3
"""m: deeper arm contacts with the table or other objects at the grasp configuration count as collisions."""


class ReachResult(NamedTuple):
    """How the arm would grasp an object, and whether it can."""

    name: str
    reachable: bool
    """An IK solution within the joint limits exists and the arm then touches nothing but its target."""
    q: np.ndarray
    """The best joint angles found, rad, shape (7,)."""
    position_error: float
    """m, of the best solution."""
    rotation_error: float
    """rad, of the best solution."""
    collisions: tuple[str, ...]
    """Bodies the arm penetrates at ``q`` (empty when clear)."""


SIDE_APPROACHES = tuple(
    (np.deg2rad(azimuth), np.deg2rad(pitch)) for pitch in (0.0, 20.0) for azimuth in (0.0, 30.0, -30.0, 60.0, -60.0)
)
"""(azimuth, downward pitch), rad, of the side approach relative to the line from the mount, in the order tried."""


def grasp_poses(world: World, name: str) -> tuple[pin.SE3, ...]:
    """The world TCP poses that grasp ``name``, from its ``NAME_grasp`` site (see the module docstring)."""
    site = world.site_id(f"{name}_grasp")
    pos = world.data.site_xpos[site].copy()
    frame = world.data.site_xmat[site].reshape(3, 3)
    if frame[2, 2] < -0.9:
        return (pin.SE3(frame.copy(), pos),)
    mount = world.data.site_xpos[world.site_id(MOUNT_SITE)]
    heading = np.arctan2(pos[1] - mount[1], pos[0] - mount[0])
    poses = []
    for azimuth, pitch in SIDE_APPROACHES:
        level = np.array([np.cos(heading + azimuth), np.sin(heading + azimuth), 0.0])
        closing = np.cross([0.0, 0.0, 1.0], level)
        approach = np.cos(pitch) * level - np.sin(pitch) * np.array([0.0, 0.0, 1.0])
        poses.append(pin.SE3(np.column_stack([closing, np.cross(approach, closing), approach]), pos))
    return tuple(poses)


def reach(world: World, name: str, model: ArmModel | None = None) -> ReachResult:
    """Check that the arm can take one of ``name``'s grasp poses (IK from a few starts) without hitting anything.

    Returns the first clear solution, or the closest attempt when there is none.
    """
    arm = Arm(world.model, world.data, world.robot)
    model = ArmModel.for_arm(arm) if model is None else model
    attempts: list[tuple[float, ReachResult]] = []
    for pose in grasp_poses(world, name):
        target = model.to_base(pose)
        for start in (world.robot.home_q, *world.robot.restarts):
            # The whole joint range is allowed: a grasp at a limit is still a grasp.
            q, pos_err, rot_err, converged = solve_ik(
                model, target, start, position_tol=POSITION_TOL, rotation_tol=ROTATION_TOL, limit_margin=0.0
            )
            collisions = arm_collisions(world, q, name) if converged else ()
            result = ReachResult(name, converged and not collisions, q, pos_err, rot_err, collisions)
            if result.reachable:
                return result
            attempts.append((pos_err / POSITION_TOL + rot_err / ROTATION_TOL + len(collisions), result))
    return min(attempts, key=lambda attempt: attempt[0])[1]


def arm_collisions(world: World, q: np.ndarray, target: str) -> tuple[str, ...]:
    """Bodies other than ``target`` (and its particles) that the open-handed arm penetrates at ``q``, shape (7,)."""
    model = world.model
    scratch = mujoco.MjData(model)
    scratch.qpos[:] = world.data.qpos
    robot = world.robot
    for joint, angle in zip(robot.joints, q, strict=True):
        scratch.qpos[model.jnt_qposadr[model.joint(joint).id]] = angle
    # The arm reaches for an object with the gripper open.
    for finger in robot.fingers:
        scratch.qpos[model.jnt_qposadr[model.joint(finger).id]] = robot.gripper.max_width / 2
    mujoco.mj_forward(model, scratch)
    arm_root = Arm(model, world.data, robot).base_body_id
    arm_bodies = {b for b in range(model.nbody) if _descends(model, b, arm_root)}
    hits: set[str] = set()
    for contact in scratch.contact[: scratch.ncon]:
        bodies = (model.geom_bodyid[contact.geom1], model.geom_bodyid[contact.geom2])
        if contact.dist > -PENETRATION_TOL or (bodies[0] in arm_bodies) == (bodies[1] in arm_bodies):
            continue
        other = model.body(bodies[1] if bodies[0] in arm_bodies else bodies[0]).name
        if other != target and not other.startswith(f"{target}/"):
            hits.add(other)
    return tuple(sorted(hits))


def _descends(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = model.body_parentid[body]
    return False
