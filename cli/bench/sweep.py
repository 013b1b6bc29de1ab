"""``kt bench sweep``: the bench's trials at every combination of param values; a table, a CSV and a plot."""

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


class SweepFormat(StrEnum):
    text = "text"
    json = "json"


def bench_sweep(
    param: Annotated[
        list[str],
        typer.Option(help="NAME=V1,V2,... to sweep (repeat for more names): speed, or any task-file param."),
    ],
    only: Annotated[
        str | None,
        typer.Option(help="Comma-separated experiments: pouring, coffee, cooperative, closed_bottle, tea."),
    ] = None,
    trials: Annotated[int, typer.Option(min=1, help="Trials per combination (the same seeds at every one).")] = 5,
    seed: Annotated[int, typer.Option(min=0, help="Trial i executes at seed S+i and is taught at S+i+1000.")] = 0,
    jobs: JobsOption = 1,
    backend: BackendOption = Backend.local,
    address: AddressOption = None,
    ship_code: ShipCodeOption = False,
    output: Annotated[SweepFormat, typer.Option("--format", help="A text table, or one JSON object.")] = (
        SweepFormat.text),
    out: Annotated[Path, typer.Option(help="Folder for sweep.md, sweep.json, sweep.csv and sweep.png.")] = Path(
        "sweep"),
) -> None:
    """Teach and run the experiments at every combination of the --param values; success and time per point."""
    from ktdsl.bench import sweep
    from ktdsl.bench.trials import EXPERIMENTS

    workers = workers_of(jobs, backend, address, ship_code)
    experiments = EXPERIMENTS if only is None else tuple(e.strip() for e in only.split(",") if e.strip())
    try:
        axes = [sweep.parse_axis(text) for text in param]
        points = sweep.points_of(axes)
    except KtError as error:
        raise typer.BadParameter(str(error), param_hint="--param") from None
    try:
        plan = [(point, sweep.jobs_at(point, trials, seed, frozenset(experiments))) for point in points]
    except KtError as error:
        raise typer.BadParameter(str(error), param_hint="--only") from None
    try:
        started = time.perf_counter()
        done = run_counted([job for _, jobs_of_point in plan for job in jobs_of_point], workers)
        result = sweep.gather(axes, trials, seed, plan, done)
        written = sweep.write_outputs(result, out)
    except KtError as error:
        raise fail(error) from None
    stderr.print(f"{len(plan)} point(s), {len(done)} jobs in {time.perf_counter() - started:.0f} s wall; wrote "
                 + ", ".join(str(path) for path in written))
    if output is SweepFormat.json:
        stdout.print(json.dumps(result.to_json(), indent=2))
    else:
        stdout.print(result.table().markdown(), end="")
