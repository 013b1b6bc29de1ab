"""The simulated Robot Manager: the supervisor's :class:`RobotPort` over a MuJoCo world.

It owns the control modes (gravity compensation to teach, Cartesian impedance to execute or hold),
perception, the segmentation of a demonstration and the playback of learned primitives. The robot loop
calls :meth:`SimRobotManager.step` once per physics step; the supervisor reads and commands it through
the port methods.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from ktdsl.errors import RobotError
from ktdsl.grammar.model import Primitive
from ktdsl.grammar.params import Params
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.arm_servo import SETPOINT_PERIOD, ArmServo
from ktdsl.robot.control.cartesian_impedance import CartesianReference
from ktdsl.robot.control.elbow_geometry import elbow_geometry
from ktdsl.robot.control.mode_switch import ModeSwitch
from ktdsl.robot.geometry.frames import reach_pose, yaw_of
from ktdsl.robot.geometry.rotations import matrix_to_quat, quat_to_matrix
from ktdsl.robot.judging.judges import KNOCKED_TILT
from ktdsl.robot.learning.primitive_player import PrimitivePlayer, SetDownFn, frame_pose_source, motion_done
from ktdsl.robot.learning.proximity import ProximitySpheres
from ktdsl.robot.learning.segmentation import Segmenter
from ktdsl.robot.learning.set_down import SET_DOWN_HEIGHT, Obstacle, clear_offset
from ktdsl.robot.learning.wrist_clearance import WristClearance
from ktdsl.robot.manager.levelling import BeforeHold, Levelling, before_hold
from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.gripper import Gripper, GripperState
from ktdsl.robot.sim.perception import ObjectPose, Perception, grasped_object
from ktdsl.robot.sim.placement import table_footprints
from ktdsl.robot.sim.world import World
from ktdsl.runtime.interface import ControlMode, Event, GripperEvent, Percept, Segment, SegmentEnded, Speech

LIFTED_HEIGHT = 0.03
"""m above its resting height at which an object that the robot does not hold counts as lifted away."""
FOLLOW_DISTANCE = 0.02
"""m an object must move from where a near-object motion latched it before the motion's goal follows it."""
FOLLOW_JUMP = 0.005
"""m an object must move between two perception samples (0.15 m/s) for the move to be someone else's.

A near-object motion follows its object only when it was moved quickly, by something else than the
robot: a finger brushing the jar pushes it, and chasing that would push it further; a jar settling
after its release creeps; a person's hand or a knock moves it fast, and then the DMP's goal moves
with the object. Once the robot (arm, fingers, the object it holds) has touched the object during
the motion, the goal stays latched."""
UNSEEN_AFTER = 0.2
"""Sim s without a fresh sample of an object before the robot reports it occluded (6 perception samples)."""
REST_SHIFT = 0.002
"""m a dropped object may move between two perception samples and count as at rest (judged fallen or not)."""


@dataclass(frozen=True)
class Announcement:
    """Something the robot said to the person, at a simulation time."""

    time: float
    text: str


@dataclass(frozen=True)
class _GripperCommand:
    name: str | None
    """The dispatched gripper segment, or None for a spoken command."""
    command: str
    near: str | None
    holding: str | None


class SimRobotManager:
    """A :class:`~ktdsl.runtime.interface.RobotPort` on a simulated LWR-like arm in a kitchen world.

    speed : time-scaling factor τ of near-object DMPs at execution (> 1 runs faster than demonstrated);
        far-object motions run at ``params.exec_speed`` m/s whatever ``speed`` is.
    on_announce : called with each :class:`Announcement` as the robot speaks.
    """

    def __init__(
        self,
        world: World,
        params: Params,
        *,
        perception: Perception | None = None,
        speed: float = 1.0,
        on_announce: Callable[[Announcement], None] | None = None,
    ):
        if not world.has_arm:
            raise RobotError(f"{world.scene_path}: the world has no arm; build it with arm=True")
        self.world = world
        self.params = params
        self.dt = float(world.model.opt.timestep)
        self.arm = Arm(world.model, world.data, world.robot)
        self.arm_model = ArmModel.for_arm(self.arm)
        self.control = ModeSwitch(
            self.arm_model, servo=ArmServo(world.model, world.data, self.arm, self.arm_model.base_pose)
        )
        self._setpoint_steps = max(1, round(SETPOINT_PERIOD / self.dt))
        self._next_setpoint = -float("inf")
        """Sim s from which the next physics step sends a set-point first; a new motion sends one at once."""
        self.gripper = Gripper(self.arm)
        self.perception = perception if perception is not None else Perception(world, rate=params.perception_rate)
        self.speed = speed
        self.spheres = ProximitySpheres(params.proximity_radius, world.proximity_radii())
        self.reach_frames = world.reach_frame_objects()
        self.on_announce = on_announce
        self.announcements: list[Announcement] = []
        self.segments: list[Segment] = []
        """Every segment cut from demonstrations, in order (for reports)."""
        self.segmentation_notes: list[str] = []
        """What the segmenter merged or noticed, over every teaching round (see :attr:`Segmenter.notes`)."""
        self._events: list[Event] = []
        self._segmenter: Segmenter | None = None
        self._player: PrimitivePlayer | None = None
        self._levelling: Levelling | None = None
        """The turn upright of a tilted held object that comes before a hold (see levelling.py)."""
        self._finishing_pour = False
        """A hold waits for the playing motion to tilt the held vessel back (see levelling.py)."""
        self._motion: str | None = None
        self._pending_gripper: _GripperCommand | None = None
        self._gripper_done: str | None = None
        self._held: str | None = None
        self._carried: str | None = None
        """The object last seen between the closed fingers, until the gripper opens: a slip drops it."""
        self._unseen: set[str] = set()
        self._lost: dict[str, np.ndarray] = {}
        """Objects dropped from the gripper and not grasped again, each with where perception last saw it."""
        self._fallen: set[str] = set()
        """Lost objects lying fallen over: the grasp taught on them upright cannot take them again."""
        self._resume_posture: np.ndarray | None = None
        """The null-space posture the execution had when the arm last went from executing to holding."""
        self._arm_body_mask = np.zeros(world.model.nbody, dtype=bool)
        """Per body id: one of the arm's bodies, gripper and fingers included (what the robot touches things with)."""
        self._arm_body_mask[list(_subtree(world.model, self.arm.base_body_id))] = True
        # Where each object rests when the session starts: one lifted well above it by someone else (the
        # person's hand) is no longer available to the robot (paper Sect. 5.3).
        self._rest_height = {name: float(pose.pos[2]) for name, pose in self.perception.poses.items()}
        self._away: set[str] = set()
        self._resting_pose = {name: np.concatenate([p.pos, p.quat]) for name, p in self.perception.poses.items()}
        """Where each object was last seen at rest: motions framed on one carried off by the person aim there.
        From the first look on, so an object that seems lifted at the first sample of the run (a burst of
        perception noise) still has a place to aim at."""
        base = self.arm_model.base_pose
        self._base_rotation = base.rotation.copy()
        self._base_homogeneous = base.homogeneous
        self._goal_frame_poses: dict[str, tuple[ObjectPose, np.ndarray]] = {}
        self._footprints = table_footprints(world.model, world.objects)
        """What each object covers of the table, for setting a held one down clear of the others."""
        elbow = elbow_geometry(self.arm_model)
        self._wrist_clearance = None if elbow is None else WristClearance(
            base.act(elbow.shoulder), elbow.wrist_in_tcp, elbow.least_wrist_distance())
        """Where far-object motions keep the wrist centre, so the elbow can follow them (None: an arm whose elbow
        angle the TCP pose does not fix, such as the Franka's)."""

    # The control loop ---------------------------------------------------------------------------------

    def step(self) -> None:
        """One physics step: perception (and segmentation) when due, a set-point to the arm's servo every
        :data:`~ktdsl.robot.control.arm_servo.SETPOINT_PERIOD`, the gripper, the servo's step under the control law."""
        data = self.world.data
        if self.perception.update(self._held):
            self._held = self._grasped()
            self._notice_dropped()
            self._notice_fallen()
            self._notice_unseen()
            self._notice_lifted()
            if self._segmenter is not None:
                self._observe_demonstration()
        now = data.time
        if now >= self._next_setpoint:
            self._send_setpoint(now)
        if self._pending_gripper is not None:
            self._settle_gripper()
        self.control.step(now)

    def _send_setpoint(self, now: float) -> None:
        """The next set-point to the arm's servo (see arm_servo.py): the motion's reference one set-point period on,
        its law integrated at the physics step; the servo carries it on until the next."""
        steps = self._setpoint_steps
        self._next_setpoint = now + (steps - 0.5) * self.dt
        exact_at = now + (steps - 1) * self.dt
        if self._player is not None and self.control.mode is ControlMode.EXECUTE:
            self.control.track(self._to_base(self._player.step(self.dt, steps)), at=exact_at)
            if self._finishing_pour:
                self._hold_once_poured()
        elif self._levelling is not None:
            self.control.track(self._to_base(self._levelling.step(self.dt * steps)), at=exact_at)
            if self._levelling.done:
                self._levelling = None
                self._switch_control(ControlMode.HOLD)

    def hear(self, speech: Speech) -> None:
        """What the person said: the robot obeys gripper commands itself, the supervisor gets the rest."""
        if speech.words in (("open",), ("close",)):
            self._command_gripper(speech.words[0], name=None)
        elif speech.words == ("done",) and self._segmenter is not None:
            # The last motion segment closes before the supervisor leaves teaching on this same word.
            self._close_segmentation()
        self._events.append(speech)

    # RobotPort ----------------------------------------------------------------------------------------

    def now(self) -> float:
        return float(self.world.data.time)

    def distances(self) -> Mapping[str, float]:
        """Distances to the objects available to the robot; one the person has lifted away is left out."""
        distances = self.perception.distances(self.arm.tcp_position())
        return {name: d for name, d in distances.items() if name not in self._away}

    def poll(self) -> Sequence[Event]:
        events, self._events = self._events, []
        return events

    def set_mode(self, mode: ControlMode) -> None:
        self._levelling, self._finishing_pour = None, False
        if mode is ControlMode.HOLD and self._put_off_hold():
            return
        if mode is ControlMode.TEACH:
            self._player, self._motion = None, None
            self._segmenter = Segmenter(self.params, spheres=self.spheres)
        elif self._segmenter is not None:
            self._close_segmentation()
        if mode is ControlMode.HOLD:
            self._player, self._motion = None, None
        self._switch_control(mode)

    def dispatch(self, name: str, primitive: Primitive) -> None:
        self._levelling, self._finishing_pour = None, False
        if primitive.motion == "gripper":
            if primitive.command is None:
                raise RobotError(f"gripper primitive {name} has no command; valid commands: open, close")
            self._command_gripper(primitive.command, name=name)
            return
        if self.control.mode is not ControlMode.EXECUTE:
            self._switch_control(ControlMode.EXECUTE)
        frame = primitive.frame
        if frame != "world" and frame not in self.world.objects:
            raise RobotError(f"primitive {name} is in the frame of {frame!r}; objects: {', '.join(self.world.objects)}")
        if primitive.motion == "dmp" and frame != "world":
            frame_pose = self._near_object_frame(frame)
        else:
            frame_pose = frame_pose_source(primitive, self._perceived_pose)
        self._player = PrimitivePlayer(primitive, frame_pose, self.tcp_pose(), self.params, speed=self.speed,
                                       set_down=self._set_down_shift(), wrist_clearance=self._wrist_clearance)
        self._next_setpoint = -float("inf")
        self._motion = name

    def segment_done(self, name: str) -> bool:
        if name == self._gripper_done:
            return True
        return motion_done(name, self._motion, self._player, self.arm.tcp_position, self.tcp_pose, self.tcp_twist)

    def announce(self, text: str) -> None:
        said = Announcement(self.now(), text)
        self.announcements.append(said)
        if self.on_announce is not None:
            self.on_announce(said)

    # State --------------------------------------------------------------------------------------------

    def tcp_pose(self) -> np.ndarray:
        """The TCP pose in the world, (7,) ``[x, y, z, qw, qx, qy, qz]``, from the joint sensors."""
        # The site's own arrays, not a pin.SE3 made of them: the same quaternion, without the object.
        site, data = self.arm.tcp_site_id, self.world.data
        return np.concatenate([data.site_xpos[site], matrix_to_quat(data.site_xmat[site].reshape(3, 3))])

    def tcp_twist(self) -> np.ndarray:
        """The TCP twist in the world, (6,) linear then angular."""
        twist = self.arm_model.jacobian(self.arm.q) @ self.arm.dq
        rotation = self._base_rotation
        return np.concatenate([rotation @ twist[:3], rotation @ twist[3:]])

    def motion(self) -> tuple[str, float] | None:
        """The segment being played and how far it is (0 to 1), or None when no motion plays."""
        if self._player is None or self._motion is None:
            return None
        return self._motion, self._player.progress

    def recording(self) -> tuple[str, float] | None:
        """While teaching: the kind of segment being recorded (``foa`` or ``noa``) and when it began, sim s."""
        if self._segmenter is None or self._segmenter.open_since is None:
            return None
        return ("noa" if self._segmenter.region is not None else "foa"), self._segmenter.open_since

    def hand_in_sphere(self) -> str | None:
        """The object whose proximity sphere holds the TCP (the closest, the held one left out), if any."""
        return self._near()

    def motion_goal(self) -> tuple[str, np.ndarray] | None:
        """The playing motion segment's name and its goal pose (7,) in the world now, if one is playing."""
        if self._player is None or self._motion is None:
            return None
        return self._motion, self._player.goal()

    @property
    def held(self) -> str | None:
        """The object between the fingers, judged from contacts at the last perception sample."""
        return self._held

    # Internals ----------------------------------------------------------------------------------------

    def _grasped(self) -> str | None:
        if self.gripper.command != "close":
            return None
        return grasped_object(self.world, *self.arm.finger_bodies)

    def _notice_lifted(self) -> None:
        """Mark objects lifted off their resting place by someone else, and report it as a percept."""
        for name, pose in self.perception.poses.items():
            height = float(pose.pos[2])
            if name == self._held:
                # What the robot carries rests wherever it is released, from the next sample on.
                self._rest_height.pop(name, None)
                continue
            rest = self._rest_height.setdefault(name, height)
            lifted = height > rest + LIFTED_HEIGHT
            self._report_change(self._away, name, lifted, "lifted", "returned")
            if not lifted:
                self._resting_pose[name] = np.concatenate([pose.pos, pose.quat])

    def _latched_pose(self, frame: str) -> Callable[[], np.ndarray]:
        """Where ``frame`` was when the motion began, until something else than the robot moves it (see FOLLOW_JUMP)."""
        latched = [self._perceived_pose(frame)]
        previous = [latched[0]]
        touched = [False]

        def pose() -> np.ndarray:
            seen = self._perceived_pose(frame)
            if seen is previous[0] or touched[0]:
                return latched[0]
            jump = float(np.linalg.norm(seen[:3] - previous[0][:3]))
            previous[0] = seen
            touched[0] = self._touched_by_robot(frame)
            if not touched[0] and jump > FOLLOW_JUMP \
                    and float(np.linalg.norm(seen[:3] - latched[0][:3])) > FOLLOW_DISTANCE:
                latched[0] = seen
            return latched[0]

        return pose

    def _touched_by_robot(self, name: str) -> bool:
        """Whether the arm, its gripper or the object it holds touches ``name`` now (from MuJoCo's contacts)."""
        model, data = self.world.model, self.world.data
        body = self.world.body_id(name)
        b1 = model.geom_bodyid[data.contact.geom1]
        b2 = model.geom_bodyid[data.contact.geom2]
        other = np.concatenate([b2[b1 == body], b1[b2 == body]])
        if self._arm_body_mask[other].any():
            return True
        return self._held is not None and bool((other == self.world.body_id(self._held)).any())

    def _notice_dropped(self) -> None:
        """Report a grasp lost with the gripper still closed (a slip) as a percept, and open the hand to re-grasp."""
        if self._held is not None:
            self._carried = self._held
            return
        gripper = self.gripper
        if self._carried is None or gripper.command != "close" or gripper.state is not GripperState.CLOSED \
                or gripper.holding:
            return
        dropped, self._carried = self._carried, None
        self._events.append(Percept("dropped", dropped))
        self._lost[dropped] = np.full(3, np.inf)  # judged from the next sample on: now it is still falling
        gripper.open()

    def _notice_fallen(self) -> None:
        """Report a dropped object once it lies fallen over at rest, and when it stands again (a person set it up)."""
        for name, last in list(self._lost.items()):
            if name == self._held:
                del self._lost[name]
                self._fallen.discard(name)
                continue
            pose = self.perception.pose(name)
            self._lost[name] = pose.pos.copy()
            if float(np.linalg.norm(pose.pos - last)) > REST_SHIFT:
                continue  # still falling, rolling or carried: judged where it comes to rest
            self._report_change(self._fallen, name, _up_axis_tilt(pose.quat) > KNOCKED_TILT, "fallen", "upright")

    def _report_change(self, members: set[str], name: str, holds: bool, began: str, ended: str) -> None:
        """Keep ``name`` in ``members`` while ``holds``; a change is reported as the percept ``began`` or ``ended``."""
        if holds and name not in members:
            members.add(name)
            self._events.append(Percept(began, name))
        elif not holds and name in members:
            members.discard(name)
            self._events.append(Percept(ended, name))

    def _notice_unseen(self) -> None:
        """Report an object perception has had no fresh sample of for ``UNSEEN_AFTER`` s, and its return."""
        now = self.now()
        for name, pose in self.perception.poses.items():
            unseen = pose.stale and now - pose.stamp >= UNSEEN_AFTER
            if unseen and name not in self._unseen:
                self._unseen.add(name)
                self._events.append(Percept("occluded", name))
            elif not pose.stale and name in self._unseen:
                self._unseen.discard(name)
                self._events.append(Percept("visible", name))

    def _perceived_pose(self, name: str) -> np.ndarray:
        """The pose whose goal frame holds ``name``'s goals: its own, or its reach frame if it is round.

        A playing primitive asks at every physics step, perception changes its answer at its own rate.
        """
        if name in self._away:
            # Chasing an object in the person's hand would be unsafe; where it stood is what the motion knew.
            return self._resting_frame_pose(name)
        pose = self.perception.pose(name)
        cached = self._goal_frame_poses.get(name)
        if cached is not None and cached[0] is pose:
            return cached[1]
        raw = np.concatenate([pose.pos, pose.quat])
        if name in self.reach_frames:
            raw = reach_pose(raw, self.arm_model.base_pose.translation)
        self._goal_frame_poses[name] = (pose, raw)
        return raw

    def _near_object_frame(self, frame: str) -> Callable[[], np.ndarray]:
        """Where a near-object motion framed on ``frame`` aims: for the object in the hand (setting it back
        down), where it was picked up; for any other, where it was when the motion began, until someone
        else moves it (:meth:`_latched_pose`)."""
        if frame == self._held:
            pickup = self._resting_frame_pose(frame)
            return lambda: pickup
        return self._latched_pose(frame)

    def _set_down_shift(self) -> SetDownFn | None:
        """While the hand holds an object: how a motion's goal moves so that the object is set down clear of the others.

        Only a round standing object (a bottle, a jar) is moved clear: it is set down upright wherever its
        circle fits. It is assumed to stay in the hand as it is held now; a goal that brings it within
        ``SET_DOWN_HEIGHT`` of the height it rested at is a set-down. Objects standing on or in the held one
        (a cap on the bottle) and those lifted away by the person are not in the way.
        """
        held = self._held
        radius = None if held is None else self._footprints[held].round_radius
        if held is None or radius is None:
            return None
        tcp = self.tcp_pose()
        carried = self.perception.pose(held).pos
        in_hand = quat_to_matrix(tcp[3:]).T @ (carried - tcp[:3])
        rest_height = float(self._resting_pose[held][2])

        def shift(goal: np.ndarray) -> np.ndarray:
            spot = goal[:3] + quat_to_matrix(goal[3:]) @ in_hand
            if abs(float(spot[2]) - rest_height) > SET_DOWN_HEIGHT:
                return np.zeros(3)
            others = [Obstacle(self._footprints[name].shapes, pose.pos[:2].copy(), yaw_of(pose.quat))
                      for name, pose in self.perception.poses.items()
                      if name != held and name not in self._away and not _riding(pose.pos, carried, radius)]
            return np.append(clear_offset(spot[:2], radius, others), 0.0)

        return shift

    def _resting_frame_pose(self, name: str) -> np.ndarray:
        """The goal-frame pose of ``name`` where it was last seen at rest (for the held one: its pickup place)."""
        raw = self._resting_pose[name]
        return reach_pose(raw, self.arm_model.base_pose.translation) if name in self.reach_frames else raw

    def _held_quat(self) -> np.ndarray | None:
        return None if self._held is None else self.perception.pose(self._held).quat

    def _put_off_hold(self) -> bool:
        """Deal first with a tilted held vessel (a stop mid-pour, levelling.py); whether the hold waits."""
        if self.control.mode is not ControlMode.EXECUTE:
            return False
        plan = before_hold(self._held_quat(), playing=self._player is not None)
        if plan is BeforeHold.FINISH:
            self._finishing_pour = True
            self.announce(f"finishing the pour of {self._held} before holding, so nothing spills")
        elif plan is BeforeHold.LEVEL:
            self._start_levelling()
        return plan is not BeforeHold.NOTHING

    def _start_levelling(self) -> None:
        quat = self._held_quat()
        assert quat is not None
        self._player, self._motion = None, None
        self._levelling = Levelling(self.tcp_pose(), quat)
        self._next_setpoint = -float("inf")
        self.announce(f"levelling {self._held} before holding, so nothing spills")

    def _hold_once_poured(self) -> None:
        """While finishing a pour: hold once the vessel is back upright, level it if its motion ends leaning."""
        assert self._player is not None
        plan = before_hold(self._held_quat(), playing=True)
        ended = self._player.past_duration and self._player.done_reading(
            self.arm.tcp_position, self.tcp_pose, self.tcp_twist
        )
        if plan is BeforeHold.NOTHING:
            self._finishing_pour = False
            self._player, self._motion = None, None
            self._switch_control(ControlMode.HOLD)
        elif ended:
            self._finishing_pour = False
            self._start_levelling()

    def _observe_demonstration(self) -> None:
        assert self._segmenter is not None
        poses = {name: self._perceived_pose(name) for name in self.perception.poses}
        closed = self._segmenter.observe(self.now(), self.tcp_pose(), poses, self._held)
        self._emit_segments(closed)

    def _close_segmentation(self) -> None:
        assert self._segmenter is not None
        self._emit_segments(self._segmenter.finish(self.now()))
        self.segmentation_notes.extend(self._segmenter.notes)
        self._segmenter = None

    def _emit_segments(self, segments: Sequence[Segment]) -> None:
        self.segments.extend(segments)
        self._events.extend(SegmentEnded(segment) for segment in segments)

    def _near(self) -> str | None:
        """The closest object whose proximity sphere holds the TCP, leaving out the held one and those lifted away."""
        centres = {name: pose.pos for name, pose in self.perception.poses.items() if name not in self._away}
        return self.spheres.holding(self.tcp_pose()[:3], centres, exclude=self._held)[1]

    def _command_gripper(self, command: str, name: str | None) -> None:
        if self._segmenter is not None:
            self._emit_segments(self._segmenter.gripper(self.now(), command))
        self._pending_gripper = _GripperCommand(name, command, self._near(), self._held)
        self._gripper_done = None
        if command == "open":
            self._carried = None
        if command == "close":
            self.gripper.close()
        else:
            self.gripper.open()

    def _settle_gripper(self) -> None:
        """Report a gripper command once the fingers have stopped: the world rules act on what happened."""
        pending = self._pending_gripper
        if pending is None or self.gripper.state is GripperState.MOVING:
            return
        self._pending_gripper = None
        self._gripper_done = pending.name
        self._events.append(GripperEvent(pending.command, near=pending.near, holding=pending.holding))

    def _switch_control(self, mode: ControlMode) -> None:
        """Change the control law; an execution resumed after a hold gets back the posture it had before.

        A switch into an impedance mode takes the joints as they are for the null-space posture. Without
        this, after a stop and ``repeat`` (or a wait for an unseen object) the arm would prefer wherever it
        happened to stop, the hand low by the bottle, for the rest of the run, and later motions would take
        other arm configurations than the same run without the stop (coffee's far reach for the jar then
        swung the wrist into its joint stops and the jar knocked the spoon over). Teaching starts afresh.
        """
        before = self.control.mode
        if before is ControlMode.EXECUTE and mode is ControlMode.HOLD:
            self._resume_posture = self.control.impedance.posture.copy()
        elif mode is ControlMode.TEACH:
            self._resume_posture = None
        self.control.switch(mode, self.now(), self.arm.q, self.arm.dq)
        if before is ControlMode.HOLD and mode is ControlMode.EXECUTE and self._resume_posture is not None:
            self.control.impedance.posture = self._resume_posture

    def _to_base(self, reference) -> CartesianReference:
        return CartesianReference.from_world(reference.pose, reference.twist, reference.accel, self._base_homogeneous)


def _riding(position: np.ndarray, carried: np.ndarray, radius: float) -> bool:
    """Whether an object at ``position`` (3,) stands on or in the carried one at ``carried`` (3,) of ``radius``."""
    return float(np.linalg.norm(position[:2] - carried[:2])) < radius and float(position[2]) > float(carried[2])


def _up_axis_tilt(quat: np.ndarray) -> float:
    """The angle, rad, between the z axis of the orientation ``quat`` (wxyz) and the world's vertical."""
    _, x, y, _ = quat
    return float(np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0)))


def _subtree(model: mujoco.MjModel, root: int) -> tuple[int, ...]:
    """``root`` and every body below it."""
    inside = {root}
    for body in range(root + 1, model.nbody):
        if model.body_parentid[body] in inside:
            inside.add(body)
    return tuple(sorted(inside))
