"""The Franka arms as ktdsl drives them: torque motors, the hand's servo, TCP site and pads, on an MjSpec."""

from __future__ import annotations

from functools import partial
from pathlib import Path

import mujoco
import numpy as np

from ktdsl.robot.arms.profile import GripperSpec, RobotProfile

GENERATOR = Path(__file__)
"""This file: part of every Franka cache key, so a change here regenerates the models."""

FRANKA_TORQUE_LIMITS = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
"""N·m, the Panda's and FR3's joint torque limits (Franka's datasheets)."""
FRANKA_HAND_STROKE = 0.08
"""m, the Franka Hand's full opening (40 mm per finger)."""
FRANKA_HAND_FORCE = 70.0
"""N, the Franka Hand's continuous grip force."""
TCP_OFFSET = 0.1034
"""m from the hand's frame to the centre of the fingertip pads along its z axis (Franka's ``panda_hand_tcp``)."""
FINGER_RANGE = (0.0, FRANKA_HAND_STROKE / 2)
FINGER_ARMATURE = 0.1
"""kg, each finger's reflected drive inertia. With the bare 15 g fingers (and lwr4.xml's 0.01) the fingers
chatter by 5 mm on the bottle's wall when the pads sit across two of its boxes, and the bottle slips out."""
READY_Q = np.array([0.0, 0.062, 0.0, -1.8663, 0.0, 1.9283, -np.pi / 4])
"""rad: the TCP where lwr4.xml's home pose puts it (0.58 m in front of the base, 0.38 m up, pointing down),
with joints 1, 3 and 5 at zero (solved once by IK on the Panda; the FR3 has the same kinematics)."""
_TURN_Z = np.array([np.cos(np.pi / 4), 0.0, 0.0, -np.sin(np.pi / 4)])
"""The TCP's frame in the hand's: x along the hand's -y. Either sign closes the same symmetric fingers; this one
puts the wrist of the ready posture at Franka's usual -45 degrees, far from its limits."""
# The robot never collides with itself but touches anything with contype bit 1 (as lwr4.xml's geoms).
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 2, 1


def finish_franka(spec: mujoco.MjSpec, profile: RobotProfile, hand: str, pads: dict[str, list[str]]) -> None:
    """Turn a Franka arm + hand spec into the shape :mod:`ktdsl.robot.sim` drives, in place.

    hand : the body the fingers hang from; the TCP site goes ``TCP_OFFSET`` along its z axis.
    pads : per finger body, the geoms the fingertips grasp with (made stiff, high-friction, condim 4 as
        lwr4.xml's pads, so a grasp holds the same bottle).

    The gripper gets lwr4.xml's parts: the two finger slides summed on the tendon ``grip_width``, a
    near-hard equality keeping them symmetric (the real hand's rack does that), and a force-limited
    position servo on the tendon. Every arm joint gets a torque motor with ctrlrange = its torque limit.
    """
    for geom in spec.geoms:
        if geom.contype or geom.conaffinity:
            geom.contype, geom.conaffinity, geom.margin = ROBOT_CONTYPE, ROBOT_CONAFFINITY, 0.0
    for body, names in pads.items():
        for geom in spec.body(body).geoms:
            if geom.name in names:
                geom.condim, geom.priority = 4, 1
                geom.friction = [1.0, 0.02, 0.0001]
                geom.solref = [0.004, 1.0]
    left, right = profile.gripper.fingers
    for finger in (left, right):
        joint = spec.joint(finger)
        joint.range = list(FINGER_RANGE)
        joint.damping, joint.armature, joint.frictionloss = [100.0, 0.0, 0.0], FINGER_ARMATURE, 0.0
        joint.solref_limit = [0.004, 1.0]
        joint.actfrcrange = [0.0, 0.0]
    # The hand's fingers slide along its y axis; the TCP's x axis is the closing direction (as in lwr4.xml).
    carrier, pos, quat = _on_moving_body(spec.body(hand), np.array([0.0, 0.0, TCP_OFFSET]), _TURN_Z)
    tcp = carrier.add_site()
    tcp.name, tcp.pos, tcp.quat, tcp.size, tcp.group = profile.tcp_site, pos, quat, [0.006, 0, 0], 4
    # The URDF's mimic joint becomes a soft equality; finger_sync replaces it.
    for equality in list(spec.equalities):
        spec.delete(equality)
    width = spec.add_tendon()
    width.name = "grip_width"
    width.wrap_joint(left, 1.0)
    width.wrap_joint(right, 1.0)
    sync = spec.add_equality()
    sync.type, sync.name1, sync.name2, sync.name = mujoco.mjtEq.mjEQ_JOINT, right, left, "finger_sync"
    sync.data[:5] = [0.0, 1.0, 0.0, 0.0, 0.0]
    sync.solref = [0.004, 1.0]
    sync.solimp = [0.999, 0.9999, 0.001, 0.5, 2.0]
    for joint, limit in zip(profile.joints, profile.torque_limits, strict=True):
        motor = spec.add_actuator()
        motor.name, motor.target, motor.trntype = joint, joint, mujoco.mjtTrn.mjTRN_JOINT
        motor.ctrlrange, motor.ctrllimited = [-limit, limit], 1
    servo = spec.add_actuator()
    servo.name, servo.target, servo.trntype = profile.gripper.actuator, "grip_width", mujoco.mjtTrn.mjTRN_TENDON
    servo.set_to_position(kp=2000.0)
    servo.ctrlrange, servo.ctrllimited = [-0.05, profile.gripper.max_width], 1
    servo.forcerange, servo.forcelimited = [-40.0, 40.0], 1


def _on_moving_body(body: mujoco.MjsBody, pos: np.ndarray, quat: np.ndarray) -> tuple[mujoco.MjsBody, list, list]:
    """The nearest ancestor of ``body`` (itself included) that has a joint, and the pose given in ``body``'s frame
    expressed in that ancestor's.

    Pinocchio 3.x misplaces a site on a body welded below another welded body (the Panda's hand below
    ``panda_link8``: 0.1 m off); on the moving body it agrees with MuJoCo to 1e-15.
    """
    while not body.joints:
        parent_pos, parent_quat = np.zeros(3), np.zeros(4)
        mujoco.mju_mulPose(parent_pos, parent_quat, np.asarray(body.pos), np.asarray(body.quat), pos, quat)
        pos, quat, body = parent_pos, parent_quat / np.linalg.norm(parent_quat), body.parent
    return body, list(pos), list(quat)


def write_compiled_inertias(spec: mujoco.MjSpec) -> None:
    """Give every body the explicit inertia MuJoCo compiled for it.

    Pinocchio's MJCF reader does not derive inertias from geoms the way MuJoCo does (meshes, bodies
    without an ``<inertial>``), so the file it reads must state them.
    """
    model = spec.compile()
    for body in spec.bodies[1:]:
        index = model.body(body.name).id
        body.explicitinertial = True
        body.fullinertia = np.full(6, np.nan)
        body.mass = model.body_mass[index]
        body.ipos = model.body_ipos[index]
        body.iquat = model.body_iquat[index]
        body.inertia = model.body_inertia[index]


def franka_hand(fingers: tuple[str, str]) -> GripperSpec:
    """The Franka Hand on an arm's two finger joints."""
    return GripperSpec(fingers, "gripper", FRANKA_HAND_STROKE, FRANKA_HAND_FORCE)


franka_profile = partial(
    RobotProfile,
    home_q=READY_Q,
    torque_limits=FRANKA_TORQUE_LIMITS,
    tcp_site="tcp",
    translational_stiffness=2000.0,
    rotational_stiffness=200.0,
    reach=0.855,
    payload=3.0,
    demo_family="franka",
)
"""A Franka arm's :class:`RobotProfile` with what the Panda and the FR3 share (Franka's datasheets) filled in."""
