"""Where ``kt bench`` jobs run (``--jobs``, ``--backend``, ``--address``, ``--ship-code``) and the bar counting them."""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence
from typing import Annotated

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from cli.console import stderr
from ktdsl.bench.runner import Backend, Workers, run_jobs
from ktdsl.bench.trials import Job, run_job

JobsOption = Annotated[
    int, typer.Option(min=1, help="Worker processes, or a local Ray instance's CPUs; results are the same for any.")
]
BackendOption = Annotated[
    Backend, typer.Option(help="local: worker processes here; ray: one Ray task per job (needs the `cluster` extra).")
]
AddressOption = Annotated[
    str | None,
    typer.Option(help="With --backend ray: the cluster `ray start --head` started (HOST:6379); else a local instance."),
]
ShipCodeOption = Annotated[
    bool,
    typer.Option(help="With --backend ray: upload this checkout to the nodes (Ray runtime_env working_dir)."),
]


def workers_of(jobs: int, backend: Backend, address: str | None, ship_code: bool) -> Workers:
    """The options as one value; a Ray-only option without ``--backend ray`` is a usage error."""
    if backend is Backend.local and (address is not None or ship_code):
        raise typer.BadParameter("--address and --ship-code need --backend ray", param_hint="--backend")
    return Workers(jobs, backend, address, ship_code)


def run_counted(planned: Sequence[Job], workers: Workers,
                work: Callable[[Hashable], dict] = run_job) -> dict[Job, dict]:
    """Run ``planned`` with a progress bar on stderr that advances as each job returns (``work`` measures one)."""
    where = f"{workers.jobs} worker(s)" if workers.backend is Backend.local else (
        f"Ray at {workers.address}" if workers.address else f"local Ray, {workers.jobs} CPU(s)")
    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=stderr, transient=False) as progress:
        bar = progress.add_task(f"{len(planned)} job(s), {where}", total=len(planned))

        def finished(job: Job) -> None:
            progress.update(bar, advance=1, description=f"trial {job.trial} {job.unit} done")

        return run_jobs(planned, workers, finished, work)
