"""One Franka arm and hand over franky-control: Cartesian impedance, guiding, the gripper, the TCP in the world.

All control is one long-lived Cartesian impedance tracking motion (a torque loop on franky's real-time
thread, on top of the arm's own gravity compensation): executing and holding stream set-points into it,
guiding sets its stiffness to zero, so switching modes never stops the arm's controller.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ktdsl.errors import RobotError
from ktdsl.robot.franka.address import FrankaAddress, check_reachable
from ktdsl.robot.geometry.rotations import pose_to_se3, se3_to_pose

try:
    import franky
except ImportError:  # the `franka` extra is optional; the message says how to get it
    franky = None

TRANSLATIONAL_STIFFNESS = 2000.0
"""N/m, the paper's gain (the simulated arm's too); within what a Panda or FR3 holds at FCI rates."""
ROTATIONAL_STIFFNESS = 200.0
"""N·m/rad, the paper's gain."""
GUIDING_DAMPING = (15.0, 15.0, 15.0, 1.5, 1.5, 1.5)
"""N·s/m and N·m·s/rad while guided: the hand feels a light drag, and a let-go arm drifts to rest."""
BRAKING_DAMPING = (250.0, 250.0, 250.0, 28.0, 28.0, 28.0)
"""N·s/m and N·m·s/rad: critical at the paper's stiffness for the ~8 kg an FR3's TCP weighs at most when
stretched out (2·√(2000·8)); franky's default, 2·√K, is critical only for 1 kg and lets a stopped arm overshoot
and ring. It acts on the error to the set-point's twist, so it slows no motion that follows its set-point.
"""
GAINS_TIME_CONSTANT = 0.01
"""s over which franky's real-time loop blends a change of gains (its default, 0.1 s, would delay a stop)."""
POSTURE_STIFFNESS = 1.0
"""N·m/rad pulling the elbow towards its posture at connection, in the null space of the TCP task."""
GRIPPER_SPEED = 0.05
"""m/s, the Franka hand's top speed."""
GRASP_FORCE = 40.0
"""N, the simulated WSG50's default grasp force."""
OPEN_WIDTH = 0.08
"""m, the Franka hand fully open."""
EMPTY_WIDTH = 0.002
"""m: fingers closer than this after a grasp closed on nothing."""

EE_T_TCP = pin.SE3(pin.utils.rpyToMatrix(0.0, 0.0, -np.pi / 2), np.zeros(3))
"""The task's TCP in the Franka end-effector frame (franky's ``O_T_EE``, between the fingertips).

Both frames point z out of the hand. Taught poses come from the simulated WSG50, whose fingers close along
its TCP x axis; the Franka hand's close along its EE y axis, so the TCP is the EE turned about z by 90°
and a taught grasp closes across the object the same way. Of the two turns (±90°, the same finger axis)
-90° is the one whose taught side grasps an FR3 reaches with its elbow up and its wrist unwound; with +90°
the bottle grasps of tasks/pour.kt need the shoulder turned back over the base (found by IK on the FR3).
"""


class ConnectionLost(RobotError):
    """The arm stopped answering (or faulted) while ktdsl was controlling it."""


def require_franky() -> None:
    if franky is None:
        raise RobotError("driving a Franka needs franky-control: pip install 'ktdsl[franka]'")


@dataclass(frozen=True)
class GripperResult:
    command: str
    width: float
    """m between the fingers when the command finished."""
    succeeded: bool
    """franky's answer: the fingers reached the width (open) or closed on something within the tolerances."""


class FrankaArm:
    """A connected arm: ``base`` is its link-0 pose in the task's world frame (a pin.SE3)."""

    def __init__(self, address: FrankaAddress, base: pin.SE3):
        require_franky()
        check_reachable(address)
        self.address = address
        self.base = base
        try:
            # RealtimeConfig.Ignore: a lab PC without a PREEMPT_RT kernel still runs (libfranka warns of jitter).
            self.robot = franky.Robot(address.host, realtime_config=franky.RealtimeConfig.Ignore)
            self.robot.recover_from_errors()
            self.gripper = franky.Gripper(address.host)
            self._model = self.robot.model
        except franky.Exception as error:
            raise RobotError(f"cannot connect to the Franka at {address}: {error}") from None
        self._tracker: franky.CartesianImpedanceTracker | None = None
        self._gripper_future = None
        self._gripper_command: str | None = None
        self._lost: str | None = None

    # State ------------------------------------------------------------------------------------------

    def state(self) -> tuple[float, np.ndarray, np.ndarray]:
        """The robot clock (s), the TCP pose (7,) and twist (6,) in the world, from one robot state."""
        self.check()
        try:
            state = self.robot.state
        except (RuntimeError, franky.Exception) as error:
            raise self._lose(str(error)) from None
        ee = pin.SE3(np.asarray(state.O_T_EE.matrix))
        tcp = self.base * ee * EE_T_TCP
        # Measured, not commanded (O_dP_EE_c is a motion generator's, and torque control has none). The TCP
        # is the EE point turned about its z axis, so the EE twist is the TCP's.
        twist = self._model.zero_jacobian(franky.Frame.EndEffector, state) @ np.asarray(state.dq)
        rotation = self.base.rotation
        return (state.time.to_msec() / 1000.0, se3_to_pose(tcp),
                np.concatenate([rotation @ twist[:3], rotation @ twist[3:]]))

    def check(self) -> None:
        """Raise :class:`ConnectionLost` if the controller has stopped (a network timeout, a reflex)."""
        if self._lost is not None:
            raise ConnectionLost(self._lost)
        if self._tracker is not None and not self.robot.is_in_control:
            try:
                self.robot.join_motion()
                reason = "the arm's controller stopped"
            except (RuntimeError, franky.Exception) as error:
                reason = str(error)
            raise self._lose(reason)

    def _lose(self, reason: str) -> ConnectionLost:
        self._tracker = None
        self._lost = f"lost the Franka at {self.address}: {reason}"
        return ConnectionLost(self._lost)

    # Control ----------------------------------------------------------------------------------------

    def start(self) -> None:
        """Start the impedance controller, holding the TCP where it is."""
        if self._tracker is not None:
            return
        try:
            self._tracker = franky.CartesianImpedanceTracker(
                self.robot,
                translational_stiffness=TRANSLATIONAL_STIFFNESS,
                rotational_stiffness=ROTATIONAL_STIFFNESS,
                damping=np.array(BRAKING_DAMPING),
                posture_task=franky.PostureTask(self.robot.current_joint_state.position, stiffness=POSTURE_STIFFNESS),
                gains_time_constant=GAINS_TIME_CONSTANT,
            )
        except (RuntimeError, franky.Exception) as error:
            raise self._lose(str(error)) from None

    def track(self, pose: np.ndarray, twist: np.ndarray | None = None) -> None:
        """Stream a TCP set-point (7,) in the world, with its twist (6,) for the damping to act on."""
        self.check()
        assert self._tracker is not None, "start() the controller first"
        ee = self.base.actInv(pose_to_se3(pose) * EE_T_TCP.inverse())
        target = franky.Affine(ee.homogeneous)
        if twist is None:
            self._tracker.set_target(target)
            return
        rotation = self.base.rotation.T
        self._tracker.set_target(target, franky.Twist(rotation @ twist[:3], rotation @ twist[3:]))

    def guide(self) -> None:
        """Zero stiffness, a light drag: the arm floats on its own gravity compensation and follows a hand."""
        assert self._tracker is not None
        self._tracker.set_gains(translational_stiffness=0.0, rotational_stiffness=0.0,
                                damping=np.array(GUIDING_DAMPING), posture_stiffness=0.0)

    def close(self) -> None:
        """Bring the arm to rest and end control (the controller damps out; nothing snaps)."""
        tracker, self._tracker = self._tracker, None
        if tracker is not None and self._lost is None:
            try:
                tracker.stop()
            except (RuntimeError, franky.Exception):
                pass  # the arm is no longer controlled either way; the run's own error (if any) is what matters

    # Gripper ----------------------------------------------------------------------------------------

    def command_gripper(self, command: str) -> None:
        """Start ``open`` or ``close`` (a grasp) without waiting; :meth:`gripper_result` tells when it is done."""
        try:
            if command == "close":
                self._gripper_future = self.gripper.grasp_async(0.0, GRIPPER_SPEED, GRASP_FORCE,
                                                                epsilon_inner=0.005, epsilon_outer=OPEN_WIDTH)
            else:
                self._gripper_future = self.gripper.move_async(OPEN_WIDTH, GRIPPER_SPEED)
        except (RuntimeError, franky.Exception) as error:
            raise self._lose(f"the gripper: {error}") from None
        self._gripper_command = command

    def gripper_result(self) -> GripperResult | None:
        """The finished gripper command (once), or None while the fingers move or nothing was commanded."""
        future = self._gripper_future
        if future is None or not future.wait(0):
            return None
        self._gripper_future = None
        try:
            succeeded = bool(future.get())
            width = float(self.gripper.width)
        except (RuntimeError, franky.Exception) as error:
            raise self._lose(f"the gripper: {error}") from None
        assert self._gripper_command is not None
        return GripperResult(self._gripper_command, width, succeeded and not (
            self._gripper_command == "close" and width < EMPTY_WIDTH))

