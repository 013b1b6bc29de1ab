"""One trial of the paper's experiments: teach and run in a private copy of tasks/, scenes/ and scenarios/.

Protocol (the paper taught each session anew and executed with objects at random positions): trial
``i`` teaches at seed ``S + i + TEACH_SEED_OFFSET`` (the teacher's variability and the layout it
demonstrates on) and executes at seed ``S + i``, a layout the teacher never saw. A trial is split in
units that run in separate worker processes; a unit holds the experiments that share one teaching.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TypeVar

from ktdsl.errors import KtError

EXPERIMENTS = ("pouring", "coffee", "cooperative", "closed_bottle", "tea")
"""Every experiment ``kt bench paper`` knows, in the order its tables are printed."""

UNITS: dict[str, frozenset[str]] = {
    # The closed bottle runs the pouring task taught in the same unit.
    "pour": frozenset({"pouring", "closed_bottle"}),
    # Coffee is taught into lib/drinks.kt, so the cooperative run and tea's re-use share that teaching.
    "coffee": frozenset({"coffee", "cooperative", "tea"}),
    "tea_fresh": frozenset({"tea"}),
}
"""Units of work and the experiments each serves."""
Queued = TypeVar("Queued", bound="TrialSeeds")
UNIT_CPU_WEIGHT: dict[str, float] = {"coffee": 3.0, "pour": 1.0, "tea_fresh": 1.0}
"""A unit's CPU time relative to pour's (about 72, 30 and 25 s on this machine): workers take the heaviest first."""

TEACH_SEED_OFFSET = 1000
"""Teaching seeds sit this far from execution seeds, so no trial executes on the layout it was taught on."""
RUN_LIMIT = 300.0
"""Sim s after which a bench run is stopped and judged (``kt run`` allows 600): 1.3x the paper's coffee."""
STOP_AT = 0.58
"""Fraction of the capped attempt's ``pour(water)`` at which the person says ``stop`` (after the tilt back)."""
STOP_LINE = re.compile(r"^at\s+\S+\s+say\s+stop\s*$", re.MULTILINE)
CLOSED_POUR_LIMIT = 0.05
"""The first, capped pour counts as having poured nothing when less than this fraction reaches the cup."""
ASSETS = ("tasks", "scenes", "scenarios")
REPO = Path(__file__).resolve().parents[2]


class TrialSeeds:
    """The protocol's seeds for a job dataclass with ``trial``, its ``unit`` and the base ``seed`` S."""

    trial: int
    unit: str
    seed: int

    @property
    def run_seed(self) -> int:
        return self.seed + self.trial

    @property
    def teach_seed(self) -> int:
        return self.seed + self.trial + TEACH_SEED_OFFSET


@dataclass(frozen=True)
class Job(TrialSeeds):
    """One unit of one trial."""

    trial: int
    unit: str
    seed: int
    """The bench's base seed S."""
    experiments: frozenset[str]
    """The experiments asked for (the unit measures only those it serves)."""
    params: tuple[tuple[str, float], ...] = ()
    """``(name, value)`` overriding the task files' params when teaching and running (``kt bench sweep``)."""
    speed: float | None = None
    """The runs' DMP speed-up; None keeps ``run_task``'s default."""
    robot: str | None = None
    """The arm profile to teach and run on; None keeps the task files' (``lwr`` unless they name one)."""

    @property
    def run_options(self) -> dict:
        """What every ``run_task`` of this job is given besides its seed and files."""
        return {"params": dict(self.params)} | ({} if self.speed is None else {"speed": self.speed})


def heaviest_first(planned: Sequence[Queued]) -> list[Queued]:
    """``planned`` in the order to hand them to workers: the coffee units first, then the short ones.

    Fed in trial order, a pool ends with one worker on the last coffee unit while the other idles for
    most of it (60 s of 771 in a 10-trial bench); started first, the long units overlap with each other.
    """
    return sorted(planned, key=lambda job: -UNIT_CPU_WEIGHT.get(job.unit, 1.0))


def jobs_for(
    trials: int,
    seed: int,
    experiments: frozenset[str],
    params: tuple[tuple[str, float], ...] = (),
    speed: float | None = None,
    robot: str | None = None,
) -> list[Job]:
    """The units needed for ``experiments``, trial by trial (``params``, ``speed`` and ``robot``: see :class:`Job`)."""
    unknown = experiments - set(EXPERIMENTS)
    if unknown:
        raise KtError(f"unknown experiment(s) {', '.join(sorted(unknown))}; valid: {', '.join(EXPERIMENTS)}")
    return [
        Job(trial, unit, seed, experiments, params, speed, robot)
        for trial in range(trials)
        for unit, serves in UNITS.items()
        if serves & experiments
    ]


@contextmanager
def workspace() -> Iterator[Path]:
    """A temp dir holding copies of the repo's assets, also the cwd (MuJoCo writes its log there)."""
    previous = Path.cwd()
    with tempfile.TemporaryDirectory(prefix="kt-bench-") as tmp:
        root = Path(tmp)
        for name in ASSETS:
            shutil.copytree(REPO / name, root / name)
        os.chdir(root)
        try:
            yield root
        finally:
            os.chdir(previous)


def run_job(job: Job) -> dict:
    """Measure one unit; a JSON-able dict keyed by experiment (sim seconds, no wall times)."""
    with workspace() as root:
        if job.unit == "pour":
            return _pour_unit(job, root)
        if job.unit == "coffee":
            return _coffee_unit(job, root)
        tea = root / "tasks/tea.kt"
        return {"tea": {"fresh": _teaching(_teach(tea, job, demo="tea.demo", reuse=False))}}


def _teach(path: Path, job: Job, demo: str, **options):
    from ktdsl.robot.arms.catalogue import robot_profile
    from ktdsl.robot.manager.teaching import demo_for, teach_task

    script = demo_for(path.parent / demo, robot_profile(job.robot))
    return teach_task(path, demo=script, seed=job.teach_seed, params=dict(job.params), robot=job.robot, **options)


def _run(path: Path, job: Job, **options):
    from ktdsl.robot.manager.execution import run_task

    return run_task(path, seed=job.run_seed, max_time=RUN_LIMIT, robot=job.robot, **job.run_options, **options)


def _teaching(report) -> dict:
    """Teaching time in total and per subtask, and the segments each subtask took (its descendants' too)."""
    return {
        "total_s": report.teaching_time,
        "subtasks_s": dict(report.subtask_times),
        "segments": dict(report.segment_counts),
    }


def _execution(report) -> dict:
    return {
        "total_s": report.sim_time_s,
        "success": report.success,
        "subtasks_s": {s.name: s.end - s.start for s in report.subtasks if s.start is not None and s.end is not None},
        "subtask_success": {s.name: s.success for s in report.subtasks},
        "verdicts": {v.name: v.passed for v in report.verdicts},
        "limits": None if report.limits is None else report.limits.to_json(),
    }


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _pour_unit(job: Job, root: Path) -> dict:
    task = root / "tasks/pour.kt"
    taught = _teaching(_teach(task, job, demo="pour.demo"))
    result: dict = {}
    if "pouring" in job.experiments:
        result["pouring"] = {"teach": taught, "run": _execution(_run(task, job))}
    if "closed_bottle" in job.experiments:
        result["closed_bottle"] = _closed_bottle(job, root, task)
    return result


def _closed_bottle(job: Job, root: Path, task: Path) -> dict:
    """The capped pour, judged on its own, then the scenario with its ``stop`` during the robot's pour.

    ``kt run`` ends when the supervisor believes the task done, which the capped attempt reaches
    before the scenario's ``at 45.0 say stop``, so the person would never speak. The stop is moved to
    ``STOP_AT`` of the way through the attempt's ``pour(water)`` (the bottle upright again, still
    held); the rest of the scenario (uncap, repeat) is unchanged.
    """
    source = (root / "scenarios/closed_bottle.scn").read_text(encoding="utf-8")
    welds_only = root / "scenarios/closed_bottle_alone.scn"
    welds_only.write_text("".join(line for line in source.splitlines(keepends=True) if line.startswith("weld")),
                          encoding="utf-8")
    before = _digest(task)
    attempt = _run(task, job, scenario=welds_only)
    pour = next((s for s in attempt.subtasks if s.name == "pour(water)" and s.start is not None and s.end is not None),
                None)
    if pour is None:
        raise KtError(f"trial {job.trial}: the capped attempt never finished pour(water); order: {attempt.order}")
    stop = pour.start + STOP_AT * (pour.end - pour.start)
    timed, count = STOP_LINE.subn(f"at {stop:.2f} say stop", source)
    if count != 1:
        raise KtError("scenarios/closed_bottle.scn must have exactly one `at T say stop` line")
    scenario = root / "scenarios/closed_bottle_timed.scn"
    scenario.write_text(timed, encoding="utf-8")
    full = _run(task, job, scenario=scenario)
    first_pour = _poured(attempt, "water")
    unchanged = _digest(task) == before
    return {
        "first_pour": first_pour,
        "stop_s": stop,
        "run": _execution(full),
        "file_unchanged": unchanged,
        "success": first_pour < CLOSED_POUR_LIMIT and full.success and unchanged,
    }


class _SwitchWatch:
    """Probes a co-operative run: when the person lifts ``obj``, and when the robot first sends a motion of ``to``."""

    LIFTED = 0.01
    """m above where it stood at which the object counts as lifted."""

    def __init__(self, obj: str, to: str):
        self.obj, self.to = obj, to
        self.start_height: float | None = None
        self.lift: float | None = None
        self.owned: set[str] = set()
        self.already = False
        """Whether a ``to`` motion was already running at the lift (placement made the robot start there)."""
        self.trace: list[str] = []

    def __call__(self, session) -> None:
        from ktdsl.runtime.ltm import NodeKind

        height = float(session.world.body_pose(self.obj)[0][2])
        if self.start_height is None:
            self.start_height = height
        if self.lift is None and height - self.start_height > self.LIFTED:
            self.lift = session.now
            # Segments are deallocated once their subtask is accomplished, so ownership is read now.
            for node in session.supervisor.wm:
                ancestor = node.parent
                while node.kind is NodeKind.SEGMENT and ancestor is not None:
                    if ancestor.text == self.to:
                        self.owned.add(node.text)
                    ancestor = ancestor.parent
            self.already = any(node.text in self.owned for node in session.supervisor.running.values())
        self.trace = session.supervisor.trace

    def switch_after_lift(self) -> float | None:
        """Sim s from the lift to the first dispatch of a ``to`` motion after it (None: no lift or no switch)."""
        if self.lift is None:
            return None
        if self.already:
            return 0.0
        for line in self.trace:
            stamp, _, rest = line.partition(" ")
            if rest.startswith("dispatch ") and rest.split()[1] in self.owned and float(stamp) >= self.lift:
                return float(stamp) - self.lift
        return None


def _poured(report, subject: str) -> float:
    values = [v.value for v in report.verdicts if v.subject == subject and v.name.startswith("poured")]
    if not values or values[0] is None:
        raise KtError(f"the run was not judged on poured({subject}, ...); its verdicts: "
                      f"{', '.join(v.name for v in report.verdicts)}")
    return float(values[0])


def _coffee_unit(job: Job, root: Path) -> dict:
    task = root / "tasks/coffee.kt"
    taught = _teaching(_teach(task, job, demo="coffee.demo", library=root / "tasks/lib/drinks.kt"))
    result: dict = {}
    alone = None
    if job.experiments & {"coffee", "cooperative"}:
        alone = _execution(_run(task, job))
    if "coffee" in job.experiments:
        result["coffee"] = {"teach": taught, "run": alone}
    if "cooperative" in job.experiments:
        watch = _SwitchWatch("water", "add(coffee)")
        coop = _run(task, job, scenario=root / "scenarios/coop_water.scn", on_step=watch)
        result["cooperative"] = {"alone": alone, "run": _execution(coop), "switch_s": watch.switch_after_lift()}
    if "tea" in job.experiments:
        result["tea"] = {"reuse": _tea_reuse(job, root)}
    return result


def _tea_reuse(job: Job, root: Path) -> dict:
    """Tea re-using the library's add(water), taught add(tea) when it asks; a refused round is a failed trial."""
    from ktdsl.robot.manager.execution import TeachingRefused

    tea = root / "tasks/tea.kt"
    try:
        reused = _run(tea, job, demo=tea.parent / "tea_reuse.demo")
    except TeachingRefused as refused:
        # The run stops at the refused round, its teaching not stored: the trial fails, the bench goes on.
        taught = refused.round
        # The message names the job's temporary copy of the assets; relative to it, reruns compare equal.
        why = str(refused).replace(f"{root}/", "")
        return {"total_s": taught.end - taught.start,
                "run": {"total_s": taught.end, "success": False, "subtasks_s": {}, "subtask_success": {},
                        "verdicts": {v.name: v.passed for v in taught.verdicts}, "refused": why}}
    return {"total_s": reused.teaching_time, "run": _execution(reused)}
