"""``kt teach``: one demonstration (simulated teacher or a recording) → learned schemas and primitives → the file."""

from __future__ import annotations

import difflib
from collections import Counter
from collections.abc import Callable, Collection, Mapping, Sequence
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ktdsl.atomic_file import atomic_write
from ktdsl.errors import KtError, LocatedError, RobotError, SourceLocation
from ktdsl.file_lock import exclusive_writer
from ktdsl.grammar.checker import load_valid_program
from ktdsl.grammar.model import Expect, Primitive, Robot, Schema, Statement
from ktdsl.grammar.parser import parse_text
from ktdsl.grammar.program import Program
from ktdsl.grammar.writeback import BEGIN_MARKER, END_MARKER, splice_learned
from ktdsl.robot.arms.catalogue import UnknownRobot, robot_profile
from ktdsl.robot.arms.profile import RobotProfile
from ktdsl.robot.judging.recorded import judge_recording
from ktdsl.robot.judging.success import SuccessJudge, Verdict
from ktdsl.robot.learning.proximity import ProximitySpheres
from ktdsl.robot.learning.recording import Recording, load_recording, save_recording
from ktdsl.robot.manager.replay import ReplayPort
from ktdsl.robot.manager.robot_manager import Announcement, SimRobotManager
from ktdsl.robot.manager.session import TICK, Session, TimingObserver
from ktdsl.robot.people.coworker import SimulatedCoworker, with_coworker_hand
from ktdsl.robot.people.demo_script import load_script, parse_script
from ktdsl.robot.people.person import Utterance
from ktdsl.robot.people.speech_input import SpeechSchedule
from ktdsl.robot.people.teacher import SimulatedTeacher
from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.world import build_world
from ktdsl.runtime.interface import ControlMode
from ktdsl.runtime.ltm import LTM
from ktdsl.runtime.supervisor import Mode, Supervisor
from ktdsl.runtime.terms import term_text

DEMO_LIMIT = 900.0
"""Sim s after which a demonstration that never says ``done`` is cut off."""
DEMO_SETTLE = 1.0
"""Sim s the world runs, the arm holding still, after ``done`` before the demonstration is judged."""


class DemonstrationRejected(KtError):
    """The demonstration failed one of the task file's ``expect``s (or knocked over or dropped something)."""

    def __init__(self, path: Path, failed: Sequence[Verdict]):
        lines = "\n".join(f"  {v.name}: {v.detail}" for v in failed)
        super().__init__(
            f"{path}: the demonstration itself failed, so nothing was written (--force stores it anyway):\n{lines}"
        )
        self.failed = tuple(failed)


@dataclass(frozen=True)
class ByHand:
    """A person teaching live (``kt studio``): speech as it is said, their hand on the arm, and when to give up."""

    speech: SpeechSchedule
    """What the person says, as they say it (``teach``, ``close``, ``open``, ``done``, ...)."""
    on_step: Callable[[Session], None]
    """Called after every physics step: the person's hand may push the gravity-compensated arm."""
    closed: Callable[[], bool]
    """Checked every tick: the person went away (the page closed); the session ends as if ``done`` was said."""


@dataclass(frozen=True)
class LearnedSegment:
    """One segment of the demonstration and the subtask that took it."""

    name: str
    subtask: str
    kind: str
    target: str
    duration: float


@dataclass(frozen=True)
class TeachReport:
    """What a teaching session did."""

    path: Path
    """The file written."""
    teaching_time: float
    """Sim s from ``teach`` to ``done``."""
    segments: tuple[LearnedSegment, ...]
    subtask_times: dict[str, float]
    """Teaching time per subtask (abstract and concrete), sim s: the demonstrated time of the segments it
    took, summed up the task tree (segments tile the demonstration without gaps)."""
    segment_counts: dict[str, int]
    """Segments each subtask took, its descendants' included."""
    diff: str
    """Unified diff of the file, empty when nothing changed."""
    wm_dump: str
    announcements: tuple[Announcement, ...]
    diagnostics: tuple[str, ...]
    verdicts: tuple[Verdict, ...] = ()
    """The demonstration judged as the teacher left it: the ``expect``s, nothing knocked over, nothing dropped."""
    unjudged: tuple[str, ...] = ()
    """``expect``s that could not be judged (pouring, from a recording), each with the reason."""
    segmentation_notes: tuple[str, ...] = ()
    """Short segments merged into a neighbour, and passes of the hand through another object's sphere."""
    forced: bool = False
    """Whether a demonstration that failed its verdicts was stored anyway (``--force``)."""


def learned_region(text: str) -> tuple[int, int] | None:
    """1-based first and last line of the learned block (markers included), if the file has one."""
    lines = [line.rstrip() for line in text.splitlines()]
    if BEGIN_MARKER in lines and END_MARKER in lines:
        return lines.index(BEGIN_MARKER) + 1, lines.index(END_MARKER) + 1
    return None


def structure_only(program: Program, learned_into: Path, reuse: bool = True) -> list[Statement]:
    """The program's statements without the learned part of ``learned_into`` (and of every include unless ``reuse``).

    Teaching re-learns everything the file it writes to held; skills learned in the other included
    libraries are kept, which is how a new task re-uses them.
    """
    keep: list[Statement] = []
    for index, file in enumerate(program.files):
        stripped = Path(file.path).resolve() == learned_into.resolve() or (not reuse and index > 0)
        if not stripped:
            keep.extend(file.statements)
            continue
        region = learned_region(Path(file.path).read_text(encoding="utf-8"))
        for statement in file.statements:
            if region is None or not region[0] <= statement.span.line <= region[1]:
                keep.append(statement)
    return keep


def learned_target(program: Program, path: Path, library: str | Path | None) -> Path:
    """Where learned statements go: the task file, or a library it includes."""
    if library is None:
        return path
    library = Path(library)
    included = {Path(f.path).resolve(): Path(f.path) for f in program.files[1:-1]}
    if library.resolve() not in included:
        names = ", ".join(str(p) for p in included.values()) or "none"
        raise KtError(f"{path} does not include {library}, so its skills cannot be learned there; includes: {names}")
    return library


def write_back(source: Path, target: Path, learned: Sequence[Statement]) -> str:
    """Write ``learned`` as the learned part of ``target`` (``source``'s text when they differ); the diff."""
    text = source.read_text(encoding="utf-8")
    before = target.read_text(encoding="utf-8") if target.exists() else ""
    new_text = splice_learned(text, learned, str(target))
    parse_text(new_text, str(target))  # Never install a file that would not parse.
    if new_text != before or not target.exists():
        atomic_write(target, new_text)
    return "".join(
        difflib.unified_diff(
            before.splitlines(keepends=True), new_text.splitlines(keepends=True), str(target), str(target)
        )
    )


def chosen_robot(program: Program, robot: str | None) -> RobotProfile:
    """The arm to use: ``robot`` (the command line's ``--robot``), else the file's ``robot "NAME".``, else ``lwr``.

    An unknown name in the file is an error at its line.
    """
    if robot is not None or program.robot is None:
        return robot_profile(robot)
    try:
        return robot_profile(program.robot)
    except UnknownRobot as error:
        declared = next(s for s in program.root.statements if isinstance(s, Robot))
        span = declared.span
        raise LocatedError(str(error), SourceLocation(span.path, span.line, span.column)) from None


def demo_for(demo: Path, robot: RobotProfile) -> Path:
    """``demo``, or its variant for the arm's family beside it (``coffee.franka.demo``) if there is one.

    A variant exists only where the arm cannot make a pose of the shared script (docs/demo-format.md).
    """
    if robot.demo_family:
        variant = demo.with_suffix(f".{robot.demo_family}.demo")
        if variant.is_file():
            return variant
    return demo


def teach_task(
    path: str | Path,
    *,
    demo: str | Path | None = None,
    replay: str | Path | None = None,
    seed: int = 0,
    out: str | Path | None = None,
    library: str | Path | None = None,
    reuse: bool = True,
    on_progress: Callable[[str], None] | None = None,
    by_hand: ByHand | None = None,
    record: str | Path | None = None,
    on_step: Callable[[Session], None] | None = None,
    params: Mapping[str, float] | None = None,
    force: bool = False,
    on_note: Callable[[str], None] | None = None,
    robot: str | None = None,
) -> TeachReport:
    """Teach ``path`` from a demonstration script (simulated teacher) or a recording; write back the result.

    ``library``: an included file to learn into (so other tasks re-use the skill) instead of ``path``;
    ``out``: write the taught task file there instead of over ``path``.
    ``by_hand``: a person guides the arm live, in real time (``kt studio``).
    ``record``: save the simulated demonstration there (``.csv`` or ``.npz``, see docs/recording.md),
    so ``replay=`` can teach from it later.
    ``on_step``: called after every physics step of a simulated demonstration (a probe: the live view, media);
    a recording replays no world, so it is never called with ``replay=``.
    ``params``: values overriding the task file's ``param``s while teaching (they are not written back).
    The demonstration is judged before anything is written: a failed ``expect``, or an object knocked
    over or dropped, raises :class:`DemonstrationRejected` unless ``force``.
    ``on_note``: told of housekeeping, such as a temporary file a killed earlier teaching left behind
    and that was removed. The file (and the recording) is locked for the whole teaching: a second
    teaching of it meanwhile is refused with a :class:`KtError`.
    ``robot``: the profile to teach on (``kt robots``), overriding the file's ``robot "NAME".``.
    """
    path = Path(path)
    if sum(x is not None for x in (demo, replay, by_hand)) != 1:
        raise KtError("give exactly one of a demonstration script (--demo), a recording (--replay) or a live hand")
    if record is not None:
        if demo is None:
            raise KtError("--record saves the simulated teacher's demonstration; it needs --demo")
        if Path(record).suffix not in (".csv", ".npz"):
            raise KtError(f"the recording '{record}' must end in .csv or .npz")
        if not Path(record).parent.is_dir():
            raise KtError(f"cannot record to '{record}': the directory {Path(record).parent} does not exist")
    program = load_valid_program(path).with_params(params or {})
    if program.task is None:
        raise KtError(f"{path}: has no `task` to teach")
    profile = chosen_robot(program, robot)
    learned_into = learned_target(program, path, library)
    if library is not None and out is not None:
        raise KtError("give --out or --library, not both: --library writes into the included file itself")
    target = Path(out) if out is not None else learned_into
    with ExitStack() as locks:
        # Held from before the teaching to after the write, so a second teaching of the file is refused at
        # once rather than after its whole demonstration, and never overwrites this one's result.
        for written in (target, record):
            if written is not None:
                locks.enter_context(exclusive_writer(written, "teaching", on_note))
        ltm = LTM.from_statements(structure_only(program, learned_into, reuse), program.params, program.task)
        expectations = [s for s in program.root.statements if isinstance(s, Expect)]
        if demo is not None:
            shown = _teach_in_simulation(program, ltm, demo, seed, on_progress, record, expectations, on_step, profile)
        elif replay is not None:
            shown = _teach_from_recording(program, ltm, replay, on_progress, expectations, profile)
        else:
            assert by_hand is not None
            shown = _teach_by_hand(program, ltm, seed, by_hand, on_progress, expectations, on_step, profile)
        supervisor, observer = shown.supervisor, shown.observer
        learned = ltm.learned_statements()
        if not learned:
            raise RobotError(f"{path}: the demonstration produced no segment any open subtask could take")
        segments = _learned_segments(ltm)
        # A subtask that took segments but never reached its post-condition was not shown to the end
        # (a grasp that missed): learning it would store a skill that cannot succeed.
        achieved = {name for name, timing in observer.subtasks.items() if timing.end is not None}
        unfinished = sorted({segment.subtask for segment in segments} - achieved)
        if unfinished and not force:
            raise RobotError(
                f"{path}: the demonstration never accomplished {', '.join(unfinished)} "
                "(its post-condition never held); nothing was written (--force stores it anyway)"
            )
        failed = [v for v in shown.verdicts if not v.passed]
        if failed and not force:
            raise DemonstrationRejected(path, failed)
        diff = write_back(learned_into, target, learned)
    # Allocation happens when a segment ends, so the supervisor's start times come late for teaching;
    # the segments themselves say how long each part of the demonstration took.
    parents = {name: timing.parent for name, timing in observer.subtasks.items()}
    times: Counter[str] = Counter()
    counts: Counter[str] = Counter()
    for segment in segments:
        node: str | None = segment.subtask
        while node:
            times[node] += segment.duration
            counts[node] += 1
            node = parents.get(node)
    return TeachReport(
        path=target,
        teaching_time=shown.taught,
        segments=tuple(segments),
        subtask_times=dict(sorted(times.items())),
        segment_counts=dict(sorted(counts.items())),
        diff=diff,
        wm_dump=shown.wm_dump or supervisor.dump_text(),
        announcements=tuple(shown.announcements),
        diagnostics=tuple(f"{d.time:.2f} s: {d.message}" for d in supervisor.diagnostics),
        verdicts=tuple(shown.verdicts),
        unjudged=tuple(shown.unjudged),
        segmentation_notes=tuple(shown.segmentation_notes),
        forced=bool(failed or unfinished) and force,
    )


@dataclass(frozen=True)
class _Shown:
    """What one demonstration left behind, however it was given."""

    supervisor: Supervisor
    observer: TimingObserver
    announcements: Sequence[Announcement]
    taught: float
    wm_dump: str
    verdicts: Sequence[Verdict]
    unjudged: Sequence[str]
    segmentation_notes: Sequence[str]


def judge_left_world(session: Session, judge: SuccessJudge, subjects: Collection[str] | None = None) -> list[Verdict]:
    """Hold the arm still for ``DEMO_SETTLE`` s (what is falling lands), then judge the world as it stands."""
    session.robot.set_mode(ControlMode.HOLD)
    for _ in range(round(DEMO_SETTLE / session.robot.dt)):
        session.robot.step()
        judge.sample()
    return judge.verdicts(held=session.robot.held, subjects=subjects)


def _teach_in_simulation(program, ltm, demo, seed, on_progress, record, expectations, probe, profile) -> _Shown:
    if program.scene is None:
        raise KtError(f"{program.root.path}: a `scene` is needed to teach in simulation")
    script = load_script(demo)
    world = build_world(program.scene, seed=seed, edit=with_coworker_hand, robot=profile)
    session = Session.create(program, world, ltm, Mode.TEACH, speed=1.0)
    # The demonstration may have the person's other hand help (uncap the bottle) before teaching starts.
    helper = SimulatedCoworker(world.model, world.data, parse_script(""), seed=seed)
    base = session.robot.arm.base_pose().translation
    teacher = SimulatedTeacher(world.model, world.data, script, seed=seed, base=base, coworker=helper)
    printed = _Progress(session.supervisor, on_progress)
    recorder = _Recorder(teacher, session.robot)
    judge = SuccessJudge(world, expectations)

    def on_step(s: Session) -> None:
        printed.flush()
        recorder.sample()
        judge.sample()
        if probe is not None:
            probe(s)

    session.run(
        until=lambda s: teacher.done and s.supervisor.mode is not Mode.TEACH,
        max_time=DEMO_LIMIT,
        teacher=recorder,
        on_step=on_step,
    )
    printed.flush()
    teacher.release()
    taught = teaching_time(session.observer, session.now)
    if record is not None:
        save_recording(record, recorder.recording())
    verdicts = judge_left_world(session, judge)
    return _Shown(session.supervisor, session.observer, session.robot.announcements, taught, printed.teaching_dump,
                  verdicts, (), session.robot.segmentation_notes)


def _teach_by_hand(program, ltm, seed, hand: ByHand, on_progress, expectations, probe, profile) -> _Shown:
    """A person guides the gravity-compensated arm live; the session ends when they say ``done``."""
    if program.scene is None:
        raise KtError(f"{program.root.path}: a `scene` is needed to teach in simulation")
    world = build_world(program.scene, seed=seed, edit=with_coworker_hand, robot=profile)
    session = Session.create(program, world, ltm, Mode.TEACH, speed=1.0)
    printed = _Progress(session.supervisor, on_progress)
    judge = SuccessJudge(world, expectations)
    heard_done = {"yes": False}

    def frame(s: Session) -> None:
        printed.flush()
        judge.sample()
        hand.on_step(s)
        if any(" heard 'done'" in line for line in s.supervisor.trace[-3:]):
            heard_done["yes"] = True
        if probe is not None:
            probe(s)

    session.run(
        until=lambda s: heard_done["yes"] or hand.closed(),
        max_time=DEMO_LIMIT,
        speech=hand.speech,
        realtime=True,
        on_step=frame,
    )
    printed.flush()
    taught = teaching_time(session.observer, session.now)
    verdicts = judge_left_world(session, judge)
    return _Shown(session.supervisor, session.observer, session.robot.announcements, taught, printed.teaching_dump,
                  verdicts, (), session.robot.segmentation_notes)


def _teach_from_recording(program, ltm, replay, on_progress, expectations, profile) -> _Shown:
    recording = load_recording(replay)
    world = None
    if program.scene is None:
        port = ReplayPort(recording, program.params)
    else:
        # Segment and frame the recording as the live robot would in this scene: per-object spheres,
        # round objects in their reach frames.
        world = build_world(program.scene, particles=False, robot=profile)
        spheres = ProximitySpheres(program.params.proximity_radius, world.proximity_radii())
        base = Arm(world.model, world.data, profile).base_pose().translation
        port = ReplayPort(
            recording, program.params, spheres=spheres, reach_frames=world.reach_frame_objects(), base=base
        )
    supervisor = Supervisor(ltm, port, mode=Mode.TEACH)
    observer = TimingObserver()
    printed = _Progress(supervisor, on_progress)
    next_tick = port.now()
    while True:
        if port.now() >= next_tick or port.finished:
            supervisor.tick()
            observer.after_tick(supervisor, port.now())
            printed.flush()
            next_tick = port.now() + TICK
        if port.finished:
            break
        port.step()
    taught = teaching_time(observer, port.now())
    if world is None:
        verdicts: list[Verdict] = []
        unjudged = ["the task has no `scene`, so the recording's object poses cannot be judged"] if expectations else []
    else:
        verdicts, unjudged = judge_recording(world, expectations, recording.objects, recording.object_poses, port.held)
    return _Shown(supervisor, observer, port.announcements, taught, printed.teaching_dump, verdicts, unjudged,
                  port.segmentation_notes)


def teaching_time(observer: TimingObserver, now: float) -> float:
    """Sim s spent teaching: every round from ``teach`` to ``done`` (one unless taught incrementally)."""
    return sum((now if end is None else end) - start for start, end in observer.teach_rounds)


def _learned_segments(ltm: LTM) -> list[LearnedSegment]:
    """The segments learned in this session, in the order they were learned (their numbers)."""
    learned = ltm.learned_statements()
    owner = {
        term_text(child.behavior): term_text(statement.head)
        for statement in learned
        if isinstance(statement, Schema)
        for child in statement.children
    }
    return [
        LearnedSegment(term_text(p.head), owner.get(term_text(p.head), ""), p.motion, p.frame, p.duration)
        for p in learned
        if isinstance(p, Primitive)
    ]


class _Recorder:
    """Records a simulated demonstration: the TCP and the perceived objects at each perception update, speech.

    Stands in for the teacher in the session loop so it hears what the teacher says, when it says it.
    A sample is also taken right after each utterance, so every line of speech has its own row.
    """

    def __init__(self, teacher: SimulatedTeacher, robot: SimRobotManager):
        self.teacher = teacher
        self.robot = robot
        self.objects = tuple(robot.perception.poses)
        self.times: list[float] = []
        self.tcp: list[np.ndarray] = []
        self.poses: list[np.ndarray] = []
        self.speech: list[tuple[float, str]] = []
        self._stamp = -np.inf
        self._said = False

    @property
    def done(self) -> bool:
        return self.teacher.done

    def step(self, asked: bool = False) -> list[Utterance]:
        said = self.teacher.step(asked)
        self.speech.extend((u.time, u.text) for u in said)
        self._said = self._said or bool(said)
        return said

    def release(self) -> None:
        self.teacher.release()

    def sample(self) -> None:
        """Called after each physics step: keep a row when perception has just updated or speech was heard."""
        poses = self.robot.perception.poses
        stamp = max(pose.stamp for pose in poses.values())
        if stamp <= self._stamp and not self._said:
            return
        self._stamp, self._said = stamp, False
        self.times.append(self.robot.now())
        self.tcp.append(self.robot.tcp_pose())
        self.poses.append(np.array([np.concatenate([poses[name].pos, poses[name].quat]) for name in self.objects]))

    def recording(self) -> Recording:
        return Recording(
            t=np.asarray(self.times),
            tcp=np.asarray(self.tcp),
            objects=self.objects,
            object_poses=np.asarray(self.poses).reshape(len(self.times), len(self.objects), 7),
            speech=tuple(self.speech),
        )


class _Progress:
    """Passes each new trace line of the supervisor (allocations, announcements) to a printer."""

    def __init__(self, supervisor: Supervisor, printer: Callable[[str], None] | None):
        self.supervisor = supervisor
        self.printer = printer
        self.seen = 0
        self.teaching_dump = ""
        """The WM as it stood after the last segment was allocated (the paper's Fig. 7), before pruning."""

    def flush(self) -> None:
        trace = self.supervisor.trace
        new = trace[self.seen :]
        if self.printer is not None:
            for line in new:
                self.printer(line)
        if any(" segment " in line for line in new) and self.supervisor.mode is Mode.TEACH:
            self.teaching_dump = self.supervisor.dump_text()
        self.seen = len(trace)
