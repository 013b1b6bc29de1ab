"""``kt run``: execute a learned task in simulation and judge it physically."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path

from ktdsl.errors import KtError, KtSemanticError
from ktdsl.file_lock import exclusive_writer
from ktdsl.grammar.checker import load_valid_program
from ktdsl.grammar.model import Expect, Primitive, Schema, Statement
from ktdsl.grammar.program import Program
from ktdsl.robot.judging.limits import LimitReport, LimitWatch
from ktdsl.robot.judging.success import SuccessJudge, Verdict
from ktdsl.robot.manager.diagnosis import Cause, RunRecorder, most_likely_cause
from ktdsl.robot.manager.progress import ProgressWatch
from ktdsl.robot.manager.robot_manager import Announcement
from ktdsl.robot.manager.session import Session
from ktdsl.robot.manager.teaching import chosen_robot, learned_region, learned_target, write_back
from ktdsl.robot.people.coworker import SimulatedCoworker, with_coworker_hand
from ktdsl.robot.people.demo_script import DemoScript, parse_script
from ktdsl.robot.people.fault_injector import FaultInjector, Injected
from ktdsl.robot.people.fault_script import FaultLine, load_scenario
from ktdsl.robot.people.speech_input import SpeechProblem, SpeechSchedule
from ktdsl.robot.people.teacher import SimulatedTeacher
from ktdsl.robot.sim.world import build_world
from ktdsl.runtime.ltm import LTM
from ktdsl.runtime.supervisor import Mode
from ktdsl.runtime.terms import term_text

RUN_LIMIT = 600.0
"""Sim s after which a run that has not finished is stopped and judged as it stands."""
SETTLE_AFTER = 1.0
"""Sim s the world runs after the task is done, so falling particles land before they are judged."""
DEFAULT_SPEED = 1.5
"""τ of near-object DMPs: 1.5× the demonstrated pace, so execution beats the demonstration."""


@dataclass(frozen=True)
class SubtaskReport:
    """One subtask of the run (a child of an abstract behaviour in the WM), with its times in sim s."""

    name: str
    parent: str
    start: float | None
    """When it first ran; None if it never did."""
    end: float | None
    """When it was accomplished (or deallocated with the task); None if it never was."""
    success: bool
    """It ended, and no failed verdict is about its attention target."""


@dataclass(frozen=True)
class TeachingRound:
    """One incremental-teaching round of a run, judged when the teacher said ``done``."""

    start: float
    end: float
    subjects: tuple[str, ...]
    """The objects of the subtasks it taught and finished: the ``expect``s about them are what was judged."""
    verdicts: tuple[Verdict, ...]
    forced: bool = False
    """Whether it failed and was kept anyway (``force``)."""

    @property
    def passed(self) -> bool:
        return all(v.passed for v in self.verdicts)


class TeachingRefused(KtError):
    """A teaching round during a run failed its judges, so what it taught was not written."""

    def __init__(self, path: Path, taught: TeachingRound):
        lines = "\n".join(f"  {v.name}: {v.detail}" for v in taught.verdicts if not v.passed)
        super().__init__(
            f"{path}: the demonstration of {', '.join(taught.subjects) or 'the open subtask'} "
            f"({taught.start:.1f}-{taught.end:.1f} s) failed, so nothing was written (--force stores it anyway):\n"
            f"{lines}"
        )
        self.round = taught


@dataclass(frozen=True)
class RunReport:
    """What a run did, as ``kt run --format json`` prints it."""

    success: bool
    sim_time_s: float
    """Sim s from the start to the task's accomplishment (or to the limit)."""
    accomplished: bool
    """Whether the supervisor believes the task is done (success also needs the physical verdicts)."""
    subtasks: tuple[SubtaskReport, ...]
    order: tuple[str, ...]
    verdicts: tuple[Verdict, ...]
    announcements: tuple[Announcement, ...]
    diagnostics: tuple[Cause, ...]
    """What the supervisor could not act on, and what was recorded that can explain a failure, in time order."""
    speech_problems: tuple[SpeechProblem, ...]
    wm_dump: str
    seed: int
    teaching_rounds: tuple[tuple[float, float], ...] = ()
    """``(teach, done)`` sim s of each teaching round during the run, in order."""
    diff: str = ""
    """What the run's teaching wrote into the task file (or library), as a unified diff."""
    causes: tuple[Cause | None, ...] = ()
    """For each verdict, its most likely cause (None for a passed one, or when nothing recorded explains it)."""
    rounds: tuple[TeachingRound, ...] = ()
    """Each incremental-teaching round's demonstration, judged on its subtasks' objects."""
    stalled: str | None = None
    """Why the run was stopped early because nothing moved on for 20 sim s (see progress.py), if it was."""
    limits: LimitReport | None = None
    """The peak torque ratio and the joint range margin over the run."""
    faults: tuple[Injected, ...] = ()
    """What the injected faults did, in time order."""

    @property
    def teaching_time(self) -> float:
        """Sim s from ``teach`` to ``done`` when the robot was taught during the run (summed over rounds)."""
        return sum(end - start for start, end in self.teaching_rounds)

    def to_json(self) -> dict:
        return {
            "success": self.success,
            "sim_time_s": round(self.sim_time_s, 3),
            "accomplished": self.accomplished,
            "seed": self.seed,
            "subtasks": [
                {
                    "name": s.name,
                    "parent": s.parent,
                    "start": None if s.start is None else round(s.start, 3),
                    "end": None if s.end is None else round(s.end, 3),
                    "success": s.success,
                }
                for s in self.subtasks
            ],
            "order": list(self.order),
            "teaching_time_s": round(self.teaching_time, 3),
            "teaching_rounds": [[round(start, 3), round(end, 3)] for start, end in self.teaching_rounds],
            "verdicts": [
                {"name": v.name, "passed": v.passed, "value": None if v.value is None else round(v.value, 4),
                 "detail": v.detail, "cause": None if c is None else c.to_json()}
                for v, c in zip(self.verdicts, self.causes or [None] * len(self.verdicts), strict=True)
            ],
            "teaching_verdicts": [
                {"round": [round(r.start, 3), round(r.end, 3)], "subjects": list(r.subjects),
                 "forced": r.forced, "verdicts": [{"name": v.name, "passed": v.passed, "detail": v.detail}
                                                  for v in r.verdicts]}
                for r in self.rounds
            ],
            "announcements": [{"time": round(a.time, 3), "text": a.text} for a in self.announcements],
            "diagnostics": [d.to_json() for d in self.diagnostics],
            "speech_problems": [p.render() for p in self.speech_problems],
            "stalled": self.stalled,
            "limits": None if self.limits is None else self.limits.to_json(),
            "faults": [{"time": round(f.time, 3), "text": f.text} for f in self.faults],
        }


def learned_statements_of(program: Program, file: Path) -> list[Statement]:
    """The statements in ``file``'s learned part (what a write-back into it replaces)."""
    learned_file = next(f for f in program.files if Path(f.path).resolve() == file.resolve())
    region = learned_region(file.read_text(encoding="utf-8"))
    if region is None:
        return []
    return [st for st in learned_file.statements if region[0] <= st.span.line <= region[1]]


def _lesson(demo: str | Path) -> DemoScript:
    """The teacher's script; a fault line in it is an error where it stands: faults belong in scenarios."""
    lesson, faults = load_scenario(demo)
    if faults:
        stray = faults[0]
        raise KtSemanticError("a demonstration cannot carry faults; put them in the scenario (--scenario) or "
                              "in --faults", stray.location, stray.source_line)
    return lesson


def run_task(
    path: str | Path,
    *,
    seed: int = 0,
    speech: SpeechSchedule | None = None,
    speed: float = DEFAULT_SPEED,
    realtime: bool = False,
    max_time: float = RUN_LIMIT,
    on_announce: Callable[[Announcement], None] | None = None,
    scenario: str | Path | None = None,
    demo: str | Path | None = None,
    library: str | Path | None = None,
    on_step: Callable[[Session], None] | None = None,
    params: Mapping[str, float] | None = None,
    stop_when: Callable[[], bool] | None = None,
    force: bool = False,
    on_note: Callable[[str], None] | None = None,
    robot: str | None = None,
    faults: Sequence[FaultLine] = (),
) -> RunReport:
    """Run the task at ``path`` on a world placed by ``seed``; speech from ``speech``; judge the result.

    ``scenario``: a script of what the person does and says meanwhile (``scenarios/*.scn``).
    ``demo``: a demonstration the simulated teacher gives when the robot asks for help at an open
    subtask; what it learns is written into the task file (or ``library``), and the run goes on.
    ``on_step``: called after every physics step with the session, the second of settling before judging
    included; it may push the arm as a person's hand would (``kt studio``) but must not change anything else.
    ``params``: values overriding the task file's ``param``s for this run only (the file is not edited).
    ``stop_when``: checked every supervisor tick; the run ends early when it holds (the studio's page closed).
    Each teaching round is judged when the teacher says ``done`` (the ``expect``s about the objects of
    the subtasks it taught, nothing knocked over or dropped): a failed one stops the run and raises
    :class:`TeachingRefused`, with nothing written, unless ``force``.
    ``on_note``: told of housekeeping (a stale temporary file of the task file, removed).
    ``faults``: what goes wrong during the run (``kt run --faults``), besides the scenario's fault lines.
    A run in which nothing moves on for 20 sim s is stopped and says why (``RunReport.stalled``), unless
    ``realtime``: there a person at the keyboard (or the studio's page) may still act.
    ``robot``: the profile to run on (``kt robots``), overriding the file's ``robot "NAME".``.
    """
    path = Path(path)
    program = load_valid_program(path).with_params(params or {})
    if program.task is None:
        raise KtError(f"{path}: has no `task` to run")
    if program.scene is None:
        raise KtError(f"{path}: a `scene` is needed to run in simulation")
    profile = chosen_robot(program, robot)
    person, scripted = load_scenario(scenario) if scenario is not None else (None, ())
    faults = (*scripted, *faults)
    lesson = _lesson(demo) if demo is not None else None
    learned_into = learned_target(program, path, library)
    welds = dict(person.welds) if person is not None else {}
    if person is not None or lesson is not None:
        world = build_world(program.scene, seed=seed, welds=welds, edit=with_coworker_hand, robot=profile)
    else:
        world = build_world(program.scene, seed=seed, welds=welds, robot=profile)
    ltm = LTM.from_statements(
        program.statements(), program.params, program.task, learned=learned_statements_of(program, learned_into)
    )
    session = Session.create(program, world, ltm, Mode.EXECUTE, speed, on_announce)
    coworker = SimulatedCoworker(world.model, world.data, person, seed=seed) if person is not None else None
    teacher = None
    if lesson is not None:
        helper = SimulatedCoworker(world.model, world.data, parse_script(""), seed=seed)
        base = session.robot.arm.base_pose().translation
        teacher = SimulatedTeacher(world.model, world.data, lesson, seed=seed, base=base, coworker=helper)
    injector = FaultInjector(world, session.robot.perception, faults, seed=seed,
                             replies=session.robot.announcements) if faults else None
    schedule = speech if speech is not None else SpeechSchedule()
    progress = ProgressWatch(session, coworker, person_acts=lambda: not schedule.exhausted() or teacher is not None
                             or (injector is not None and injector.will_say_again))
    limits = LimitWatch(world)
    expectations = [s for s in program.root.statements if isinstance(s, Expect)]
    judge = SuccessJudge(world, expectations)
    recorder = RunRecorder(session)
    rounds: list[TeachingRound] = []
    known = {term_text(p.head) for p in ltm.learned_statements() if isinstance(p, Primitive)}

    def judge_round(s: Session) -> None:
        """After each ``done``: judge what this round taught, on the world as the teacher left it."""
        nonlocal known
        if len(rounds) >= len(s.observer.teach_rounds) or s.observer.teach_rounds[len(rounds)][1] is None:
            return
        start, end = s.observer.teach_rounds[len(rounds)]
        segments = [p for p in ltm.learned_statements() if isinstance(p, Primitive)]
        new = {term_text(p.head) for p in segments} - known
        known |= new
        owners = {term_text(st.head) for st in ltm.learned_statements() if isinstance(st, Schema)
                  and any(term_text(c.behavior) in new for c in st.children)}
        # A subtask shown only in part (the hand moving on towards the next one before `done`) is judged
        # in the round that finishes it.
        subjects = tuple(sorted({t.target for name, t in s.observer.subtasks.items()
                                 if name in owners and t.end is not None}))
        verdicts = tuple(judge.verdicts(held=s.robot.held, subjects=subjects))
        failed = not all(v.passed for v in verdicts)
        rounds.append(TeachingRound(start, end, subjects, verdicts, forced=force and failed))

    def sample(s: Session) -> None:
        limits.sample()
        judge.sample()
        recorder(s)
        if s.observer.teach_rounds:
            judge_round(s)
        if on_step is not None:
            on_step(s)

    # A run that may be taught holds the file's write lock throughout, as `kt teach` does.
    writing = exclusive_writer(learned_into, "teaching", on_note) if lesson is not None else nullcontext()
    with writing:
        session.run(
            until=lambda s: s.supervisor.mode is Mode.DONE
            or (stop_when is not None and stop_when())
            or any(not r.passed and not r.forced for r in rounds)
            or (not realtime and progress.stalled()),
            max_time=max_time,
            speech=schedule,
            teacher=teacher,
            coworker=coworker,
            realtime=realtime,
            on_step=sample,
            faults=injector,
        )
        finished = session.now
        judge_round(session)  # a round whose `done` also finished the task ended the loop before its probe ran
        refused = next((r for r in rounds if not r.passed and not r.forced), None)
        if refused is not None:
            raise TeachingRefused(path, refused)
        diff = ""
        if ltm.learned_statements() != learned_statements_of(program, learned_into):
            diff = write_back(learned_into, learned_into, ltm.learned_statements())
    accomplished = session.supervisor.mode is Mode.DONE
    # Let what is in flight (particles, a released bottle) come to rest before judging.

    def settling(s: Session) -> None:
        limits.sample()
        judge.sample()
        recorder(s)
        if on_step is not None:
            on_step(s)

    session.run(until=lambda s: False, max_time=SETTLE_AFTER, on_step=settling, faults=injector)
    recorder.finish(session, ended_at=finished)
    verdicts = judge.verdicts(held=session.robot.held)
    supervised = [Cause(d.time, "supervisor", None, None, d.message) for d in session.supervisor.diagnostics]
    failed_subjects = {v.subject for v in verdicts if not v.passed and v.subject is not None}
    subtasks = tuple(
        SubtaskReport(
            t.name,
            t.parent,
            t.start,
            t.end,
            t.end is not None and t.target not in failed_subjects,
        )
        for t in session.observer.subtasks.values()
    )
    return RunReport(
        success=accomplished and all(v.passed for v in verdicts),
        sim_time_s=finished,
        accomplished=accomplished,
        subtasks=subtasks,
        order=tuple(session.observer.order),
        verdicts=tuple(verdicts),
        announcements=tuple(session.robot.announcements),
        diagnostics=tuple(sorted([*supervised, *recorder.causes], key=lambda c: c.time)),
        speech_problems=tuple(schedule.problems),
        wm_dump=session.supervisor.dump_text(),
        seed=seed,
        teaching_rounds=tuple(
            (start, finished if end is None else end) for start, end in session.observer.teach_rounds
        ),
        diff=diff,
        causes=tuple(most_likely_cause(v, recorder.causes) for v in verdicts),
        rounds=tuple(rounds),
        stalled=progress.reason,
        limits=limits.report(),
        faults=tuple(injector.log) if injector is not None else (),
    )
