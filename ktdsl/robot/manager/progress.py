"""The no-progress watch of ``kt run``: a run that cannot move on for ``STALL_AFTER`` sim s says why and stops."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ktdsl.robot.manager.session import Session
from ktdsl.robot.people.coworker import SimulatedCoworker
from ktdsl.runtime.ltm import NodeKind
from ktdsl.runtime.supervisor import Mode

STALL_AFTER = 20.0
"""Sim s without progress after which a run is stopped (longer than any learned segment at kt run's speed)."""
MOTION_STEP = 0.005
"""Progress (0 to 1) a playing motion must gain over its best so far to count as moving on."""
WAITING_IN_VAIN = {
    Mode.STOPPED: "stopped: `stop` was heard, and no `repeat` or `teach` came after it",
    Mode.WAITING_FOR_TEACHING: "waiting to be taught, and no demonstration came (kt run --demo)",
    Mode.TEACH: "teaching, and nobody guides the arm or says `done`",
}
"""Why a robot waiting for a person who has nothing left to say or show cannot move on."""


class ProgressWatch:
    """Called after each supervisor tick; :meth:`stalled` holds once nothing has moved on for ``limit`` s.

    Progress is a state variable changing (a segment done, a rule's effect), a motion starting or
    advancing, and any time the robot waits for the person on purpose (stopped, teaching, asking for
    help) while the person may still act, or the scenario's person has steps left. It only reads the session.

    person_acts : whether the person still has something to say or show (speech lines not yet said, a
        misheard line to say again, a demonstration to give); without it a robot waiting for the person
        waits for ever (``stop`` said and ``repeat`` never heard) and is stalled like any other.
    """

    def __init__(self, session: Session, coworker: SimulatedCoworker | None = None, limit: float = STALL_AFTER,
                 person_acts: Callable[[], bool] = lambda: True):
        self.session, self.coworker, self.limit = session, coworker, limit
        self.person_acts = person_acts
        self.reason: str | None = None
        """Why the run stopped, once :meth:`stalled` returned True."""
        self._changes = 0
        self._seen_changes = 0
        self._motion: str | None = None
        self._best = -1.0
        self._since = session.now
        session.supervisor.state.subscribe(self._changed)

    def _changed(self, name: str, value: bool) -> None:
        self._changes += 1

    def stalled(self) -> bool:
        s = self.session
        now = s.now
        if self._moved_on():
            self._since = now
            return False
        if now - self._since < self.limit:
            return False
        self.reason = f"no progress for {now - self._since:.0f} s: {self._why()}"
        return True

    def _moved_on(self) -> bool:
        s = self.session
        # Stopped, taught or asking for help while the person may still act, or the scenario's person
        # still to act: the person moves it on.
        acting = self.coworker is not None and not self.coworker.done
        waiting_on_person = acting or (s.supervisor.mode is not Mode.EXECUTE and self.person_acts())
        changed = self._changes != self._seen_changes
        self._seen_changes = self._changes
        motion = s.robot.motion()
        advanced = False
        if motion is not None and (motion[0] != self._motion or motion[1] > self._best + MOTION_STEP):
            self._motion, self._best, advanced = motion[0], motion[1], True
        elif motion is None:
            self._motion, self._best = None, -1.0
        return waiting_on_person or changed or advanced

    def _why(self) -> str:
        s = self.session
        supervisor = s.supervisor
        if supervisor.mode is not Mode.EXECUTE:
            return WAITING_IN_VAIN[supervisor.mode]
        if supervisor.fallen:
            names = ", ".join(sorted(supervisor.fallen))
            return (f"waiting for {names}: it fell over when dropped, and nobody stood it up (its grasp was "
                    "taught upright)")
        if supervisor.unseen:
            names = ", ".join(sorted(supervisor.unseen))
            return f"waiting for {names}: perception has not seen it since the wait began"
        goal = s.robot.motion_goal()
        if goal is not None:
            name, pose = goal
            gap = float(np.linalg.norm(s.robot.tcp_pose()[:3] - pose[:3]))
            return f"{name} does not finish: the TCP stays {100 * gap:.1f} cm from its goal"
        wm = supervisor.wm
        blocked = [f"{node.text} waits for {node.releaser.text}" for node in wm
                   if node.kind is not NodeKind.SEGMENT and node.parent is not None and wm.alive[node.id]
                   and not wm.accomplished[node.id] and not wm.assigned[node.id] and not wm.enabled[node.id]
                   and node.parent is not None and wm.enabled[node.parent.id]]
        if blocked:
            return "nothing can run: " + "; ".join(blocked)
        # A subtask whose every segment ran while its effect never came about (a grasp that closed on
        # nothing, a release of nothing held) has nothing left to run.
        spent = [f"{node.text} ran all its segments, but {node.effect.text} does not hold" for node in wm
                 if node.kind is NodeKind.ABSTRACT and node.effect is not None and wm.alive[node.id]
                 and not wm.accomplished[node.id] and not wm.effect_holds(node)
                 and all(wm.accomplished[c.id] for c in node.children if c.kind is NodeKind.SEGMENT)]
        if spent:
            return "nothing can run: " + "; ".join(spent)
        return "nothing can run, and no subtask is waiting for a condition"
