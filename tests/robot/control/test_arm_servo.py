"""The simulated arm's servo: MuJoCo's terms of the step agree with Pinocchio's, and the compiled physics step
is the general step (mj_step1, the mode switch's torque, mj_step2) to the bit."""

import mujoco
import numpy as np
import pytest

from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.control import arm_servo
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.arm_servo import MAX_EXTRAPOLATION, ArmServo
from ktdsl.robot.control.cartesian_impedance import CartesianReference
from ktdsl.robot.control.mode_switch import ModeSwitch
from ktdsl.robot.sim.arm import Arm
from ktdsl.runtime.interface import ControlMode
from tests.robot.arm_alone import arm_alone

MOVING = np.array([0.3, -0.2, 0.2, 0.3, -0.3, 0.2, 0.1])


def servo_on(arm: Arm) -> tuple[ArmModel, ArmServo]:
    mujoco.mj_kinematics(arm.model, arm.data)
    model = ArmModel.for_arm(arm)
    return model, ArmServo(arm.model, arm.data, arm, model.base_pose)


def test_the_workspace_fields_follow_each_other_without_overlap():
    offsets = [
        arm_servo.BASE, arm_servo.POSE, arm_servo.JACOBIAN, arm_servo.DJ_DQ, arm_servo.NLE, arm_servo.MASS,
        arm_servo.MASS_INV, arm_servo.INERTIA, arm_servo.DAMPING, arm_servo.PROJECTOR_T, arm_servo.POSTURE_DAMPING,
        arm_servo.SQRT_K, arm_servo.STIFFNESS, arm_servo.TORQUE_LIMITS, arm_servo.TAU, arm_servo.SCALARS,
        arm_servo.SCRATCH,
    ]  # fmt: skip
    # 4×4 base, 4×4 pose, 6×7 J, 6, 7, 7×7 M, 7×7 M⁻¹, 6×6 Λ, 6×6 D, 7×7 Nᵀ, 7 D₀, √K 6, K 6, limits 7, τ 7, 4 scalars.
    assert np.diff(offsets).tolist() == [16, 16, 42, 6, 7, 49, 49, 36, 36, 49, 7, 6, 6, 7, 7, 4]
    assert offsets[0] == 0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mujoco_terms_agree_with_pinocchio(seed):
    rng = np.random.default_rng(seed)
    arm = arm_alone(LWR.home_q + rng.normal(0.0, 0.3, 7), rng.normal(0.0, 0.5, 7), opening=0.04)
    model, servo = servo_on(arm)
    servo.begin()
    mine, theirs = servo.state(arm.q, arm.dq), model.state(arm.q, arm.dq)
    assert np.abs(mine.pose.homogeneous - theirs.pose.homogeneous).max() < 1e-12
    assert np.abs(mine.jacobian - theirs.jacobian).max() < 1e-12
    assert np.abs(mine.dj_dq - theirs.dj_dq).max() < 1e-12
    # Pinocchio locks the fingers at mid-stroke, MuJoCo has them at 2 cm: the masses differ by that alone.
    assert np.abs(mine.mass - theirs.mass).max() < 1e-3
    assert np.abs(mine.mass - mine.mass.T).max() == 0.0
    assert np.abs(mine.mass_inv @ mine.mass - np.eye(7)).max() < 1e-9
    assert np.abs(mine.nle - theirs.nle).max() < 1e-4


def twin_arms() -> list[tuple[Arm, ModeSwitch]]:
    twins = []
    for _ in range(2):
        arm = arm_alone(LWR.home_q, MOVING, opening=0.06)
        model, servo = servo_on(arm)
        twins.append((arm, ModeSwitch(model, servo=servo)))
    return twins


def test_the_compiled_step_is_the_general_step_to_the_bit():
    """One arm steps with ModeSwitch.step, its twin with mj_step1, ModeSwitch.torque and mj_step2, through a
    teaching phase, the blend into execution, set-points carried on between ticks and the blend into a hold."""
    (fast, fast_switch), (slow, slow_switch) = twin_arms()
    start = fast_switch.model.fk(fast.q)
    for k in range(900):
        t = fast.data.time
        if k == 100:
            for arm, switch in ((fast, fast_switch), (slow, slow_switch)):
                switch.switch(ControlMode.EXECUTE, t, arm.q, arm.dq)
        if k >= 100 and k % 5 == 0 and k < 700:
            # A set-point every 5 steps, moving at 0.2 m/s along y, exact 4 steps on.
            reference = CartesianReference.at(start, np.array([0.0, 0.2, 0.0, 0.0, 0.0, 0.3]), np.zeros(6))
            reference = reference._replace(translation=start.translation + [0.0, 0.2 * (t - 0.2), 0.0])
            for switch in (fast_switch, slow_switch):
                switch.track(reference, at=t + 4 * 0.002)
        if k == 700:
            for arm, switch in ((fast, fast_switch), (slow, slow_switch)):
                switch.switch(ControlMode.HOLD, t, arm.q, arm.dq)
        fast_switch.step(t)
        slow_switch.servo.begin()
        slow_switch.servo.finish(slow_switch.torque(t, slow.q, slow.dq))
        assert np.array_equal(fast.tau, slow.tau), k
        assert np.array_equal(fast.data.qpos, slow.data.qpos), k
    # It did move: the execution followed the set-points 7 cm along y.
    moved = fast_switch.model.fk(fast.q).translation - start.translation
    assert moved[1] > 0.05


def test_a_setpoint_is_carried_on_along_its_twist_then_held():
    twist = np.array([0.1, 0.0, -0.2, 0.0, 0.0, 0.5])
    accel = np.array([0.0, 0.4, 0.0, 0.0, 0.0, 0.0])
    held = CartesianReference(np.eye(3), np.array([0.5, 0.0, 0.3]), twist, accel).packed()
    on = CartesianReference.carried_on(held, 0.004)
    assert np.allclose(on.translation, [0.5 + 0.0004, 0.5 * 0.4 * 0.004**2, 0.3 - 0.0008], atol=1e-15)
    assert np.allclose(on.twist, twist + accel * 0.004, atol=1e-15)
    angle = 0.5 * 0.004
    assert np.allclose(on.rotation[:2, :2], [[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    back = CartesianReference.carried_on(held, -0.008)
    assert np.isclose(back.translation[0], 0.5 - 0.0008)

    # The mode switch carries a set-point on for MAX_EXTRAPOLATION at most: without a next one, the arm stops
    # there (it would be 6 cm on after 0.6 s at 0.1 m/s).
    arm = arm_alone(LWR.home_q, opening=0.06)
    model, servo = servo_on(arm)
    switch = ModeSwitch(model, servo=servo, blend_time=0.0)
    start = model.fk(arm.q)
    switch.switch(ControlMode.EXECUTE, 0.0, arm.q, arm.dq)
    switch.track(CartesianReference.at(start, np.array([0.1, 0.0, 0.0, 0.0, 0.0, 0.0]), np.zeros(6)), at=0.0)
    for _ in range(300):
        switch.step(arm.data.time)
    mujoco.mj_kinematics(arm.model, arm.data)
    moved = model.fk(arm.q).translation - start.translation
    assert moved[0] == pytest.approx(0.1 * MAX_EXTRAPOLATION, abs=5e-4)
