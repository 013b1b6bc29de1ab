"""Runs the trials' jobs serially, in worker processes or as Ray tasks, and gathers them in trial order."""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from enum import StrEnum

from ktdsl.bench.trials import EXPERIMENTS, Job, heaviest_first, run_job


class Backend(StrEnum):
    """Where the jobs run."""

    local = "local"
    """``--jobs`` worker processes on this machine (one: in this process)."""
    ray = "ray"
    """Ray tasks, on a local Ray instance of ``--jobs`` CPUs or on the cluster at ``--address``."""


@dataclass(frozen=True)
class Workers:
    """Where the jobs run and how many at once."""

    jobs: int = 1
    """Worker processes, or the CPUs of a local Ray instance."""
    backend: Backend = Backend.local
    address: str | None = None
    """A Ray cluster's address (``ray start --head`` prints it); None starts a local instance."""
    ship_code: bool = False
    """Upload this checkout to the Ray cluster as the tasks' working directory."""


def run_jobs(
    planned: Sequence[Job],
    workers: Workers = Workers(),
    on_done: Callable[[Job], None] | None = None,
    work: Callable[[Hashable], dict] = run_job,
) -> dict[Job, dict]:
    """Each job's measurements; ``on_done`` is called as each one returns, in whatever order they finish.

    ``work`` measures one job (a module-level function, so worker processes and Ray can ship it); the
    paper's trials by default, ``kt bench faults`` gives its own.
    """
    report = on_done if on_done is not None else (lambda job: None)
    if workers.backend is Backend.ray:
        from ktdsl.bench.ray_tasks import run_on_ray

        return run_on_ray(heaviest_first(planned), workers.jobs, workers.address, report, workers.ship_code, work)
    done: dict[Job, dict] = {}
    if workers.jobs <= 1:
        for job in planned:
            done[job] = work(job)
            report(job)
        return done
    with ProcessPoolExecutor(max_workers=workers.jobs) as pool:
        futures = {pool.submit(work, job): job for job in heaviest_first(planned)}
        for future in as_completed(futures):
            job = futures[future]
            done[job] = future.result()
            report(job)
    return done


def merge(planned: Sequence[Job], done: dict[Job, dict]) -> dict[str, list[dict]]:
    """Experiment → one measurement dict per trial (trial order), whatever order the jobs finished in.

    Each job is seeded on its own and runs in its own copy of the assets, so where or when it ran
    changes nothing; the units of one trial are merged in plan order.
    """
    merged: dict[int, dict[str, dict]] = {}
    for job in planned:
        for experiment, measured in done[job].items():
            merged.setdefault(job.trial, {}).setdefault(experiment, {}).update(measured)
    return {
        experiment: [merged[trial][experiment] for trial in sorted(merged) if experiment in merged[trial]]
        for experiment in EXPERIMENTS
        if any(experiment in per_trial for per_trial in merged.values())
    }

