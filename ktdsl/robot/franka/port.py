"""The Robot Manager of a real Franka: the supervisor's :class:`RobotPort` over :class:`FrankaArm`.

The loop that owns it calls :meth:`FrankaPort.step` every control period (wall clock); each step reads
the robot state once, samples the pose source when perception is due, advances the playing primitive
by the robot clock and streams its set-point to the arm's Cartesian impedance controller. Object poses
come from a pose source; one the gripper holds travels with the hand.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
import pinocchio as pin

from ktdsl.errors import RobotError
from ktdsl.grammar.model import Primitive
from ktdsl.grammar.params import Params
from ktdsl.robot.franka.arm import FrankaArm, GripperResult
from ktdsl.robot.franka.braking import Braking
from ktdsl.robot.franka.poses import PoseSnapshot, PoseSource
from ktdsl.robot.geometry.frames import reach_pose
from ktdsl.robot.geometry.rotations import pose_to_se3, se3_to_pose
from ktdsl.robot.learning.primitive_player import PrimitivePlayer, frame_pose_source, motion_done
from ktdsl.robot.learning.proximity import ProximitySpheres
from ktdsl.runtime.interface import ControlMode, Event, GripperEvent, Speech


class FrankaPort:
    """A :class:`~ktdsl.runtime.interface.RobotPort` on a connected Franka.

    reach_frames : objects whose goals live in their reach frame from the base, as in the simulation.
    speed : τ of near-object DMPs (as ``kt run --speed``).
    on_announce : called with ``(robot time, text)`` as the robot speaks.
    """

    def __init__(
        self,
        arm: FrankaArm,
        poses: PoseSource,
        params: Params,
        *,
        spheres: ProximitySpheres,
        reach_frames: frozenset[str] = frozenset(),
        speed: float = 1.0,
        on_announce: Callable[[float, str], None] | None = None,
    ):
        self.arm = arm
        self.params = params
        self.spheres = spheres
        self.reach_frames = reach_frames
        self.speed = speed
        self.on_announce = on_announce
        self.announcements: list[tuple[float, str]] = []
        self._source = poses
        self._period = 1.0 / params.perception_rate
        self._events: list[Event] = []
        self._player: PrimitivePlayer | None = None
        self._braking: Braking | None = None
        self._motion: str | None = None
        self._pending_gripper: tuple[str | None, str, str | None, str | None] | None = None
        self._gripper_done: str | None = None
        self._held: str | None = None
        self._released: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        """Where the hand let go of each object, with the source's pose of it then: until the source reports
        it elsewhere (a fixed file never does), the object is where it was let go."""
        self._held_offset: pin.SE3 | None = None
        """The held object's pose in the TCP frame, fixed when the fingers closed on it."""
        self._seen_at = -np.inf
        self.reached: list[tuple[float, str, float, float]] = []
        """``(time, segment, TCP to goal m, TCP to set-point m)`` of each motion segment when it was done."""
        self._start, self._tcp, self._twist = arm.state()
        self._now = 0.0
        self._snapshot = self._look()
        self._base_position = arm.base.translation.copy()

    # The control loop ---------------------------------------------------------------------------------

    def step(self) -> None:
        """Read the arm, perceive when due, advance the playing primitive and stream its set-point."""
        before = self._now
        robot_time, self._tcp, self._twist = self.arm.state()
        self._now = robot_time - self._start
        if self._now - self._seen_at >= self._period:
            self._snapshot = self._look()
        dt = self._now - before
        if dt > 0 and self._player is not None:
            reference = self._player.step(dt)
            self.arm.track(reference.pose, reference.twist)
        elif dt > 0 and self._braking is not None:
            self.arm.track(*self._braking.step(dt))
        finished = self.arm.gripper_result()
        if finished is not None:
            self._settle_gripper(finished)

    def hear(self, speech: Speech) -> None:
        """What the person said: the robot obeys gripper commands itself, the supervisor gets the rest."""
        if speech.words in (("open",), ("close",)):
            self._command_gripper(speech.words[0], name=None)
        elif speech.words == ("stop",):
            # Brake at once, not at the supervisor's next tick: its hold then keeps this braking going.
            self._brake()
        self._events.append(speech)

    # RobotPort ----------------------------------------------------------------------------------------

    def now(self) -> float:
        """Robot clock s since the port was made."""
        return self._now

    def distances(self) -> Mapping[str, float]:
        tcp = self._tcp[:3]
        return {name: float(np.linalg.norm(pose[:3] - tcp)) for name, pose in self.object_poses().items()}

    def poll(self) -> Sequence[Event]:
        events, self._events = self._events, []
        return events

    def set_mode(self, mode: ControlMode) -> None:
        if mode is ControlMode.TEACH:
            # Demonstrations on a real arm are recorded and taught whole (`kt teach --connect`), not mid-run.
            self.announce("I cannot be taught during a run on this arm: holding; teach with kt teach --connect")
        self._brake()

    def _brake(self) -> None:
        """Brake from where the arm is, at the speed its set-point moves (a stop mid-motion), to rest; hold there."""
        if self._player is not None:
            self._braking = Braking(self._tcp, self._player.reference.twist)
        elif self._braking is None:
            self._braking = Braking(self._tcp, np.zeros(6))
        self._player, self._motion = None, None

    def dispatch(self, name: str, primitive: Primitive) -> None:
        if primitive.motion == "gripper":
            if primitive.command is None:
                raise RobotError(f"gripper primitive {name} has no command; valid commands: open, close")
            self._command_gripper(primitive.command, name=name)
            return
        frame = primitive.frame
        objects = self.object_poses()
        if frame != "world" and frame not in objects:
            raise RobotError(f"primitive {name} is in the frame of {frame!r}; the pose source knows "
                             f"{', '.join(sorted(objects)) or 'no objects'}")
        frame_pose = frame_pose_source(primitive, self._goal_frame_pose)
        self._player = PrimitivePlayer(primitive, frame_pose, self._tcp, self.params, speed=self.speed)
        self._braking = None
        self._motion = name

    def segment_done(self, name: str) -> bool:
        if name == self._gripper_done:
            return True
        done = motion_done(
            name, self._motion, self._player, lambda: self._tcp[:3], lambda: self._tcp, lambda: self._twist
        )
        if done:
            assert self._player is not None
            tcp = self._tcp[:3]
            self.reached.append((self._now, name, float(np.linalg.norm(self._player.goal()[:3] - tcp)),
                                 float(np.linalg.norm(self._player.reference.pose[:3] - tcp))))
        return done

    def announce(self, text: str) -> None:
        self.announcements.append((self._now, text))
        if self.on_announce is not None:
            self.on_announce(self._now, text)

    # State --------------------------------------------------------------------------------------------

    def tcp_pose(self) -> np.ndarray:
        """The TCP pose (7,) in the world at the last step."""
        return self._tcp.copy()

    def tcp_speed(self) -> float:
        """The TCP's linear speed at the last step, m/s."""
        return float(np.linalg.norm(self._twist[:3]))

    @property
    def held(self) -> str | None:
        return self._held

    def object_poses(self) -> dict[str, np.ndarray]:
        """The objects' world poses now: the source's, the held object's carried by the hand."""
        poses = dict(self._snapshot.objects)
        for name, (let_go, reported) in self._released.items():
            if np.array_equal(poses.get(name), reported):
                poses[name] = let_go
        if self._held is not None and self._held_offset is not None:
            poses[self._held] = se3_to_pose(pose_to_se3(self._tcp) * self._held_offset)
        return poses

    # Internals ----------------------------------------------------------------------------------------

    def _look(self) -> PoseSnapshot:
        self._seen_at = self._now
        return self._source()

    def _goal_frame_pose(self, name: str) -> np.ndarray:
        pose = self.object_poses()[name]
        return reach_pose(pose, self._base_position) if name in self.reach_frames else pose

    def _near(self) -> str | None:
        return self.spheres.holding(self._tcp[:3], self.object_poses(), exclude=self._held)[1]

    def _command_gripper(self, command: str, name: str | None) -> None:
        self._pending_gripper = (name, command, self._near(), self._held)
        self._gripper_done = None
        self.arm.command_gripper(command)

    def _settle_gripper(self, result: GripperResult) -> None:
        """Report a finished gripper command: what the fingers now hold is what the world rules act on."""
        if self._pending_gripper is None:
            return
        name, command, near, holding = self._pending_gripper
        self._pending_gripper = None
        self._gripper_done = name
        if command == "close":
            # Objects a pose source calls not physical (franky-sim has none) are held by closing near them.
            grasped = near is not None and (result.succeeded or not self._snapshot.physical)
            if near is not None and not grasped:
                self.announce(f"the fingers closed on nothing near {near} ({result.width * 1000:.0f} mm apart)")
            self._held, self._held_offset = None, None
            if grasped:
                where = self.object_poses()[near]
                self._released.pop(near, None)
                self._held, self._held_offset = near, pose_to_se3(self._tcp).actInv(pose_to_se3(where))
        elif self._held is not None:
            self._released[self._held] = (self.object_poses()[self._held], self._snapshot.objects[self._held])
            self._held, self._held_offset = None, None
        self._events.append(GripperEvent(command, near=near, holding=holding))

