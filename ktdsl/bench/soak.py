"""Soak test: many consecutive runs of one taught task in one process, for memory growth and slowdown."""

from __future__ import annotations

import gc
import os
import resource
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ktdsl.bench.trials import workspace
from ktdsl.errors import KtError

WINDOW = 20
"""Runs averaged at each end of the soak (the first and the last ``WINDOW``) to compare them."""
GROWTH_LIMIT = 0.10
"""Largest accepted rise of the mean RSS and of the mean wall time from the first window to the last."""


@dataclass(frozen=True)
class SoakRun:
    """One run of the soak."""

    seed: int
    """The run's seed (placement, noise and the run)."""
    wall_s: float
    """Wall-clock s of the run (teaching excluded); on a shared machine it follows the others' load."""
    cpu_s: float
    """CPU s this process spent on the run: the slowdown figure, as other processes hardly change it."""
    sim_s: float
    """Sim s the run took (``RunReport.sim_time_s``)."""
    rss_mib: float
    """Resident memory of the process after the run and a garbage collection, MiB."""
    success: bool
    """The run's verdict (``RunReport.success``)."""


@dataclass(frozen=True)
class SoakReport:
    """What the soak measured: per run, and the two windows compared."""

    task: str
    """The bundled task, ``tasks/<task>.kt``."""
    max_time: float
    """Sim s after which each run was cut."""
    runs: tuple[SoakRun, ...]
    teach_wall_s: float
    """Wall-clock s of the one teaching before the runs."""

    @property
    def window(self) -> int:
        return min(WINDOW, len(self.runs) // 2)

    def _mean(self, field: str, last: bool) -> float:
        chosen = self.runs[-self.window :] if last else self.runs[: self.window]
        return float(np.mean([getattr(run, field) for run in chosen]))

    @property
    def rss_growth(self) -> float:
        """Relative rise of the mean RSS, first window → last window."""
        return self._mean("rss_mib", True) / self._mean("rss_mib", False) - 1

    @property
    def slowdown(self) -> float:
        """Relative rise of the mean CPU time per run, first window → last window."""
        return self._mean("cpu_s", True) / self._mean("cpu_s", False) - 1

    @property
    def wall_slowdown(self) -> float:
        """The same for wall time (reported; it also measures the machine's other load)."""
        return self._mean("wall_s", True) / self._mean("wall_s", False) - 1

    @property
    def met(self) -> bool:
        return self.rss_growth <= GROWTH_LIMIT and self.slowdown <= GROWTH_LIMIT

    def to_json(self) -> dict:
        return {
            "task": self.task,
            "runs": len(self.runs),
            "max_time_s": self.max_time,
            "window": self.window,
            "teach_wall_s": round(self.teach_wall_s, 2),
            **{
                end: {field: round(self._mean(field, last), 3) for field in ("wall_s", "cpu_s", "rss_mib")}
                for end, last in (("first", False), ("last", True))
            },
            "rss_growth": round(self.rss_growth, 4),
            "slowdown": round(self.slowdown, 4),
            "wall_slowdown": round(self.wall_slowdown, 4),
            "limit": GROWTH_LIMIT,
            "met": self.met,
            "successes": sum(run.success for run in self.runs),
            "per_run": [
                {"seed": r.seed, "wall_s": round(r.wall_s, 3), "cpu_s": round(r.cpu_s, 3), "sim_s": round(r.sim_s, 2),
                 "rss_mib": round(r.rss_mib, 1), "success": r.success}
                for r in self.runs
            ],
        }


def resident_mib() -> float:
    """The process's current resident set size, MiB (Linux /proc; elsewhere the peak, which only grows)."""
    try:
        pages = int(Path("/proc/self/statm").read_text().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 2**20
    except (OSError, ValueError, IndexError):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def soak(
    runs: int,
    *,
    task: str = "pour",
    seed: int = 0,
    max_time: float = 600.0,
    on_run: Callable[[int, SoakRun], None] | None = None,
) -> SoakReport:
    """Teach ``tasks/<task>.kt`` once in a scratch copy, then run it ``runs`` times (seeds ``seed``, ``seed+1``, …).

    ``max_time``: sim s after which each run is cut (and judged as it stands); every run then
    simulates about as long, which keeps the wall times of different seeds comparable.
    """
    from ktdsl.robot.manager.execution import run_task
    from ktdsl.robot.manager.teaching import teach_task

    if runs < 2:
        raise KtError(f"a soak needs at least 2 runs to compare its first and last ones, got {runs}")
    with workspace() as root:
        path = root / "tasks" / f"{task}.kt"
        demo = path.with_suffix(".demo")
        if not path.is_file() or not demo.is_file():
            names = sorted(p.stem for p in (root / "tasks").glob("*.kt") if p.with_suffix(".demo").is_file())
            raise KtError(f"no bundled task '{task}' with a demonstration; valid: {', '.join(names)}")
        start = time.perf_counter()
        teach_task(path, demo=demo, seed=seed)
        teach_wall = time.perf_counter() - start
        done: list[SoakRun] = []
        for index in range(runs):
            run_seed = seed + index
            start, cpu_start = time.perf_counter(), time.process_time()
            report = run_task(path, seed=run_seed, max_time=max_time)
            wall, cpu = time.perf_counter() - start, time.process_time() - cpu_start
            # Collect first, so the figure is what the run kept, not garbage awaiting a collection.
            gc.collect()
            done.append(SoakRun(run_seed, wall, cpu, report.sim_time_s, resident_mib(), report.success))
            if on_run is not None:
                on_run(index, done[-1])
    return SoakReport(task, max_time, tuple(done), teach_wall)
