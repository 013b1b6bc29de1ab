"""Execution mode: Cartesian impedance tracks paths, is critically damped, and keeps posture in the null space."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.cartesian_impedance import CartesianImpedance, CartesianReference
from ktdsl.robot.sim.arm import Arm
from tests.robot.arm_alone import arm_alone


def step(arm: Arm) -> None:
    """One physics step; then the poses in ``data`` are refreshed, as mj_step leaves them one step old."""
    mujoco.mj_step(arm.model, arm.data)
    mujoco.mj_kinematics(arm.model, arm.data)


def make_arm(q0: np.ndarray = LWR.home_q) -> tuple[Arm, ArmModel]:
    arm = arm_alone(q0, opening=0.06)
    return arm, ArmModel.for_arm(arm)


def circle(centre: np.ndarray, rotation: np.ndarray, radius: float, speed: float, ramp: float):
    """A horizontal circle through ``centre + [0, radius, 0]``'s start, speed ramped in min-jerk over ``ramp`` s."""
    omega = speed / radius

    def phase(t: float) -> tuple[float, float, float]:
        if t >= ramp:
            return omega * (ramp / 2 + t - ramp), omega, 0.0
        s = t / ramp
        return omega * ramp * (s**3 - s**4 / 2), omega * (3 * s**2 - 2 * s**3), omega * (6 * s - 6 * s**2) / ramp

    def reference(t: float) -> CartesianReference:
        a, da, dda = phase(t)
        radial, tangent = np.array([-np.sin(a), -np.cos(a), 0.0]), np.array([np.cos(a), -np.sin(a), 0.0])
        p = centre + radius * np.array([np.sin(a), np.cos(a), 0.0])
        v = radius * da * tangent
        acc = radius * dda * tangent + radius * da**2 * radial
        return CartesianReference.at(pin.SE3(rotation, p), np.r_[v, 0, 0, 0], np.r_[acc, 0, 0, 0])

    return reference


@pytest.mark.parametrize("timed", [False, True], ids=["designed every step", "designed every 10 ms"])
def test_tracks_a_0_2_m_per_s_circle_within_3_mm_rms(timed: bool):
    arm, model = make_arm()
    control = CartesianImpedance(model)
    start = model.fk(LWR.home_q)
    radius = 0.1
    reference = circle(start.translation - [0, radius, 0], start.rotation, radius, speed=0.2, ramp=0.5)
    steps = round((0.5 + 2 * np.pi * radius / 0.2) / arm.model.opt.timestep)
    errors, rotation_errors = np.zeros(steps), np.zeros(steps)
    peak_tau, peak_dq = np.zeros(7), np.zeros(7)
    for k in range(steps):
        t = arm.data.time
        tau = control.torque(arm.q, arm.dq, reference(t), t if timed else None)
        arm.apply(tau)
        step(arm)
        target, pose = reference(arm.data.time).pose, arm.tcp_pose_base()
        errors[k] = np.linalg.norm(pose.translation - target.translation)
        rotation_errors[k] = np.linalg.norm(pin.log3(target.rotation @ pose.rotation.T))
        peak_tau, peak_dq = np.maximum(peak_tau, np.abs(tau)), np.maximum(peak_dq, np.abs(arm.dq))
    assert np.sqrt(np.mean(errors**2)) < 3e-3
    assert errors.max() < 5e-3
    assert rotation_errors.max() < np.deg2rad(1.0)
    assert np.all(peak_tau < LWR.torque_limits)
    assert np.all(peak_dq < LWR.velocity_limits)


def test_without_feed_forward_tracking_is_worse():
    arm, model = make_arm()
    control = CartesianImpedance(model)
    start = model.fk(LWR.home_q)
    reference = circle(start.translation - [0, 0.1, 0], start.rotation, 0.1, speed=0.2, ramp=0.5)
    errors = []
    for _ in range(1000):
        r = reference(arm.data.time)
        arm.apply(control.torque(arm.q, arm.dq, CartesianReference.hold(r.pose)))
        step(arm)
        errors.append(np.linalg.norm(arm.tcp_pose_base().translation - reference(arm.data.time).pose.translation))
    assert np.sqrt(np.mean(np.square(errors))) > 1e-2


def test_step_response_is_critically_damped():
    arm, model = make_arm()
    control = CartesianImpedance(model)
    start = model.fk(LWR.home_q)
    offset = np.array([0.02, -0.01, 0.015])
    target = CartesianReference.hold(pin.SE3(start.rotation, start.translation + offset))
    direction = offset / np.linalg.norm(offset)
    progress = []
    for _ in range(500):
        arm.apply(control.torque(arm.q, arm.dq, target))
        step(arm)
        progress.append((arm.tcp_pose_base().translation - start.translation) @ direction / np.linalg.norm(offset))
    progress = np.array(progress)
    # Critically damped: no overshoot, settled within a second (ω ≈ 20 rad/s for Λ ≈ 5 kg).
    assert progress.max() < 1.01
    assert abs(progress[-1] - 1.0) < 0.01
    # And not over-damped either: half-way within 0.15 s.
    assert progress[75] > 0.5


def test_null_space_posture_moves_the_elbow_not_the_tcp():
    arm, model = make_arm()
    posture = LWR.home_q + np.array([0.0, 0.0, 0.6, 0.0, 0.0, 0.0, 0.0])
    control = CartesianImpedance(model, posture=posture)
    hold = CartesianReference.hold(model.fk(LWR.home_q))
    drift = 0.0
    for _ in range(1500):
        arm.apply(control.torque(arm.q, arm.dq, hold))
        step(arm)
        drift = max(drift, float(np.linalg.norm(arm.tcp_pose_base().translation - hold.pose.translation)))
    assert abs(arm.q[2] - LWR.home_q[2]) > 0.2
    assert drift < 1e-3


def test_far_target_saturates_at_the_torque_limits():
    arm, model = make_arm()
    control = CartesianImpedance(model)
    far = CartesianReference.hold(pin.SE3(np.eye(3), np.array([1.5, 1.0, 1.5])))
    tau = control.torque(arm.q, arm.dq, far)
    assert np.all(np.abs(tau) <= LWR.torque_limits)
    assert np.any(np.isclose(np.abs(tau), LWR.torque_limits))


def test_holding_at_rest_commands_gravity():
    arm, model = make_arm()
    control = CartesianImpedance(model, posture=LWR.home_q)
    tau = control.torque(LWR.home_q, np.zeros(7), CartesianReference.hold(model.fk(LWR.home_q)))
    np.testing.assert_allclose(tau, model.gravity(LWR.home_q), atol=1e-9)


def test_singular_straight_arm_stays_finite():
    arm, model = make_arm(np.zeros(7))
    control = CartesianImpedance(model)
    up = model.fk(np.zeros(7))
    target = CartesianReference.hold(pin.SE3(up.rotation, up.translation + [0, 0, 0.05]))
    tau = control.torque(np.zeros(7), np.zeros(7), target)
    assert np.all(np.isfinite(tau)) and np.all(np.abs(tau) <= LWR.torque_limits)


def test_the_design_is_made_once_per_period_and_the_rest_every_step():
    arm, model = make_arm()
    control = CartesianImpedance(model, design_period=0.01)
    hold = CartesianReference.hold(model.fk(LWR.home_q))
    designs, torques = [], []
    for _ in range(11):
        torques.append(control.torque(arm.q, arm.dq, hold, arm.data.time))
        designs.append(control.design)
        arm.apply(torques[-1] + 5.0)  # a push, so the arm moves and each step's torque differs
        step(arm)
    # 2 ms steps: designs at 0, 10 and 20 ms; every step's torque is its own.
    assert [i for i in range(1, 11) if designs[i] is not designs[i - 1]] == [5, 10]
    assert all(not np.array_equal(a, b) for a, b in zip(torques[:-1], torques[1:], strict=True))
    # At 22 ms the design is 2 ms old: the torque is the exact law's to within what that age changes.
    exact = CartesianImpedance(model).torque(arm.q, arm.dq, hold)
    aged = control.torque(arm.q, arm.dq, hold, arm.data.time)
    assert control.design is designs[-1]
    assert not np.array_equal(aged, exact)
    np.testing.assert_allclose(aged, exact, rtol=0.0, atol=0.02)
    # Without a time the design is made at the call: the exact law.
    np.testing.assert_array_equal(control.torque(arm.q, arm.dq, hold), exact)


def test_a_design_lapack_refuses_is_a_located_robot_error():
    from ktdsl.errors import RobotError
    from ktdsl.robot.arms.lwr import LWR
    from ktdsl.robot.control.arm_model import ArmModel

    control = CartesianImpedance(ArmModel())
    q = LWR.home_q.copy()
    reference = CartesianReference.hold(control.model.fk(q))
    with pytest.raises(RobotError, match=r"task-space design failed at q = \[nan"):
        control.torque(np.full(7, np.nan), np.zeros(7), reference, t=0.0)
