"""Online segmentation of a demonstration by proximity spheres and gripper commands (paper Sect. 4.1).

A new segment starts when the TCP enters or leaves the proximity sphere (radius
``Params.proximity_radius``, centred at the body origin) of any object but the held one, and at each
gripper command. A motion segment inside a sphere is a NOA aimed at that object (the nearest, if
several spheres hold the TCP) and is learned as a pose DMP; one outside every sphere is a FOA aimed at
the object whose sphere it ends in, or at ``world``, and keeps only its end pose. Trajectories and goals
are stored in the goal frame of the target (:mod:`ktdsl.robot.geometry.frames`), taken from the target's pose
perceived when the segment closes. The sample at which a sphere is crossed ends one segment and
starts the next, so consecutive segments join without a gap.

Chatter (the TCP grazing a sphere's surface, the held object changing a few samples after a gripper
command, perception noise flipping the TCP in and out of a sphere near its surface) is absorbed by one
rule: a motion segment of fewer than ``min_samples`` samples, or shorter than ``min_duration`` seconds
(three perception frames at 30 Hz), is never closed at a sphere crossing. It simply continues, and its
kind and target are those of the region it is in when it finally closes. At a gripper command or at
``finish`` such a short segment is dropped, since it holds no motion worth learning.

A person's hand is less tidy than a script: it clips the edge of a sphere on its way past, or crosses
into the next object's sphere a moment before saying "close". A near-object segment shorter than
``Params.min_segment_duration`` (0.3 s) is therefore merged into a neighbour: at a sphere crossing it
rejoins the segment before it if the hand came straight back into that one's region, else it continues
into the next segment (as chatter does); at a gripper command or ``finish`` it is appended to the
segment before it. Short far-object segments are kept (above the chatter limit): they hold only an end
pose, and merging one into a near-object neighbour would change how its subtask is chained. For the
merges backwards, a segment closed at a crossing is held back until the one after it has lasted
``min_segment_duration`` (or a command or ``finish`` comes first), so its emission comes at most that
late. Each merge, and each pass of the hand right through another object's sphere without
stopping (a segment the robot will then learn in that object's frame), is noted in :attr:`Segmenter.notes`.

With ``Params.pickup_put_back`` (off by default: on coffee.demo it knocks the cup over on some
placements, see docs/results/frame_rule), setting a carried object back down is learned where it
was picked up. At an ``open`` while holding an object whose pickup pose (its pose at the last
``close``), taken as a sphere of the object's own radius, is the nearest of the spheres holding the
TCP, the way back is cut off the running segment: from the last sample before that stretch at which
the hand had stopped (slower than ``PASS_SPEED``: the pour done, the bottle upright) to the ``open``.
It becomes a near-object segment aimed at the held object, in the frame of its pickup pose; the
robot refers it to where it picked the object up (``SimRobotManager``). Without it the put-back is
learned in the frame of whatever sphere the return ends in (the cup's, whose sphere holds the
bottle's place), and on another placement the bottle is set down where it stood relative to the
cup. Cut where the pickup sphere is entered instead of at the last stop, the work before it would
end low beside the cup, at a pose learned in the cup's frame. A release away from the pickup place
(a tea bag dropped into the cup) is not cut.

An object missing from a sample (occluded) keeps its last perceived pose.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ktdsl.errors import RobotError
from ktdsl.grammar.model import Atom, Compound, Primitive
from ktdsl.grammar.params import Params
from ktdsl.robot.geometry.frames import Frame
from ktdsl.robot.geometry.shapes import as_array
from ktdsl.robot.learning.dmp import DEFAULT_SMOOTHING, FitSettings
from ktdsl.robot.learning.pose_dmp import PoseDMP, canonical_quat, rounded
from ktdsl.robot.learning.proximity import ProximitySpheres
from ktdsl.runtime.interface import Segment, SegmentKind

MIN_SAMPLES = 5
"""Fewest samples of a motion segment; shorter ones are chatter (see the module docstring)."""
MIN_DURATION = 0.1
"""Shortest motion segment, s; shorter ones are chatter, whatever the sampling rate."""
PASS_SPEED = 0.03
"""TCP speed, m/s, that a hand passing through a sphere never drops under (one that stops there works there)."""
GRIPPER_COMMANDS = ("open", "close")


@dataclass
class _Cut:
    """A motion segment closed at a sphere crossing, held back while a short one may still join it."""

    times: list[float]
    poses: list[np.ndarray]
    kind: SegmentKind
    target: str
    frame_pose: np.ndarray | None
    """The target's pose when the segment closed (None for the world)."""
    region: str | None
    """The sphere its samples lie in (None outside all)."""
    entered: str | None


class Segmenter:
    """Streaming segmenter: feed it samples and gripper commands; it returns each segment as it closes."""

    def __init__(
        self,
        params: Params | None = None,
        n_basis: int | None = None,
        min_samples: int = MIN_SAMPLES,
        min_duration: float = MIN_DURATION,
        smoothing: float = DEFAULT_SMOOTHING,
        spheres: ProximitySpheres | None = None,
    ):
        """``spheres``: per-object proximity radii (default: every object at ``params.proximity_radius``)."""
        if min_samples < 3:
            raise RobotError(f"Expected min_samples of at least 3 (a DMP fit needs 3), got {min_samples}")
        self.params = params or Params()
        self.spheres = spheres if spheres is not None else ProximitySpheres(self.params.proximity_radius)
        self.n_basis = n_basis
        self.min_samples = min_samples
        self.min_duration = float(min_duration)
        self.min_segment = max(self.min_duration, self.params.min_segment_duration)
        self.smoothing = smoothing
        self.notes: list[str] = []
        """What the segmentation did to the demonstration that a teacher should know: merges, passes through spheres."""
        self._times: list[float] = []
        self._poses: list[np.ndarray] = []
        self._objects: dict[str, np.ndarray] = {}
        self._inside: frozenset[str] = frozenset()
        self._nearest: str | None = None
        self._last_time: float | None = None
        self._last_sample_time: float | None = None
        self._pending: _Cut | None = None
        self._entered: str | None = None
        """The sphere the running segment began by entering (None if it began at a command or outside)."""
        self._passing: tuple[str, float, float] | None = None
        """A near-object segment that may turn out to have been passed through: its object, start and end."""
        self._at_close: dict[str, np.ndarray] = {}
        """Every object's pose at the last ``close``: the held one's is where it was picked up."""
        self._carried: str | None = None
        """The object held since the last ``close`` (the last one perceived between the fingers)."""

    @property
    def region(self) -> str | None:
        """The object whose proximity sphere holds the TCP now (the nearest), or None outside all."""
        return self._nearest

    @property
    def open_since(self) -> float | None:
        """When the motion segment being recorded began (s), or None before the first sample after a cut."""
        return self._times[0] if self._times else None

    def observe(
        self, t: float, tcp_pose: ArrayLike, object_poses: Mapping[str, ArrayLike], held: str | None = None
    ) -> list[Segment]:
        """One sample: TCP pose (7,) and object poses (7,) in the world, and the held object, if any.

        Returns the segments this sample released (none or one).
        """
        pose = as_array("tcp_pose", tcp_pose, (7,))
        self._check_time(t)
        for name, object_pose in object_poses.items():
            self._objects[name] = as_array(f"pose of {name}", object_pose, (7,))
        if held is not None and held not in self._objects:
            names = ", ".join(sorted(self._objects))
            raise RobotError(f"Held object '{held}' is not perceived. Available names: {names}")
        if held is not None:
            self._carried = held
        inside, nearest = self._spheres_holding(pose[:3], held)
        closed: list[Segment] = []
        self._append(t, pose)
        if len(self._times) > 1 and inside != self._inside:
            if self._long_enough() and not self._sliver():
                self._note_pass(nearest)
                closed.extend(self._release_pending())
                self._pending = self._cut(foa_target=nearest or "world")
                self._append(t, pose)
                self._entered = nearest if nearest is not None and nearest != self._nearest else None
            elif self._pending is not None and self._pending.region == nearest:
                # The hand came straight back: the crossing that closed the held-back segment was a clip.
                if self._long_enough():
                    self._note(f"{self._describe()} merged into the segment before it")
                self._reopen_pending()
            elif self._long_enough():
                self._note(f"{self._describe()} merged into the next segment")
        if self._pending is not None and self._duration() >= self.min_segment:
            closed.extend(self._release_pending())
        self._inside, self._nearest = inside, nearest
        return closed

    def gripper(self, t: float, command: str) -> list[Segment]:
        """A gripper command at ``t``: closes the running motion segment and returns it and the gripper segment."""
        if command not in GRIPPER_COMMANDS:
            raise RobotError(f"Unknown gripper command '{command}'. Valid commands: {', '.join(GRIPPER_COMMANDS)}")
        self._check_time(t, sample=False)
        closed = self._put_back() if command == "open" and self.params.pickup_put_back else []
        closed.extend(self._close_or_merge())
        self._at_close = {name: pose.copy() for name, pose in self._objects.items()} if command == "close" else {}
        self._carried = None
        target = self._nearest or "world"
        primitive = Primitive(head=_placeholder(SegmentKind.GRIPPER, command), motion="gripper", command=command)
        closed.append(Segment(SegmentKind.GRIPPER, target, float(t), float(t), primitive))
        return closed

    def finish(self, t: float) -> list[Segment]:
        """The demonstration ended at ``t`` (``done``): closes the running motion segment, if long enough."""
        self._check_time(t, sample=False)
        return self._close_or_merge()

    def _check_time(self, t: float, sample: bool = True) -> None:
        """Samples come at increasing times; a command may share its time with the samples around it."""
        last = self._last_time
        if last is not None and t < last:
            raise RobotError(f"Expected increasing sample times, got {t} after {last}")
        if sample and t == self._last_sample_time:
            raise RobotError(f"Expected increasing sample times, got {t} twice")
        self._last_time = float(t)
        if sample:
            self._last_sample_time = float(t)

    def _append(self, t: float, pose: np.ndarray) -> None:
        self._times.append(float(t))
        self._poses.append(pose.copy())

    def _duration(self) -> float:
        return self._times[-1] - self._times[0] if self._times else 0.0

    def _long_enough(self) -> bool:
        return len(self._times) >= self.min_samples and self._duration() >= self.min_duration

    def _spheres_holding(self, p: np.ndarray, held: str | None) -> tuple[frozenset[str], str | None]:
        return self.spheres.holding(p, self._objects, exclude=held)

    def _sliver(self) -> bool:
        """A near-object segment too short for a DMP worth learning. A short far-object one is kept: it only
        holds its end pose, and merging it would turn the start of a subtask into a near-object motion
        chained to whatever segment came before."""
        return self._nearest is not None and self._duration() < self.min_segment

    def _describe(self) -> str:
        region = f"noa({self._nearest})" if self._nearest is not None else "foa"
        return f"{self._times[0]:.2f} s: a {self._duration():.2f} s {region}"

    def _note(self, text: str) -> None:
        self.notes.append(text)

    def _note_pass(self, now_nearest: str | None) -> None:
        """Note a near-object segment that entered its sphere from outside and then, with no gripper command,
        leaves it without the hand stopping, or is followed by a segment near another object: an approach
        to something else, learned in this object's frame.

        The second case shows only when the next segment closes (the hand may still be going to ``X``
        when another sphere's surface cuts it), so the candidate is kept until then.
        """
        region = self._nearest
        candidate, self._passing = self._passing, None
        if candidate is not None and region is not None and region != candidate[0]:
            self._note_passed(*candidate, towards=region)
        if region is None or self._entered != region or now_nearest == region:
            if region is not None and self._entered == region:
                self._passing = (region, self._times[0], self._times[-1])
            return
        if now_nearest is None:
            t, p = np.array(self._times), np.array(self._poses)[:, :3]
            speeds = np.linalg.norm(np.diff(p, axis=0), axis=1) / np.maximum(np.diff(t), 1e-9)
            if speeds.min() >= PASS_SPEED:  # one that stopped there worked there (a pour), and left
                self._note_passed(region, self._times[0], self._times[-1], towards=None)
        else:
            self._passing = (region, self._times[0], self._times[-1])

    def _note_passed(self, through: str, start: float, end: float, towards: str | None) -> None:
        way = f" on its way to {towards}" if towards is not None else ""
        self._note(
            f"{start:.2f}-{end:.2f} s: the hand passed through {through}'s proximity sphere{way}; that stretch is "
            f"learned in {through}'s frame (steer the approach around it, or lower its radius with "
            f"<numeric name=\"proximity:{through}\"> in the scene)"
        )

    def _close_or_merge(self) -> list[Segment]:
        """At a command or the end: a short running segment joins the held-back one, else closes or is dropped."""
        closed: list[Segment] = []
        if self._passing is not None and self._nearest not in (None, self._passing[0]):
            self._note_passed(*self._passing, towards=self._nearest)
        if self._pending is not None and len(self._times) > 1 and (self._sliver() or not self._long_enough()):
            if self._long_enough():
                self._note(f"{self._describe()} merged into the segment before it")
            # The first buffered sample is the held-back segment's last one.
            self._pending.times.extend(self._times[1:])
            self._pending.poses.extend(self._poses[1:])
            self._times, self._poses = [], []
        closed.extend(self._release_pending())
        if self._long_enough():
            closed.append(self._learn(self._cut(foa_target="world")))
        self._times, self._poses = [], []
        self._entered, self._passing = None, None
        return closed

    def _put_back(self) -> list[Segment]:
        """At an ``open``: cut off the running segment's end at the carried object's pickup place (see the
        module docstring) and return what that closed, or nothing if the release is elsewhere."""
        held = self._carried
        pickup = self._at_close.get(held) if held is not None else None
        if held is None or pickup is None or len(self._times) < 2:
            return []
        centres = {**self._objects, held: pickup}
        start = len(self._times)
        while start > 0 and self.spheres.holding(self._poses[start - 1][:3], centres)[1] == held:
            start -= 1
        if start == len(self._times):
            return []
        # The way back starts where the hand last stopped before it (the pour over, the jar upright): the
        # whole return is then aimed at the pickup place, and the work before it stays in its own frame.
        while start > 0 and self._speed(start - 1) >= PASS_SPEED:
            start -= 1
        times, poses = self._times, self._poses
        if start > 0 and not self._long_enough_span(times[: start + 1]):
            start = 0  # too little before the put-back to learn: the whole running segment is the put-back
        if not self._long_enough_span(times[start:]):
            return []
        closed = self._release_pending()
        if start > 0:
            # The sample at the cut ends the one segment and starts the other, as at a sphere crossing.
            self._times, self._poses = times[: start + 1], poses[: start + 1]
            closed.append(self._learn(self._cut(foa_target="world")))
        put_back = _Cut(times[start:], poses[start:], SegmentKind.NOA, held, pickup.copy(), held, None)
        closed.append(self._learn(put_back))
        self._times, self._poses = [], []
        return closed

    def _speed(self, i: int) -> float:
        """TCP speed, m/s, from buffered sample ``i`` to the next."""
        step = float(np.linalg.norm(self._poses[i + 1][:3] - self._poses[i][:3]))
        return step / max(self._times[i + 1] - self._times[i], 1e-9)

    def _long_enough_span(self, times: list[float]) -> bool:
        return len(times) >= self.min_samples and times[-1] - times[0] >= self.min_segment

    def _reopen_pending(self) -> None:
        pending, self._pending = self._pending, None
        assert pending is not None
        # The first buffered sample is the held-back segment's last one.
        self._times = pending.times + self._times[1:]
        self._poses = pending.poses + self._poses[1:]
        self._entered = pending.entered

    def _release_pending(self) -> list[Segment]:
        pending, self._pending = self._pending, None
        return [] if pending is None else [self._learn(pending)]

    def _cut(self, foa_target: str) -> _Cut:
        """Take the buffered samples as one segment; the region they lie in decides NOA or FOA."""
        kind = SegmentKind.FOA if self._nearest is None else SegmentKind.NOA
        target = foa_target if kind is SegmentKind.FOA else self._nearest
        assert target is not None
        frame_pose = None if target == "world" else self._objects[target].copy()
        cut = _Cut(self._times, self._poses, kind, target, frame_pose, self._nearest, self._entered)
        self._times, self._poses = [], []
        return cut

    def _learn(self, cut: _Cut) -> Segment:
        """Fit the cut's primitive in its target's goal frame."""
        t, poses = np.array(cut.times), np.array(cut.poses)
        frame = Frame.world() if cut.frame_pose is None else Frame.of_object(cut.frame_pose)
        local = np.array([frame.pose_to_frame(pose) for pose in poses])
        head = _placeholder(cut.kind, cut.target)
        if cut.kind is SegmentKind.NOA:
            settings = FitSettings(self.n_basis, self.params.dmp_stiffness, self.smoothing)
            primitive = PoseDMP.fit(t, local, settings).to_primitive(head, frame=cut.target)
        else:
            goal = local[-1].copy()
            goal[3:] = canonical_quat(goal[3:])
            primitive = Primitive(
                head=head, motion="linear", frame=cut.target, duration=rounded([t[-1] - t[0]])[0], goal=rounded(goal)
            )
        return Segment(cut.kind, cut.target, float(t[0]), float(t[-1]), primitive)


def _placeholder(kind: SegmentKind, argument: str) -> Compound:
    """``noa(water)``, ``foa(world)``, ``gripper(close)``: the supervisor renames it when it allocates it."""
    return Compound(functor=kind.value, args=(Atom(name=argument),))
