"""The switch between teaching (gravity compensation) and execution (impedance) is bumpless."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from ktdsl.errors import RobotError
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.cartesian_impedance import CartesianReference
from ktdsl.robot.control.mode_switch import ModeSwitch
from ktdsl.robot.sim.arm import Arm
from ktdsl.runtime.interface import ControlMode
from tests.robot.arm_alone import arm_alone

# Joint velocities as if the teacher let go of an arm moving at ~0.3 m/s at the TCP.
LET_GO = np.array([0.3, -0.2, 0.2, 0.3, -0.3, 0.2, 0.1])


def step(arm: Arm) -> None:
    """One physics step; then the poses in ``data`` are refreshed, as mj_step leaves them one step old."""
    mujoco.mj_step(arm.model, arm.data)
    mujoco.mj_kinematics(arm.model, arm.data)


def make_switch(blend_time: float = 0.2) -> tuple[Arm, ModeSwitch]:
    arm = arm_alone(LWR.home_q, LET_GO, opening=0.06)
    return arm, ModeSwitch(ArmModel.for_arm(arm), blend_time=blend_time)


def run(arm: Arm, switch: ModeSwitch, steps: int) -> np.ndarray:
    torques = np.zeros((steps, 7))
    for k in range(steps):
        torques[k] = switch.torque(arm.data.time, arm.q, arm.dq)
        arm.apply(torques[k])
        step(arm)
    return torques


def largest_jump(torques: np.ndarray) -> float:
    return float(np.abs(np.diff(torques, axis=0)).max())


def test_teach_to_execute_has_no_torque_jump():
    arm, switch = make_switch()
    before = run(arm, switch, 50)
    tcp_at_switch = arm.tcp_pose_base()
    switch.switch(ControlMode.HOLD, arm.data.time, arm.q, arm.dq)
    assert np.abs(pin.log6(switch.reference.pose.actInv(tcp_at_switch)).vector).max() < 1e-12
    assert not switch.reference.twist.any()
    after = run(arm, switch, 600)
    torques = np.vstack([before, after])
    natural = largest_jump(before)
    assert largest_jump(torques) < max(1.0, 3 * natural)
    # The hold catches the drifting arm and brings it back to where it was at the switch.
    assert np.linalg.norm(arm.tcp_pose_base().translation - tcp_at_switch.translation) < 1e-3
    assert np.abs(arm.dq).max() < 1e-2


def test_hard_switch_would_jump():
    arm, switch = make_switch(blend_time=0.0)
    before = run(arm, switch, 50)
    switch.switch(ControlMode.HOLD, arm.data.time, arm.q, arm.dq)
    after = run(arm, switch, 5)
    assert largest_jump(np.vstack([before, after])) > 5.0


def test_execute_to_teach_has_no_torque_jump():
    arm, switch = make_switch()
    switch.switch(ControlMode.EXECUTE, arm.data.time, arm.q, arm.dq)
    start = switch.reference.pose
    moving = CartesianReference.at(pin.SE3(start.rotation, start.translation), np.r_[0.0, 0.2, 0, 0, 0, 0], np.zeros(6))
    run(arm, switch, 200)
    torques = []
    for _ in range(100):
        pose = pin.SE3(start.rotation, start.translation + [0, 0.2 * 0.002, 0])
        start = pose
        switch.track(moving._replace(translation=pose.translation))
        torques.append(switch.torque(arm.data.time, arm.q, arm.dq))
        arm.apply(torques[-1])
        step(arm)
    natural = largest_jump(np.array(torques))
    switch.switch(ControlMode.TEACH, arm.data.time, arm.q, arm.dq)
    after = run(arm, switch, 200)
    assert largest_jump(np.vstack([torques, after])) < max(1.0, 3 * natural)
    now = switch.torque(arm.data.time, arm.q, arm.dq)
    np.testing.assert_allclose(now, switch.gravity.torque(arm.q, arm.dq), atol=1e-12)


def test_blend_lasts_blend_time():
    arm, switch = make_switch()
    switch.switch(ControlMode.HOLD, 0.0, arm.q, arm.dq)
    switch.torque(0.1, arm.q, arm.dq)
    assert switch.blending
    switch.torque(0.2, arm.q, arm.dq)
    assert not switch.blending


def test_tracking_outside_execute_is_refused():
    arm, switch = make_switch()
    with pytest.raises(RobotError, match="execute mode"):
        switch.track(CartesianReference.hold(arm.tcp_pose_base()))
