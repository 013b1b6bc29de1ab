"""The studio's simulation thread: one teach or run session at a time, stepped in real time, shown on the page.

Teaching goes through :func:`~ktdsl.robot.manager.teaching.teach_task` (so ``done`` writes the
learned part back) and running through :func:`~ktdsl.robot.manager.execution.run_task`; the page
only adds the person's hand (after every physics step) and speech (the same schedule stdin feeds).
Updates go to the page at bounded wall-clock rates, whatever the physics rate.
"""

from __future__ import annotations

import queue
import sys
import threading
import time
import traceback
from enum import Enum
from pathlib import Path
from typing import Protocol

from ktdsl.errors import KtError, LocatedError
from ktdsl.robot.manager.execution import run_task
from ktdsl.robot.manager.session import Session
from ktdsl.robot.manager.teaching import ByHand, teach_task
from ktdsl.robot.people.speech_input import SpeechProblem, SpeechSchedule, parse_line

POSE_PERIOD = 1 / 30
"""Wall s between pose frames sent to the page."""
WM_PERIOD = 1 / 5
"""Wall s between WM panel (and plot) refreshes."""


class Job(Enum):
    """What the studio's session does."""

    TEACH = "teach"
    """A session like ``kt teach``: the person guides the arm; ``done`` writes the learned part back."""
    RUN = "run"
    """A session like ``kt run``: the robot executes, the person may stop, repeat, cue or teach."""


class View(Protocol):
    """What the session shows on the page (implemented by the studio's page)."""

    def attach(self, session: Session) -> None: ...
    def hand(self, session: Session) -> None: ...
    def poses(self, session: Session) -> None: ...
    def memory(self, session: Session, speech: SpeechSchedule) -> None: ...
    def finished(self, headline: str, detail: str) -> None: ...
    def message(self, text: str) -> None: ...


class LiveSession:
    """Runs the jobs the page asks for, one after the other, in a daemon thread."""

    def __init__(self, view: View, path: Path, seed: int, scenario: Path | None, robot: str | None = None):
        self.view, self.path, self.seed, self.scenario, self.robot = view, path, seed, scenario, robot
        self.speech = SpeechSchedule()
        self.session: Session | None = None
        self._jobs: queue.Queue[Job] = queue.Queue()
        self._closed = threading.Event()
        self._next_pose = self._next_memory = 0.0
        self.pose_frames = 0
        """Pose frames sent so far (the page shows it, so a client can count what it receives)."""
        self.sent_at: dict[int, float] = {}
        """Wall time (``time.time()``) each pose frame was sent, for latency measurements."""
        self.page_cost = 0.0
        """Mean wall s the page's updates add to a physics step (running mean over the last ~1000 steps)."""
        self._steps = 0
        self._thread = threading.Thread(target=self._serve, name="kt-studio-sim", daemon=True)

    def start(self, first: Job) -> None:
        self._jobs.put(first)
        self._thread.start()

    def request(self, job: Job) -> None:
        """End the current session (if any) and start ``job``."""
        self._jobs.put(job)

    def close(self) -> None:
        self._closed.set()
        self._thread.join(timeout=5)

    def say(self, text: str) -> SpeechProblem | None:
        """Hear ``text`` as if typed on stdin; a line that cannot be said is returned, not raised."""
        parsed = parse_line(text, 0)
        if isinstance(parsed, SpeechProblem):
            return parsed
        if parsed is None:
            return SpeechProblem(0, text, "there are no words to say")
        self.speech.hear_typed(text)
        return None

    def _ending(self) -> bool:
        return self._closed.is_set() or not self._jobs.empty()

    def _serve(self) -> None:
        while not self._closed.is_set():
            try:
                job = self._jobs.get(timeout=0.2)
            except queue.Empty:
                continue
            self.speech = SpeechSchedule()
            self.session = None
            try:
                if job is Job.TEACH:
                    self._teach()
                else:
                    self._run()
            except KtError as error:
                self.view.finished("could not go on", error.render() if isinstance(error, LocatedError) else str(error))
            except Exception:  # A bug must not kill the page silently: show it and keep serving.
                traceback.print_exc(file=sys.stderr)
                self.view.finished("internal error", traceback.format_exc(limit=3))

    def _teach(self) -> None:
        report = teach_task(self.path, seed=self.seed, by_hand=ByHand(self.speech, self._on_step, self._ending),
                            robot=self.robot)
        segments = "\n".join(f"{s.name} {s.kind} -> {s.subtask} ({s.duration:.2f} s)" for s in report.segments)
        self.view.finished(
            f"taught in {report.teaching_time:.1f} s: {len(report.segments)} segments, written to {report.path}",
            (report.diff or f"{report.path}: unchanged") + ("\n" + segments if segments else ""),
        )

    def _run(self) -> None:
        report = run_task(self.path, seed=self.seed, speech=self.speech, realtime=True, scenario=self.scenario,
                          on_step=self._on_step, stop_when=self._ending, robot=self.robot)
        verdicts = "\n".join(f"[{'x' if v.passed else ' '}] {v.name}: {v.detail}" for v in report.verdicts)
        self.view.finished(
            f"{'SUCCESS' if report.success else 'FAILURE'} after {report.sim_time_s:.1f} s of simulation",
            verdicts + ("\n" + report.diff if report.diff else ""),
        )

    def _on_step(self, session: Session) -> None:
        started = time.perf_counter()
        if session is not self.session:
            self.view.attach(session)
            self.session = session
        self.view.hand(session)
        now = time.monotonic()
        if now >= self._next_pose:
            self._next_pose = _next_time(self._next_pose, POSE_PERIOD, now)
            self.pose_frames += 1
            self.sent_at[self.pose_frames] = time.time()
            self.view.poses(session)
        if now >= self._next_memory:
            self._next_memory = _next_time(self._next_memory, WM_PERIOD, now)
            self.view.memory(session, self.speech)
        self._steps += 1
        self.page_cost += (time.perf_counter() - started - self.page_cost) / min(self._steps, 1000)


def _next_time(due: float, period: float, now: float) -> float:
    """The next update on a fixed schedule, so the steps' granularity does not stretch every period;
    after a stall it starts afresh rather than sending a burst."""
    return due + period if due + period > now else now + period
