"""Why a run failed: what happened to each object during the run, which segment ran then, and what touched it.

A :class:`RunRecorder` is the run's per-step probe. It does its work only every ``period`` s of sim
time (50 Hz), reading the objects' poses, the contact pairs (MuJoCo's ``data.contact``, as arrays),
the running segments and the gripper, and keeps :class:`Cause` records of the events that spoil a
task: an object pushed off its place or knocked over while the robot did not hold it, an object
slipping out of the closed gripper, a grasp that closed on nothing, a segment that ended more than
2 cm / 0.1 rad off its goal. At the end, :meth:`RunRecorder.finish` adds the subtasks that never
became enabled, with the part of their releaser that stayed false, and :func:`most_likely_cause`
picks, for a failed verdict, the recorded cause that best explains it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from ktdsl.grammar.model import And, Condition, Not, Or, StateVar
from ktdsl.robot.geometry.rotations import rotation_vector
from ktdsl.robot.judging.judges import KNOCKED_TILT, TABLE_GEOM
from ktdsl.robot.judging.success import Verdict
from ktdsl.robot.sim.gripper import GripperState
from ktdsl.runtime.ltm import NodeKind
from ktdsl.runtime.terms import condition_text, state_var_name
from ktdsl.runtime.wm import Resource

if TYPE_CHECKING:
    from ktdsl.robot.manager.session import Session
    from ktdsl.robot.sim.world import World

PERIOD = 0.02
"""Sim s between two looks at the world: often enough to catch a push, cheap beside a 2 ms physics step."""
MOVED = 0.02
"""m an object must move from where it rested, while the robot does not hold it, to count as pushed."""
OFF_GOAL = 0.02
"""m a segment's end pose may stay from its goal before it counts as having missed it."""
OFF_GOAL_ROTATION = 0.1
"""rad, the same for orientation."""
TOUCH_MEMORY = 0.5
"""s a contact is remembered as a possible cause of an object's later move."""
REST_SPEED = 0.01
"""m/s under which an object that is not held counts as resting (its place is then where it stands)."""
CHAIN_GAP = 0.5
"""s within which an event on one object counts as having set off the next one on another."""
PHYSICAL = ("slipped", "pushed", "knocked_over")
"""Causes that are something happening to an object."""
HANDLING = 0.2
"""s after the closed gripper last touched an object during which its moves are the robot's own handling."""
GRASP_REACH = 0.1
"""m from the TCP within which an object counts as between the closing fingers."""
GRASP_CHECK_DELAY = 0.1
"""s after the fingers stop on a close that the grasp is checked (perception names what they hold)."""


@dataclass(frozen=True)
class Cause:
    """One recorded event that can explain a failed verdict."""

    time: float
    """Sim s when it happened."""
    kind: str
    """``pushed``, ``knocked_over``, ``slipped``, ``empty_grasp``, ``off_goal``, ``never_enabled`` or ``supervisor``."""
    segment: str | None
    """The segment running then (``noa5(cup)``), if any."""
    object: str | None
    """The object it happened to, or the subtask's target."""
    message: str

    def render(self) -> str:
        during = f" during {self.segment}" if self.segment else ""
        return f"{self.time:.2f} s{during}: {self.message}"

    def to_json(self) -> dict:
        return {"time": round(self.time, 3), "kind": self.kind, "segment": self.segment, "object": self.object,
                "message": self.message}


class RunRecorder:
    """Records, during a run, the events :func:`most_likely_cause` explains failures with. Never changes the run."""

    def __init__(self, session: Session, period: float = PERIOD):
        world = session.world
        self.world = world
        self.period = period
        self.causes: list[Cause] = []
        self.names = tuple(world.objects)
        self._ids = np.array([world.body_id(n) for n in self.names], dtype=int)
        self._owner = _geom_owners(world)
        self._object_index = {int(body): i for i, body in enumerate(self._ids)}
        self._rest: list[np.ndarray | None] = [None] * len(self.names)
        self._last_pos = world.data.xpos[self._ids].copy()
        self._fallen = np.zeros(len(self.names), dtype=bool)
        self._reported = np.zeros(len(self.names), dtype=bool)
        self._touched: list[dict[str, float]] = [{} for _ in self.names]
        self._next = 0.0
        self._held: str | None = None
        self._arm: tuple[str, str | None] | None = None
        """The running arm segment and its subtask's target."""
        self._arm_error: tuple[float, float] | None = None
        self._gripper: tuple[str, str | None] | None = None
        """The latest gripper segment dispatched, and its subtask's target (for checking its grasp)."""
        self._gripping: str | None = None
        self._grasp_due: float | None = None
        self._ever_enabled: set[int] = set()
        self._slipped = False
        """Whether the object in this grasp already slipped (perception may flicker as it goes)."""

    def __call__(self, session: Session) -> None:
        """The per-step probe: returns at once unless ``period`` s have passed since the last look."""
        now = session.now
        if now < self._next:
            return
        self._next = now + self.period
        self._watch_segments(session, now)
        self._watch_objects(session, now)
        self._watch_grasp(session, now)
        wm = session.supervisor.wm
        self._ever_enabled.update(np.flatnonzero(wm.enabled[: len(wm.nodes)]).tolist())

    def segment_now(self) -> str | None:
        """The segment running at the last look: the arm's, else the gripper's, else none."""
        return self._arm[0] if self._arm is not None else self._gripping

    # Segments -------------------------------------------------------------------------------------

    def _watch_segments(self, session: Session, now: float) -> None:
        running = session.supervisor.running
        arm = running.get(Resource.ARM)
        current = None if arm is None else (arm.text, arm.parent.target if arm.parent is not None else None)
        if current != self._arm:
            self._end_arm_segment(now, session)
            self._arm, self._arm_error = current, None
        goal = session.robot.motion_goal()
        if self._arm is not None and goal is not None and goal[0] == self._arm[0]:
            tcp = session.robot.tcp_pose()
            self._arm_error = (float(np.linalg.norm(goal[1][:3] - tcp[:3])),
                               float(np.linalg.norm(rotation_vector(tcp[3:], goal[1][3:]))))
        grip = running.get(Resource.GRIPPER)
        self._gripping = None if grip is None else grip.text
        if grip is not None and (self._gripper is None or self._gripper[0] != grip.text):
            self._gripper = (grip.text, grip.parent.target if grip.parent is not None else None)
            if grip.primitive is not None and grip.primitive.command == "close":
                self._grasp_due = None  # checked once the fingers have stopped
                self._slipped = False

    def _end_arm_segment(self, now: float, session: Session) -> None:
        if self._arm is None or self._arm_error is None:
            return
        position, rotation = self._arm_error
        if position > OFF_GOAL or rotation > OFF_GOAL_ROTATION:
            name, target = self._arm
            # Completed (held back by contact, within CONTACT_TOLERANCE), or pre-empted before its goal.
            done = session.supervisor.state.get(f"{name.split('(')[0]}.done")
            how = "ended" if done else "was stopped, not completed,"
            self.causes.append(Cause(now, "off_goal", name, target,
                                     f"{name} {how} {position * 100:.1f} cm / {rotation:.2f} rad off its goal"))

    # Objects --------------------------------------------------------------------------------------

    def _watch_objects(self, session: Session, now: float) -> None:
        data = self.world.data
        held = session.robot.held
        pos = data.xpos[self._ids]
        speed = np.linalg.norm(pos - self._last_pos, axis=1) / self.period
        self._last_pos = pos.copy()
        tilted = data.xmat[self._ids][:, 8] < np.cos(KNOCKED_TILT)
        self._remember_contacts(now)
        closed = session.robot.gripper.command == "close"
        if self._held is not None and held is None and closed and not self._slipped:
            self._slipped = True
            self.causes.append(Cause(now, "slipped", self.segment_now(), self._held,
                                     f"{self._held} slipped out of the closed gripper"))
        self._held = held
        # While the fingers close, a 50 Hz look can miss their touches: what lies between them is handled too.
        closing = closed and session.robot.gripper.state is GripperState.MOVING
        near = np.linalg.norm(pos - session.robot.arm.tcp_position(), axis=1) < GRASP_REACH if closing else None
        for i, name in enumerate(self.names):
            handled = closed and (now - self._touched[i].get("the arm", -np.inf) <= HANDLING
                                  or (near is not None and bool(near[i])))
            if name == held or handled:
                # Held, or between closing fingers that perception has not yet named: the robot moves it.
                self._rest[i], self._reported[i] = None, False
                continue
            if self._reported[i]:
                continue  # one event per object until the robot handles it again: a slide is one push
            if tilted[i] and not self._fallen[i]:
                self.causes.append(Cause(now, "knocked_over", self.segment_now(), name,
                                         f"{name} fell over{self._touch_text(i, now)}"))
                self._reported[i] = True
            self._fallen[i] = tilted[i]
            rest = self._rest[i]
            if rest is None:
                if speed[i] < REST_SPEED:
                    self._rest[i] = pos[i].copy()
            elif np.linalg.norm(pos[i] - rest) > MOVED:
                self.causes.append(Cause(now, "pushed", self.segment_now(), name,
                                         f"{name} left its place{self._touch_text(i, now)}"))
                self._rest[i], self._reported[i] = None, True

    def _remember_contacts(self, now: float) -> None:
        data = self.world.data
        if data.ncon == 0:
            return
        pairs = self._owner[np.stack([data.contact.geom1, data.contact.geom2], axis=1)]
        # A pour has hundreds of particle contacts: drop them (owner -1) and repeats before looping.
        pairs = pairs[(pairs[:, 0] != pairs[:, 1]) & (pairs >= 0).all(axis=1)]
        n = self.world.model.nbody
        for code in np.unique(pairs[:, 0] * n + pairs[:, 1]):
            a, b = divmod(int(code), n)
            for mine, other in ((a, b), (b, a)):
                index = self._object_index.get(int(mine))
                if index is not None:
                    self._touched[index][self._owner_name(int(other))] = now

    def _owner_name(self, owner: int) -> str:
        return "the arm" if owner == self._arm_owner else self.world.model.body(owner).name

    def _touch_text(self, index: int, now: float) -> str:
        carriers = self._carriers(int(self._ids[index]))
        if carriers:
            return f" (carried by {', '.join(carriers)})"
        recent = sorted(n for n, t in self._touched[index].items() if now - t <= TOUCH_MEMORY)
        return f" (touched by {', '.join(recent)})" if recent else f" (no contact in the {TOUCH_MEMORY} s before)"

    def _carriers(self, body: int) -> list[str]:
        """The mocap bodies (the person's hand) an active weld ties ``body`` to: a grip, not a touch."""
        model, data = self.world.model, self.world.data
        found = []
        for eq in np.flatnonzero(data.eq_active):
            if model.eq_type[eq] != mujoco.mjtEq.mjEQ_WELD:
                continue
            ends = (int(model.eq_obj1id[eq]), int(model.eq_obj2id[eq]))
            if body in ends:
                other = ends[1] if ends[0] == body else ends[0]
                if model.body_mocapid[other] >= 0:
                    found.append(model.body(other).name)
        return found

    # The gripper ----------------------------------------------------------------------------------

    def _watch_grasp(self, session: Session, now: float) -> None:
        gripper = session.robot.gripper
        if self._gripper is None or gripper.command != "close":
            return
        if self._grasp_due is None and gripper.state is not GripperState.MOVING:
            self._grasp_due = now + GRASP_CHECK_DELAY
        if self._grasp_due is not None and now >= self._grasp_due and self._grasp_due > 0:
            self._grasp_due = -1.0  # checked: not again until the next close
            if session.robot.held is None:
                name, target = self._gripper
                self.causes.append(Cause(now, "empty_grasp", name, target,
                                         f"{name} closed on nothing{f' near {target}' if target else ''}"))

    # The end --------------------------------------------------------------------------------------

    def finish(self, session: Session, ended_at: float) -> None:
        """Close the running segment and add the subtasks that never became enabled (call once, at the end).

        ended_at : when the run stopped, sim s. The world settles after it, but what is recorded here is
            how the run stood when it stopped, so it carries that time (the one the report gives).
        """
        self._end_arm_segment(ended_at, session)
        self._arm = None
        wm, state = session.supervisor.wm, session.supervisor.state
        for node in wm:
            if node.kind is NodeKind.SEGMENT or node is wm.root or node is wm.task or node.parent is None:
                continue
            if node.id in self._ever_enabled or wm.accomplished[node.id] or wm.assigned[node.id]:
                continue
            if node.parent.id not in self._ever_enabled and node.parent is not wm.task:
                continue  # its parent never ran either: the parent is the one to report
            false = [condition_text(c) for c in _literals(node.releaser_model) if not _literal_holds(c, state)]
            why = f"{', '.join(false)} stayed false" if false else "its releaser never held"
            self.causes.append(Cause(ended_at, "never_enabled", None, node.target,
                                     f"{node.text} never became enabled: its releaser "
                                     f"{condition_text(node.releaser_model)} ({why})"))

    @property
    def _arm_owner(self) -> int:
        return self.world.model.body(self.world.robot.base_body).id


def most_likely_cause(verdict: Verdict, causes: Sequence[Cause]) -> Cause | None:
    """The recorded cause that best explains a failed ``verdict``, or None when nothing recorded does."""
    if verdict.passed:
        return None
    if verdict.subject is None:  # nothing knocked over, nothing dropped: what first happened to those objects
        return _root(_first(c for c in causes if c.kind in PHYSICAL and c.object in verdict.others), causes)
    subject = verdict.subject
    for kinds, objects in (
        (PHYSICAL, (subject,)),
        (("empty_grasp",), (subject,)),
        (("knocked_over", "pushed"), verdict.others),
        (("never_enabled",), (subject, None)),
    ):
        found = _first(c for c in causes if c.kind in kinds and c.object in objects)
        if found is not None:
            return _root(found, causes)
    missed = [c for c in causes if c.kind == "off_goal" and c.object == subject]
    return missed[0] if missed else _first(c for c in causes if c.kind == "never_enabled")


def _root(cause: Cause | None, causes: Sequence[Cause]) -> Cause | None:
    """Follow ``cause`` back through what happened to other objects just before it (the cup carried off,
    then the bottle slipping against it): the first event of that chain is the likelier cause."""
    while cause is not None:
        before = [c for c in causes if c.kind in PHYSICAL and c.object != cause.object
                  and cause.time - CHAIN_GAP <= c.time < cause.time]
        if not before:
            return cause
        cause = before[0]
    return cause


def _first(causes) -> Cause | None:
    return next(iter(causes), None)


def _geom_owners(world: World) -> np.ndarray:
    """For each geom, the top-level body it belongs to (the arm's base for the arm), or -1 for the world,
    the table top and the particles (their touches say nothing about who pushed an object)."""
    model = world.model
    particles = {name for names in world.particles.values() for name in names}
    base = model.body(world.robot.base_body).id
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TABLE_GEOM)
    owners = np.full(model.ngeom, -1, dtype=int)
    for geom in range(model.ngeom):
        body = int(model.geom_bodyid[geom])
        while model.body_parentid[body] > 0 and body != base:
            body = int(model.body_parentid[body])
        if body > 0 and model.body(body).name not in particles and geom != table:
            owners[geom] = body
    return owners


def _literals(condition: Condition) -> list[Condition]:
    """The state-variable literals (``x.taken``, ``~hand.free``) a releaser is made of."""
    if isinstance(condition, And | Or):
        return [lit for part in condition.operands for lit in _literals(part)]
    return [condition] if isinstance(condition, StateVar | Not) else []


def _literal_holds(literal: Condition, state) -> bool:
    if isinstance(literal, Not):
        inner = literal.operand
        return not _literal_holds(inner, state) if isinstance(inner, StateVar | Not) else True
    assert isinstance(literal, StateVar)
    return state.get(state_var_name(literal))
