"""The gripper: force-limited open/close, its state, holding detection, and a grasp-lift-shake that holds."""

from collections.abc import Callable

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from ktdsl.errors import RobotError
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.cartesian_impedance import CartesianReference
from ktdsl.robot.control.mode_switch import ModeSwitch
from ktdsl.robot.sim.arm import Arm, attach_arm
from ktdsl.robot.sim.gripper import Gripper, GripperState
from ktdsl.runtime.interface import ControlMode

SCENE = """
<mujoco>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="table" pos="0.6 0.1 0.23"><geom type="box" size="0.25 0.3 0.02"/></body>
    {objects}
    <site name="robot_mount"/>
  </worldbody>
</mujoco>
"""
# A 0.3 kg bottle-like cylinder of radius 3 cm standing on the table.
BOTTLE = """<body name="bottle" pos="0.55 0.2 0.35"><freejoint/>
  <geom type="cylinder" size="0.03 0.1" mass="0.3" friction="0.8 0.005 0.0001"/></body>"""


class Rig:
    """The arm in a scene, held by the impedance controller, with a gripper."""

    def __init__(self, objects: str = ""):
        spec = mujoco.MjSpec.from_string(SCENE.format(objects=objects))
        attach_arm(spec)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.arm = Arm(self.model, self.data)
        self.gripper = Gripper(self.arm)
        self.data.qpos[self.arm.finger_qpos_adr] = LWR.gripper.max_width / 2
        self.gripper.open()
        self.arm.set_q(LWR.home_q)
        self.switch = ModeSwitch(ArmModel.for_arm(self.arm))
        self.switch.switch(ControlMode.EXECUTE, 0.0, self.arm.q, self.arm.dq)
        self.peak_tau = np.zeros(7)
        self.on_step: Callable[[], None] | None = None
        """Called after every physics step, with the poses in ``data`` refreshed."""

    def step(self) -> None:
        tau = self.switch.torque(self.data.time, self.arm.q, self.arm.dq)
        self.peak_tau = np.maximum(self.peak_tau, np.abs(tau))
        self.arm.apply(tau)
        mujoco.mj_step(self.model, self.data)
        if self.on_step is not None:
            mujoco.mj_kinematics(self.model, self.data)
            self.on_step()

    def wait(self, seconds: float) -> None:
        for _ in range(round(seconds / self.model.opt.timestep)):
            self.step()

    def move(self, goal: np.ndarray, seconds: float) -> None:
        """Minimum-jerk straight line of the TCP to ``goal`` (base frame), orientation kept."""
        start = self.switch.reference.pose
        t0 = self.data.time
        for _ in range(round(seconds / self.model.opt.timestep)):
            s = min((self.data.time - t0) / seconds, 1.0)
            shape = 10 * s**3 - 15 * s**4 + 6 * s**5
            rate = (30 * s**2 - 60 * s**3 + 30 * s**4) / seconds
            curve = (60 * s - 180 * s**2 + 120 * s**3) / seconds**2
            delta = goal - start.translation
            pose = pin.SE3(start.rotation, start.translation + shape * delta)
            self.switch.track(CartesianReference.at(pose, np.r_[rate * delta, 0, 0, 0], np.r_[curve * delta, 0, 0, 0]))
            self.step()

    def shake(self, amplitude: np.ndarray, hz: float, seconds: float) -> None:
        """Sinusoidal TCP oscillation of ``amplitude`` (m, shape (3,)) about the current set-point."""
        centre = self.switch.reference.pose
        t0, w = self.data.time, 2 * np.pi * hz
        for _ in range(round(seconds / self.model.opt.timestep)):
            t = self.data.time - t0
            envelope = min(t / 0.3, 1.0, (seconds - t) / 0.3)  # soft start and stop
            p = centre.translation + envelope * amplitude * np.sin(w * t)
            v = envelope * amplitude * w * np.cos(w * t)
            a = -envelope * amplitude * w * w * np.sin(w * t)
            self.switch.track(CartesianReference.at(pin.SE3(centre.rotation, p), np.r_[v, 0, 0, 0], np.r_[a, 0, 0, 0]))
            self.step()


def test_close_on_nothing_shuts_and_holds_nothing():
    rig = Rig()
    rig.gripper.close()
    assert rig.gripper.state is GripperState.MOVING
    rig.wait(0.6)
    assert rig.gripper.state is GripperState.CLOSED
    assert rig.gripper.width < 1e-3
    assert not rig.gripper.holding
    assert rig.gripper.held_body() is None


def test_open_reaches_full_stroke_at_wsg50_speed():
    rig = Rig()
    rig.gripper.close()
    rig.wait(0.6)
    rig.gripper.open()
    peak_rate = 0.0
    for _ in range(300):
        rig.step()
        peak_rate = max(peak_rate, abs(rig.gripper.width_rate) / 2)
    assert rig.gripper.state is GripperState.OPEN
    assert rig.gripper.width == pytest.approx(LWR.gripper.max_width, abs=1e-3)
    assert 0.3 < peak_rate < 0.45  # per finger; the WSG50 moves its fingers at up to 420 mm/s


@pytest.mark.parametrize("force", [20.0, 40.0, 80.0])
def test_squeeze_is_force_limited(force):
    rig = Rig()
    x, y, z = rig.arm.tcp_pose().translation
    # A 4 cm wide block fixed in space between the fingers.
    block = f'<body pos="{x} {y} {z}"><geom type="box" size="0.02 0.02 0.02"/></body>'
    rig = Rig(block)
    rig.gripper.close(force)
    rig.wait(0.6)
    assert rig.gripper.state is GripperState.CLOSED
    assert rig.gripper.holding
    assert rig.gripper.width == pytest.approx(0.04, abs=5e-4)
    assert rig.gripper.force == pytest.approx(-force, rel=1e-6)


def test_force_and_width_are_checked():
    rig = Rig()
    with pytest.raises(RobotError, match="force"):
        rig.gripper.close(120.0)
    with pytest.raises(RobotError, match="width"):
        rig.gripper.open(0.2)


def test_grasp_lift_and_shake_a_bottle_without_slip():
    rig = Rig(BOTTLE)
    bottle = rig.model.body("bottle").id
    base = rig.arm.base_pose()
    grasp = np.array([0.55, 0.2, 0.40])  # 5 cm above the bottle's centre, pads on its upper half
    rig.move(grasp + [0, 0, 0.15], 1.5)
    rig.move(grasp, 1.0)
    rig.gripper.close(40.0)
    rig.wait(0.5)
    assert rig.gripper.holding

    mujoco.mj_kinematics(rig.model, rig.data)
    held = rig.arm.tcp_pose().actInv(rig.data.xpos[bottle])
    slips = []
    rig.on_step = lambda: slips.append(np.linalg.norm(rig.arm.tcp_pose().actInv(rig.data.xpos[bottle]) - held))
    rig.move(grasp + [0, 0, 0.15], 1.0)
    rig.shake(np.array([0.0, 0.05, 0.03]), hz=1.5, seconds=2.0)
    lifted = base.actInv(np.array(rig.data.xpos[bottle]))
    assert rig.gripper.holding
    assert lifted[2] > 0.45
    assert max(slips) < 5e-3
    assert np.all(rig.peak_tau < LWR.torque_limits)
