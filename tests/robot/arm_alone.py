"""The arm alone on a fixed base (its own MJCF, no scene), as the control and learning tests drive it."""

from __future__ import annotations

import mujoco
import numpy as np

from ktdsl.robot.arms.lwr import LWR, LWR_XML
from ktdsl.robot.sim.arm import Arm


def arm_alone(q0: np.ndarray = LWR.home_q, dq0: np.ndarray | None = None, opening: float | None = None) -> Arm:
    """The arm at ``q0`` (7,) with velocity ``dq0`` (7,); with ``opening`` (m), the gripper holds that width.

    The fingers start where the gripper's command puts them, so they do not jolt the arm on the first steps.
    """
    model = mujoco.MjModel.from_xml_path(str(LWR_XML))
    data = mujoco.MjData(model)
    arm = Arm(model, data)
    if opening is not None:
        data.qpos[arm.finger_qpos_adr] = opening / 2
        data.ctrl[arm.gripper_actuator_id] = opening
    arm.set_q(q0, dq0)
    return arm
