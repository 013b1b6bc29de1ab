"""``kt bench faults``: the pour and the coffee under each fault at a moderate and a strong level.

A job is one task of one trial at one level: it teaches the task (seed ``S + i + 1000``), runs it
once without faults on seed ``S + i`` (the baseline, whose timing places the faults), then once per
fault on the same seed. The two levels' jobs teach and run the same baseline (trials are
deterministic), so they can run side by side.

Faults are timed on the first ``take(X)`` / ``pour(X)`` of the baseline, so they land at the moments
that matter: the bottle is moved while the arm reaches for it, slips just after the lift or while
carried, the cup is pushed while the bottle comes over it.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ktdsl.atomic_file import atomic_write
from ktdsl.bench.tables import Stat, Table
from ktdsl.bench.trials import RUN_LIMIT, TrialSeeds, workspace
from ktdsl.errors import KtError

FAULTS = ("push", "move", "occlude", "noise", "slip", "shove", "mishear")
LEVELS = ("moderate", "strong")
TASKS = ("pour", "coffee")
VESSEL = "cup"
"""What both tasks pour into."""
TARGET_SUCCESS = 0.9
"""Success under every moderate fault (issue 15)."""
CLEARANCE = 0.12
"""m kept between the moved object's centre and the cup's."""
EXTRA_TIME = 60.0
"""Sim s a faulted run may take beyond its baseline before it is stopped and judged (no run hangs)."""

STRENGTH: dict[str, tuple[float, float]] = {
    "push": (0.04, 0.10),
    "move": (0.06, 0.15),
    "occlude": (3.0, 12.0),
    "noise": (0.005, 0.02),
    "shove": (15.0, 40.0),
    "mishear": (0.2, 0.5),
}
"""Moderate and strong level of each fault: m, m, s, m (σ), N, probability. A slip's level is when it strikes."""


@dataclass(frozen=True)
class FaultJob(TrialSeeds):
    """One task of one trial."""

    trial: int
    unit: str
    """The task: ``pour`` or ``coffee``."""
    seed: int
    level: str = "moderate"
    cache: str | None = None
    """A folder keeping each finished job's measurements: a job found there is not run again."""


    @property
    def cached(self) -> Path | None:
        """Where this job's measurements are kept (its task and seeds name it), if it has a cache."""
        name = f"{self.unit}-{self.level}-run{self.run_seed}-teach{self.teach_seed}.json"
        return None if self.cache is None else Path(self.cache) / name


def fault_jobs(trials: int, seed: int, tasks: Sequence[str] = TASKS, cache: Path | None = None,
               levels: Sequence[str] = LEVELS) -> list[FaultJob]:
    """The jobs of ``trials`` trials of ``tasks`` at ``levels``; with ``cache``, finished ones are kept and re-used."""
    for asked, valid, what in ((tasks, TASKS, "task"), (levels, LEVELS, "level")):
        unknown = set(asked) - set(valid)
        if unknown:
            raise KtError(f"unknown {what}(s) {', '.join(sorted(unknown))}; valid: {', '.join(valid)}")
    where = None if cache is None else str(cache)
    # Moderate first: the targets are on those, so a bench cut short has measured them.
    return [FaultJob(trial, task, seed, level, where)
            for trial in range(trials) for level in LEVELS if level in levels for task in TASKS if task in tasks]


@dataclass(frozen=True)
class Moments:
    """When the baseline took and poured its first ingredient, and where things stood at the start."""

    obj: str
    take_start: float
    grasp: float
    pour_end: float
    positions: Mapping[str, np.ndarray]


def moments(report, positions: Mapping[str, np.ndarray]) -> Moments:
    """The first ``take(X)`` and its ``pour(X)`` of a baseline run."""
    spans = {s.name: s for s in report.subtasks if s.start is not None and s.end is not None}
    take = next((s for name, s in spans.items() if name.startswith("take(")), None)
    if take is None:
        raise KtError(f"the baseline run took nothing; order: {', '.join(report.order)}")
    obj = take.name[len("take("):-1]
    pour = spans.get(f"pour({obj})")
    if pour is None:
        raise KtError(f"the baseline run never poured {obj}; order: {', '.join(report.order)}")
    return Moments(obj, take.start, take.end, pour.end, positions)


def fault_plan(fault: str, level: str, m: Moments) -> tuple[list[str], list[str]]:
    """The fault lines and the timed speech lines (``@T words``) of one condition."""
    strong = level == "strong"
    amount = STRENGTH.get(fault, (0.0, 0.0))[strong]
    reach = m.grasp - m.take_start
    carry = m.pour_end - m.grasp
    obj = m.obj
    away = m.positions[obj][:2] - m.positions[VESSEL][:2]
    away /= max(float(np.linalg.norm(away)), 1e-9)
    if fault == "push":
        # The cup knocked away from the bottle while the bottle is carried towards it.
        dx, dy = amount * away
        return [f"push {VESSEL} by {-dx:.4f} {-dy:.4f} 0 at {m.grasp + 0.15 * carry:.2f}"], []
    if fault == "move":
        # The person sets the bottle down nearer the cup, away from the hand coming from behind it, while
        # the arm reaches for it; 12 cm are left between them.
        gap = float(np.linalg.norm(m.positions[obj][:2] - m.positions[VESSEL][:2]))
        x, y = m.positions[obj][:2] - min(amount, gap - CLEARANCE) * away
        return [f"move {obj} to {x:.4f} {y:.4f} at {m.take_start + 0.45 * reach:.2f}"], []
    if fault == "occlude":
        return [f"occlude {obj} from {m.take_start + 0.3 * reach:.2f} for {amount:g}"], []
    if fault == "noise":
        return [f"noise {obj} {amount:g} from {m.take_start:.2f} for {reach:.2f}"], []
    if fault == "slip":
        # Moderate: just after the lift, a few cm up; strong: carried, well above the table.
        at = m.grasp + (0.6 if not strong else 0.3 * carry)
        return [f"slip at {at:.2f}"], []
    if fault == "shove":
        return [f"shove {amount:g} N from {m.grasp + 0.25 * carry:.2f} for {1.0 if not strong else 2.0:g}"], []
    if fault == "mishear":
        # The person stops the robot and lets it go on twice: in the reach, and as the carry begins.
        stops = (m.take_start + 0.5 * reach, m.grasp + 0.15 * carry)
        speech = [line for stop in stops for line in (f"@{stop:.2f} stop", f"@{stop + 2.0:.2f} repeat")]
        return [f"mishear {amount:g}"], speech
    raise KtError(f"unknown fault {fault!r}; valid: {', '.join(FAULTS)}")


def _outcome(report, baseline_s: float, cap: float) -> dict:
    limits = report.limits
    finished = report.accomplished or report.stalled is not None
    return {
        "success": report.success,
        "sim_s": round(report.sim_time_s, 3),
        "recovery_s": round(report.sim_time_s - baseline_s, 3) if report.success else None,
        "stalled": report.stalled,
        "hung": not finished and report.sim_time_s >= cap - 1e-6,
        "peak_torque_ratio": round(limits.peak_torque_ratio, 4),
        "joint_margin_rad": round(limits.joint_margin_rad, 4),
        "exceeded": limits.exceeded,
        "faults": [f"{f.time:.2f} {f.text}" for f in report.faults],
        "announcements": [a.text for a in report.announcements
                          if a.text.startswith(("I lost", "waiting for", "I see", "I did not"))],
    }


def run_fault_job(job: FaultJob) -> dict:
    """Teach, run the baseline, then every fault at the job's level; JSON-able, sim seconds only.

    With a cache, a job measured before is read back, and a new one is written there once done (so an
    interrupted bench resumes where it stopped, and trials can be added later).
    """
    cached = job.cached
    if cached is not None and cached.is_file():
        return json.loads(cached.read_text(encoding="utf-8"))
    measured = _measure(job)
    if cached is not None:
        cached.parent.mkdir(parents=True, exist_ok=True)
        atomic_write(cached, json.dumps(measured, indent=1) + "\n")
    return measured


def _measure(job: FaultJob) -> dict:
    from ktdsl.robot.manager.execution import run_task
    from ktdsl.robot.manager.teaching import teach_task
    from ktdsl.robot.people.fault_script import parse_faults
    from ktdsl.robot.people.speech_input import SpeechSchedule, parse_lines

    with workspace() as root:
        task = root / f"tasks/{job.unit}.kt"
        library = {"library": root / "tasks/lib/drinks.kt"} if job.unit == "coffee" else {}
        teach_task(task, demo=task.with_suffix(".demo"), seed=job.teach_seed, **library)
        positions: dict[str, np.ndarray] = {}

        def where(session) -> None:
            if not positions:
                positions.update({name: session.world.body_pose(name)[0] for name in session.world.objects})

        baseline = run_task(task, seed=job.run_seed, max_time=RUN_LIMIT, on_step=where)
        cap = min(RUN_LIMIT, baseline.sim_time_s + EXTRA_TIME)
        result: dict = {"baseline": _outcome(baseline, baseline.sim_time_s, RUN_LIMIT), "conditions": {}}
        if not baseline.success:
            return result
        m = moments(baseline, positions)
        for fault in FAULTS:
            lines, speech = fault_plan(fault, job.level, m)
            schedule = SpeechSchedule(parse_lines(speech)[0])
            report = run_task(task, seed=job.run_seed, max_time=cap, speech=schedule,
                              faults=parse_faults("\n".join(lines), f"{fault}-{job.level}"))
            outcome = _outcome(report, baseline.sim_time_s, cap)
            outcome["lines"] = lines + speech
            result["conditions"][f"{fault}/{job.level}"] = outcome
        return result


def fault_tables(done: Mapping[FaultJob, dict], planned: Sequence[FaultJob]) -> dict[str, Table]:
    """One table per task (a row per fault and level), then the summary of the targets."""
    tables: dict[str, Table] = {}
    checks: list[dict] = []
    every: list[dict] = []
    for task in TASKS:
        jobs = [j for j in planned if j.unit == task]
        if not jobs:
            continue
        # One baseline per trial: both levels' jobs ran the same one.
        baselines = [done[j]["baseline"] for j in jobs if j.level == jobs[0].level]
        trials = len(baselines)
        rows, data_rows = [], []
        for name, runs in [("none", baselines)] + [
            (f"{fault}/{level}", [done[j]["conditions"][f"{fault}/{level}"] for j in jobs
                                  if f"{fault}/{level}" in done[j]["conditions"]])
            for fault in FAULTS for level in LEVELS
        ]:
            if not runs:
                continue  # a level not asked for (--levels)
            every.extend(runs)
            row = _row(name, runs)
            data_rows.append(row)
            rows.append((name, _num(row["success"]), _stat(row["recovery_s"]), _num(row["peak_torque_ratio"]),
                         _num(row["joint_margin_deg"], 1), str(row["stalled"]), str(row["hung"])))
            if name.endswith("/moderate"):
                ok = row["success"] is not None and row["success"] >= TARGET_SUCCESS
                checks.append({"what": f"success, {task} under {name}", "target": f">= {TARGET_SUCCESS}",
                               "ours": row["success"], "met": ok})
        tables[task] = Table(
            task, f"{task}: success and recovery under faults ({trials} trial{'s' if trials != 1 else ''})",
            ("fault", "success", "recovery s", "peak τ/τmax", "joint margin °", "stalled", "hung"),
            tuple(rows), {"trials": trials, "rows": data_rows},
            ("recovery s: sim s beyond the same seed's fault-free run, over the successful runs (mean ± std);",
             "peak τ/τmax: the highest commanded joint torque over its limit, any joint, any run;",
             "joint margin: the least distance of any joint to an end of its range; stalled: runs stopped "
             "after 20 s without progress, with a diagnosis; hung: runs that reached their sim-time cap."),
        )
    peak = max((r["peak_torque_ratio"] for r in every), default=None)
    margin = min((r["joint_margin_rad"] for r in every), default=None)
    checks.append({"what": "peak torque over its limit, every run", "target": "<= 1.0",
                   "ours": peak, "met": peak is not None and peak <= 1.0})
    checks.append({"what": "joint range margin, every run, rad", "target": "> 0",
                   "ours": margin, "met": margin is not None and margin > 0.0})
    hung = sum(r["hung"] for r in every)
    checks.append({"what": "runs that hung (reached the sim-time cap)", "target": "0", "ours": hung,
                   "met": hung == 0})
    rows = tuple((c["what"], c["target"], _num(c["ours"]), "yes" if c["met"] else "NO") for c in checks)
    tables["summary"] = Table("summary", "Targets (issue 15)", ("what", "target", "ours", "met"), rows,
                              {"checks": checks})
    return tables


def _row(name: str, runs: Sequence[dict]) -> dict:
    recovery = [r["recovery_s"] for r in runs if r["recovery_s"] is not None]
    stat = Stat.of(recovery)
    return {
        "fault": name,
        "runs": len(runs),
        "success": round(sum(r["success"] for r in runs) / len(runs), 3) if runs else None,
        "recovery_s": None if stat is None else stat.to_json(),
        "peak_torque_ratio": max((r["peak_torque_ratio"] for r in runs), default=None),
        "joint_margin_deg": None if not runs else round(float(np.rad2deg(min(r["joint_margin_rad"] for r in runs))), 2),
        "stalled": sum(r["stalled"] is not None for r in runs),
        "hung": sum(r["hung"] for r in runs),
    }


def _stat(value: dict | None) -> str:
    return "—" if value is None else f"{value['mean']:.1f} ± {value['std']:.1f}"


def _num(value: float | None, digits: int = 2) -> str:
    return "—" if value is None else f"{value:.{digits}f}"
