"""``kt bench faults``: the pour and the coffee under injected faults; success, recovery time and the arm's limits."""

from __future__ import annotations

import json
import time
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from cli.bench.jobs import AddressOption, BackendOption, JobsOption, ShipCodeOption, run_counted, workers_of
from cli.console import fail, stderr, stdout
from ktdsl.bench.runner import Backend
from ktdsl.errors import KtError


class FaultsFormat(StrEnum):
    md = "md"
    json = "json"


def bench_faults(
    trials: Annotated[int, typer.Option(min=1, help="Trials per task; each runs every fault at both levels.")] = 10,
    seed: Annotated[int, typer.Option(min=0, help="Trial i runs at seed S+i and is taught at S+i+1000.")] = 0,
    jobs: JobsOption = 1,
    output: Annotated[FaultsFormat, typer.Option("--format", help="md tables, or one JSON object.")] = FaultsFormat.md,
    out: Annotated[Path | None, typer.Option(help="Also write each table as NAME.md and NAME.json here.")] = None,
    only: Annotated[str | None, typer.Option(help="Comma-separated tasks: pour, coffee.")] = None,
    levels: Annotated[
        str, typer.Option(help="Comma-separated levels: moderate (the targets), strong.")
    ] = "moderate,strong",
    cache: Annotated[
        Path | None, typer.Option(help="Keep each finished job here and re-use it (resume, or add trials later).")
    ] = None,
    backend: BackendOption = Backend.local,
    address: AddressOption = None,
    ship_code: ShipCodeOption = False,
) -> None:
    """Teach pour and coffee, run each without faults, then under every fault at a moderate and a strong level."""
    from ktdsl.atomic_file import atomic_write
    from ktdsl.bench.faults_bench import TASKS, fault_jobs, fault_tables, run_fault_job

    def listed(text: str) -> tuple[str, ...]:
        return tuple(part.strip() for part in text.split(",") if part.strip())


    workers = workers_of(jobs, backend, address, ship_code)
    tasks = TASKS if only is None else listed(only)
    try:
        planned = fault_jobs(trials, seed, tasks, cache, listed(levels))
        started = time.perf_counter()
        done = run_counted(planned, workers, run_fault_job)
    except KtError as error:
        raise fail(error) from None
    stderr.print(f"{len(planned)} jobs in {time.perf_counter() - started:.0f} s wall")
    tables = fault_tables(done, planned)
    measurements = {f"{job.unit}/{job.trial}": done[job] for job in planned}
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        for name, table in tables.items():
            atomic_write(out / f"{name}.md", table.markdown())
            atomic_write(out / f"{name}.json", json.dumps(table.to_json(), indent=2) + "\n")
        atomic_write(out / "measurements.json", json.dumps(measurements, indent=2) + "\n")
    if output is FaultsFormat.json:
        document = {"trials": trials, "seed": seed, "tables": {n: t.to_json() for n, t in tables.items()},
                    "measurements": measurements}
        stdout.print(json.dumps(document, indent=2))
    else:
        stdout.print("\n".join(table.markdown() for table in tables.values()))
    summary = tables["summary"].data["checks"]
    raise typer.Exit(0 if all(check["met"] for check in summary) else 3)
