"""A simulated session: the world, the Robot Manager and the supervisor stepped together on the sim clock.

The supervisor ticks every ``TICK`` s of simulation time, so a run depends only on its seed and its
inputs, never on how fast the machine is. Speech comes from a schedule (stdin), from the simulated
teacher's script and from the co-worker's scenario, in that order within one step.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from ktdsl.grammar.program import Program
from ktdsl.robot.manager.robot_manager import Announcement, SimRobotManager
from ktdsl.robot.people.coworker import SimulatedCoworker
from ktdsl.robot.people.fault_injector import FaultInjector
from ktdsl.robot.people.speech_input import SpeechSchedule, to_speech
from ktdsl.robot.people.teacher import SimulatedTeacher
from ktdsl.robot.sim.world import World
from ktdsl.runtime.ltm import LTM, NodeKind
from ktdsl.runtime.supervisor import Mode, Supervisor

TICK = 0.01
"""Supervisor period, s of simulation time; behaviours are monitored at their own, slower, frequency."""


@dataclass
class SubtaskTiming:
    """When a subtask (a child of an abstract behaviour in the WM) started and ended, sim s."""

    name: str
    parent: str
    target: str
    """The subtask's attention target (an object, or ``world``)."""
    start: float | None = None
    end: float | None = None


@dataclass
class TimingObserver:
    """Watches the supervisor after each tick: who runs, what got accomplished, when. Never changes it."""

    subtasks: dict[str, SubtaskTiming] = field(default_factory=dict)
    order: list[str] = field(default_factory=list)
    """Subtasks in the order they started (abstract and concrete, e.g. add(water), take(water), ...)."""
    teach_rounds: list[list[float | None]] = field(default_factory=list)
    """``[start, end]`` sim s of each teaching round, ``teach`` to ``done`` (end ``None`` while it lasts)."""

    def after_tick(self, supervisor: Supervisor, now: float) -> None:
        teaching = bool(self.teach_rounds) and self.teach_rounds[-1][1] is None
        if supervisor.mode is Mode.TEACH and not teaching:
            self.teach_rounds.append([now, None])
        elif supervisor.mode is not Mode.TEACH and teaching:
            self.teach_rounds[-1][1] = now
        wm = supervisor.wm
        active = set()
        for node in supervisor.running.values():
            ancestor = node.parent
            while ancestor is not None and ancestor is not wm.task and ancestor is not wm.root:
                active.add(ancestor.id)
                ancestor = ancestor.parent
        if supervisor.mode is Mode.TEACH:
            # While teaching, the subtask that took the latest segment is the one being shown.
            for node in wm:
                if node.kind is NodeKind.SEGMENT and node.parent is not None:
                    ancestor = node.parent
                    while ancestor is not None and ancestor is not wm.task and ancestor is not wm.root:
                        active.add(ancestor.id)
                        ancestor = ancestor.parent
        for node in wm:
            if node.kind is NodeKind.SEGMENT or node is wm.root or node is wm.task or node.parent is None:
                continue
            timing = self.subtasks.get(node.text)
            if timing is None:
                timing = self.subtasks[node.text] = SubtaskTiming(node.text, node.parent.text, node.target)
            if node.id in active and timing.start is None:
                timing.start = now
                self.order.append(node.text)
            if wm.accomplished[node.id] and timing.end is None and timing.start is not None:
                timing.end = now
        if wm.accomplished[wm.task.id]:
            # The task's accomplishment deallocates the subtasks that ended with it in the same tick.
            for timing in self.subtasks.values():
                if timing.start is not None and timing.end is None:
                    timing.end = now


def each_step(*probes: Callable[[Session], None] | None) -> Callable[[Session], None] | None:
    """One ``on_step`` probe that calls every given probe in turn (``None`` ones skipped), or ``None``."""
    given = [probe for probe in probes if probe is not None]
    if not given:
        return None

    def probe_all(session: Session) -> None:
        for probe in given:
            probe(session)

    return probe_all


@dataclass
class Session:
    """One simulated world with its robot and supervisor."""

    program: Program
    world: World
    robot: SimRobotManager
    supervisor: Supervisor
    observer: TimingObserver
    teacher_joined: bool = False
    """Whether the simulated teacher has taken the arm (it waits until the robot teaches or asks to be taught)."""

    @classmethod
    def create(
        cls,
        program: Program,
        world: World,
        ltm: LTM,
        mode: Mode,
        speed: float,
        on_announce: Callable[[Announcement], None] | None = None,
    ) -> Session:
        robot = SimRobotManager(world, program.params, speed=speed, on_announce=on_announce)
        supervisor = Supervisor(ltm, robot, mode=mode)
        return cls(program, world, robot, supervisor, TimingObserver())

    @property
    def now(self) -> float:
        return self.robot.now()

    def run(
        self,
        until: Callable[[Session], bool],
        max_time: float,
        speech: SpeechSchedule | None = None,
        teacher: SimulatedTeacher | None = None,
        coworker: SimulatedCoworker | None = None,
        realtime: bool = False,
        on_step: Callable[[Session], None] | None = None,
        faults: FaultInjector | None = None,
    ) -> None:
        """Step until ``until(self)`` holds or ``max_time`` sim s have passed (from now).

        ``faults``: what goes wrong meanwhile; every line the person says passes through its ears.
        """
        now = self.now
        deadline = now + max_time
        next_tick = now
        wall_start, sim_start = time.monotonic(), now
        steps_per_tick = max(1, round(TICK / self.robot.dt))
        step = 0
        hear = self.robot.hear if faults is None else lambda said: self.robot.hear(faults.hear(said))
        while now < deadline:
            if speech is not None:
                for said in speech.due(now):
                    hear(said)
            if teacher is not None:
                if self.supervisor.mode in (Mode.TEACH, Mode.WAITING_FOR_TEACHING):
                    self.teacher_joined = True
                if self.teacher_joined and not teacher.done:
                    for utterance in teacher.step(asked=self.supervisor.mode is Mode.WAITING_FOR_TEACHING):
                        hear(to_speech(utterance.text))
                elif self.teacher_joined:
                    teacher.release()
            if coworker is not None:
                for utterance in coworker.step():
                    hear(to_speech(utterance.text))
            if faults is not None:
                for said in faults.before_step():
                    hear(said)
            self.robot.step()
            if faults is not None:
                faults.after_step()
            now = self.now
            step += 1
            if step % steps_per_tick == 0 or now >= next_tick:
                self.supervisor.tick()
                self.observer.after_tick(self.supervisor, now)
                next_tick = now + TICK
                if until(self):
                    break
            if on_step is not None:
                on_step(self)
            if realtime:
                ahead = (now - sim_start) - (time.monotonic() - wall_start)
                if ahead > 0.005:
                    time.sleep(ahead)
