"""Teaching mode: gravity compensation holds the arm where it is left."""

import mujoco
import numpy as np

from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.gravity_compensation import GravityCompensation
from ktdsl.robot.sim.arm import Arm
from tests.robot.arm_alone import arm_alone


def run(q0: np.ndarray, seconds: float) -> tuple[Arm, float]:
    arm = arm_alone(q0, opening=0.11)
    control = GravityCompensation(ArmModel.for_arm(arm))
    drift = 0.0
    for _ in range(round(seconds / arm.model.opt.timestep)):
        arm.apply(control.torque(arm.q, arm.dq))
        mujoco.mj_step(arm.model, arm.data)
        drift = max(drift, float(np.abs(arm.q - q0).max()))
    return arm, drift


def test_holds_home_pose_for_5_s():
    _, drift = run(LWR.home_q, 5.0)
    assert drift < 1e-6


def test_holds_random_poses():
    rng = np.random.default_rng(7)
    for _ in range(3):
        q0 = rng.uniform(-1.5, 1.5, size=7)
        _, drift = run(q0, 1.0)
        assert drift < 1e-6


def test_without_compensation_the_arm_falls():
    arm = arm_alone(LWR.home_q)
    for _ in range(100):
        mujoco.mj_step(arm.model, arm.data)
    assert np.abs(arm.q - LWR.home_q).max() > 1e-2
