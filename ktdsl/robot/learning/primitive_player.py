"""Online rollout of a learned motion ``Primitive``: the impedance controller's reference, step by step.

Each step re-reads the pose of the primitive's frame object, so goals stored in the object's frame are
re-referred to the world at every step and a moved object is still reached. A ``dmp`` primitive runs
its pose DMP in world coordinates with the goal and the forcing term turned in from the object's goal
frame at every step (the same as running it in that frame, but a move of the object bends the path
instead of making it jump), with speed-up factor ``τ = speed``; a ``linear``
primitive runs :class:`~ktdsl.robot.learning.linear_ds.LinearDS` at ``Params.exec_speed``.
A goal that would set the held object down on or against another one is moved clear (set_down.py), and a
linear motion keeps its wrist centre where the elbow can follow it (wrist_clearance.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from ktdsl.errors import RobotError
from ktdsl.grammar.model import Primitive
from ktdsl.grammar.params import Params
from ktdsl.robot.geometry.frames import Frame
from ktdsl.robot.geometry.rotations import normalized, rotation_vector
from ktdsl.robot.geometry.shapes import as_array
from ktdsl.robot.geometry.vectors import norm
from ktdsl.robot.learning.linear_ds import LinearDS, LinearDSState
from ktdsl.robot.learning.pose_dmp import PoseDMP, PoseDMPState, PoseTarget
from ktdsl.robot.learning.set_down import blend, leaving_fraction
from ktdsl.robot.learning.wrist_clearance import WristClearance

ORIENTATION_TOLERANCE = 0.05
"""Orientation error under which a segment may be done, rad (about 3°)."""
CONTACT_TOLERANCE = 0.10
"""Position error, m, under which a motion held back by contact counts as done (see ``done``)."""
CONTACT_ROTATION_TOLERANCE = 0.6
"""Orientation error, rad, under which a motion held back by contact counts as done."""
CONTACT_SETTLE = 1.0
"""s the arm must have stayed against the contact after its set-point arrived."""
STILL_SPEED = 0.02
"""TCP speed under which the arm counts as still, m/s."""
STILL_ANGULAR_SPEED = 0.2
"""TCP angular speed under which the arm counts as still, rad/s."""

FramePoseFn = Callable[[], ArrayLike | None]
"""Returns the frame object's world pose (7,) now, or None for the world frame."""
SetDownFn = Callable[[np.ndarray], np.ndarray]
"""Given a goal pose (7,) in the world, the shift (3,) of its position that sets the held object down
clear of the others (zeros: no shift)."""


def frame_pose_source(primitive: Primitive, pose_of: Callable[[str], ArrayLike]) -> FramePoseFn | None:
    """How a dispatched primitive's player reads its frame: None for the world, else from ``pose_of(frame)``.

    A near-object motion (``dmp``) aims where its object was when it began: a finger that brushes the jar
    on the way in would otherwise push it, move the goal with it, and chase it across the table. A
    far-object motion follows its object as perceived.
    """
    frame = primitive.frame
    if frame == "world":
        return None
    if primitive.motion == "dmp":
        latched = pose_of(frame)
        return lambda: latched
    return lambda: pose_of(frame)


def motion_done(
    name: str,
    playing: str | None,
    player: PrimitivePlayer | None,
    tcp_position: Callable[[], ArrayLike],
    tcp_pose: Callable[[], ArrayLike],
    tcp_twist: Callable[[], ArrayLike],
) -> bool:
    """A port's ``segment_done`` of a motion: ``player`` plays ``name`` (it was dispatched as ``playing``), and is done.

    The TCP is only read once the player is past its duration, and its orientation and twist only once
    its position can be done (see :meth:`PrimitivePlayer.done_reading`): the supervisor asks at every
    tick, and most ticks are far from the goal.
    """
    return name == playing and player is not None and player.past_duration and player.done_reading(
        tcp_position, tcp_pose, tcp_twist
    )


class Reference(NamedTuple):
    """What the Cartesian impedance controller tracks at one control step (world frame)."""

    pose: np.ndarray
    """Reference TCP pose (7,) ``[x, y, z, qw, qx, qy, qz]``."""
    twist: np.ndarray
    """Reference linear then angular velocity (6,)."""
    accel: np.ndarray
    """Acceleration feed-forward, linear then angular (6,)."""


class _GoalFrame(NamedTuple):
    """The goal frame at one perceived pose of its object, and what the player derives from it."""

    key: bytes
    """The frame object's pose it was made from (empty for the world frame)."""
    frame: Frame
    goal: np.ndarray
    """The goal pose (7,) in the world."""
    target: PoseTarget | None
    """A DMP's goal terms; None for a linear primitive."""
    shift: np.ndarray | None
    """Where the goal's position moves to set the held object down clear of the others (3,); None: it stays."""


class PrimitivePlayer:
    """Plays one ``dmp`` or ``linear`` primitive from the TCP pose at dispatch time."""

    def __init__(
        self,
        primitive: Primitive,
        frame_pose_now: FramePoseFn | None,
        tcp_pose_now: ArrayLike,
        params: Params | None = None,
        speed: float = 1.0,
        tcp_twist_now: ArrayLike | None = None,
        set_down: SetDownFn | None = None,
        wrist_clearance: WristClearance | None = None,
    ):
        """Start from ``tcp_pose_now`` (7,) moving at ``tcp_twist_now`` (6,) (default at rest).

        ``speed`` is τ for DMPs (> 1 is faster than taught). Starting from the arm's own velocity keeps the
        reference continuous when a primitive pre-empts another mid-motion. ``set_down`` is asked each time
        the goal frame moves; a DMP blends its shift in once its path leaves its frame object (set_down.py).
        ``wrist_clearance``: the ball round the shoulder a linear motion's wrist centre stays out of (None: no
        such limit; DMPs replay the teacher's own path and ignore it).
        """
        self.params = params or Params()
        self.primitive = primitive
        if frame_pose_now is None and primitive.frame != "world":
            raise RobotError(f"The primitive is in the frame of '{primitive.frame}'; give the player its pose")
        self._frame_pose_now = frame_pose_now
        if not speed > 0.0:
            raise RobotError(f"Expected a positive execution speed factor, got {speed}")
        self.speed = float(speed)
        start = as_array("tcp_pose_now", tcp_pose_now, (7,)).copy()
        start[3:] = normalized(start[3:])
        twist = np.zeros(6) if tcp_twist_now is None else as_array("tcp_twist_now", tcp_twist_now, (6,))
        if primitive.goal is None:
            raise RobotError(f"The {primitive.motion} primitive has no goal; gripper primitives are not motions")
        self._goal_local = as_array("goal", primitive.goal, (7,))
        self._goal_local[3:] = normalized(self._goal_local[3:])
        self._start = start
        self.elapsed = 0.0
        self._finish = 0.0
        if primitive.motion == "dmp":
            self._dmp: PoseDMP | None = PoseDMP.from_primitive(primitive, self.params.dmp_stiffness)
            self._pose_state = PoseDMPState(start[:3], start[3:], twist.copy(), np.zeros(6), 1.0)
            self._finish = self._dmp.duration / self.speed
        elif primitive.motion == "linear":
            self._dmp = None
            self._ds = LinearDS(speed=self.params.exec_speed, stiffness=self.params.dmp_stiffness)
            self._foa: LinearDSState = self._ds.start(start, twist)
        else:
            raise RobotError(f"Cannot play a '{primitive.motion}' primitive. Playable motions: dmp, linear")
        self._clearance = wrist_clearance if primitive.motion == "linear" else None
        self._start_clearance = np.inf if self._clearance is None else self._clearance.distance(start)
        self._clearance_radius: tuple[np.ndarray, float] | None = None
        """The goal array the clearance radius was last made for, and that radius (made again when the goal moves)."""
        self._reference = Reference(start.copy(), twist.copy(), np.zeros(6))
        self._set_down = set_down
        self._leaving: float | None = None
        """Share of a DMP's duration after which it leaves its frame object (found when a shift first needs it)."""
        self._shifted: tuple[float, _GoalFrame, np.ndarray, PoseTarget | None] | None = None
        """Blend, goal frame, shifted goal and DMP target of the latest shifted step (reused while equal)."""
        self._goal_frame: _GoalFrame | None = None

    def _now(self) -> _GoalFrame:
        """The goal frame now, with what follows from it.

        Perception samples far slower than the control loop steps, so these are derived again only
        when the frame object's pose has changed.
        """
        pose = None if self._frame_pose_now is None else self._frame_pose_now()
        key = b"" if pose is None else np.asarray(pose, dtype=float).tobytes()
        if self._goal_frame is None or self._goal_frame.key != key:
            frame = Frame.world() if pose is None else Frame.of_object(pose)
            goal = frame.pose_to_world(self._goal_local)
            target = None if self._dmp is None else self._dmp.target(self._start, goal)
            shift = None if self._set_down is None else np.asarray(self._set_down(goal), dtype=float)
            if shift is not None and not shift.any():
                shift = None
            self._goal_frame = _GoalFrame(key, frame, goal, target, shift)
        return self._goal_frame

    def _shifted_goal(self, now: _GoalFrame) -> tuple[np.ndarray, PoseTarget | None]:
        """The goal (7,) and DMP target at this step: the goal frame's, with as much of its shift as applies now."""
        if now.shift is None:
            return now.goal, now.target
        if self._dmp is None:
            weight = 1.0
        else:
            if self._leaving is None:
                self._leaving = leaving_fraction(self._dmp)
            weight = blend(self.elapsed, self._leaving * self._finish, self._finish)
            if weight == 0.0:
                return now.goal, now.target
        cached = self._shifted
        if cached is not None and cached[0] == weight and cached[1] is now:
            return cached[2], cached[3]
        goal = now.goal.copy()
        goal[:3] += weight * now.shift
        target = None if self._dmp is None else self._dmp.target(self._start, goal)
        self._shifted = (weight, now, goal, target)
        return goal, target

    def frame(self) -> Frame:
        """The primitive's goal frame now."""
        return self._now().frame

    def goal(self) -> np.ndarray:
        """The goal pose (7,) re-referred to the world now (moved clear as far as the set-down shift applies)."""
        return self._shifted_goal(self._now())[0].copy()

    @property
    def past_duration(self) -> bool:
        """Whether a DMP has run its demonstrated duration (scaled by τ); a linear motion always has."""
        return self.elapsed >= self._finish

    @property
    def progress(self) -> float:
        """How far the motion is, 0 to 1: a DMP's share of its (τ-scaled) duration, a linear motion's of the way."""
        if self._dmp is not None:
            return min(1.0, self.elapsed / self._finish) if self._finish > 0 else 1.0
        goal = self._shifted_goal(self._now())[0][:3]
        way = norm(goal - self._start[:3])
        return 1.0 if way < 1e-6 else min(1.0, max(0.0, 1.0 - norm(goal - self._reference.pose[:3]) / way))

    @property
    def reference(self) -> Reference:
        """The latest reference (the start pose at rest before the first step)."""
        return self._reference

    def step(self, dt: float, steps: int = 1) -> Reference:
        """Advance the reference by ``steps`` steps of ``dt`` s.

        The motion law is integrated at ``dt`` (the physics step); the goal, its set-down shift and the wrist
        clearance are taken once, at the start: they follow perception and the motion's progress, far slower
        than one set-point period.
        """
        if not dt > 0.0:
            raise RobotError(f"Expected a positive control period, got {dt}")
        now = self._now()
        goal, target = self._shifted_goal(now)
        if self._dmp is None:
            self._foa = self._ds.step(self._foa, goal, dt, steps)
            if self._clearance is not None:
                self._foa = self._clearance.keep(self._foa, self._radius_for(goal))
            self._reference = Reference(*self._foa)
        else:
            # The state stays in the world; the goal and the forcing term are turned in from the frame.
            assert target is not None
            rotation = now.frame.rotation
            state = self._pose_state = self._dmp.step(self._pose_state, dt, target, self.speed, rotation, steps)
            self._reference = Reference(np.concatenate([state.p, state.q]), state.twist, state.accel)
        for _ in range(steps):
            # Summed step by step, as the physics clock is, so `elapsed` meets the motion's duration on the same step.
            self.elapsed += dt
        return self._reference

    def _radius_for(self, goal: np.ndarray) -> float:
        """The wrist clearance's radius towards ``goal``: no tighter than the ends' own, so a motion that starts or
        ends with the elbow folded still leaves and arrives. The goal array only changes when its frame moves, so
        the radius is kept per array rather than made at every physics step."""
        assert self._clearance is not None
        kept = self._clearance_radius
        if kept is None or kept[0] is not goal:
            radius = min(self._clearance.radius, self._start_clearance, self._clearance.distance(goal))
            kept = self._clearance_radius = (goal, radius)
        return kept[1]

    def done(self, tcp_pose: ArrayLike, tcp_twist: ArrayLike) -> bool:
        """Sub-symbolic completion: within ``goal_tolerance`` and ``ORIENTATION_TOLERANCE`` of the goal, still.

        A DMP must also have run its demonstrated duration (scaled by τ), since a motion such as a
        pour may start where it ends. A motion that ends in contact (a held spoon pressing on the cup's
        floor) is done too once its set-point has reached the goal and the arm has stayed still for
        ``CONTACT_SETTLE`` s, within ``CONTACT_TOLERANCE``: the compliance of impedance control is what
        lets the arm stop there instead of pushing harder.
        """
        tcp_pose = as_array("tcp_pose", tcp_pose, (7,))
        tcp_twist = as_array("tcp_twist", tcp_twist, (6,))
        return self.done_reading(lambda: tcp_pose[:3], lambda: tcp_pose, lambda: tcp_twist)

    def done_reading(
        self,
        tcp_position: Callable[[], ArrayLike],
        tcp_pose: Callable[[], ArrayLike],
        tcp_twist: Callable[[], ArrayLike],
    ) -> bool:
        """As :meth:`done`, reading the TCP (pose (7,), twist (6,)) only as far as the answer needs.

        Both ways of being done need the position near the goal, so far from it (most of a motion) only
        the position (3,) is read; the twist only once the orientation agrees too.
        """
        if not self.past_duration:
            return False
        goal = self._shifted_goal(self._now())[0]
        position_error = norm(goal[:3] - as_array("tcp_position", tcp_position(), (3,)))
        at_goal = position_error < self.params.goal_tolerance
        pressing = (
            position_error < CONTACT_TOLERANCE
            and self.elapsed >= self._finish + CONTACT_SETTLE
            and norm(self._reference.pose[:3] - goal[:3]) < self.params.goal_tolerance
        )
        if not (at_goal or pressing):
            return False
        pose = as_array("tcp_pose", tcp_pose(), (7,))
        rotation_error = norm(rotation_vector(pose[3:], goal[3:]))
        if at_goal and rotation_error < ORIENTATION_TOLERANCE:
            return self._still(tcp_twist())
        return pressing and rotation_error < CONTACT_ROTATION_TOLERANCE and self._still(tcp_twist())

    @staticmethod
    def _still(tcp_twist: ArrayLike) -> bool:
        twist = as_array("tcp_twist", tcp_twist, (6,))
        return norm(twist[:3]) < STILL_SPEED and norm(twist[3:]) < STILL_ANGULAR_SPEED
