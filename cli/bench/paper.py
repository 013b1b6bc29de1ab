"""``kt bench paper``: the paper's experiments (Sect. 5) re-run in simulation, ours beside its figures."""

from __future__ import annotations

import json
import time
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from cli.bench.jobs import AddressOption, BackendOption, JobsOption, ShipCodeOption, run_counted, workers_of
from cli.console import fail, stderr, stdout
from cli.robots.option import RobotOption
from ktdsl.bench.runner import Backend
from ktdsl.errors import KtError


class PaperFormat(StrEnum):
    md = "md"
    json = "json"


def bench_paper(
    trials: Annotated[int, typer.Option(min=1, help="Trials per experiment.")] = 10,
    seed: Annotated[
        int, typer.Option(min=0, help="Trial i executes at seed S+i (placement) and is taught at S+i+1000.")
    ] = 0,
    jobs: JobsOption = 1,
    output: Annotated[PaperFormat, typer.Option("--format", help="md tables, or one JSON object.")] = PaperFormat.md,
    out: Annotated[Path | None, typer.Option(help="Also write each table here as NAME.md and NAME.json.")] = None,
    only: Annotated[
        str | None,
        typer.Option(help="Comma-separated experiments: pouring, coffee, cooperative, closed_bottle, tea."),
    ] = None,
    backend: BackendOption = Backend.local,
    address: AddressOption = None,
    ship_code: ShipCodeOption = False,
    robot: RobotOption = None,
) -> None:
    """Teach and run pouring, coffee, cooperative coffee, the closed bottle and tea; print the paper's tables."""
    from ktdsl.bench.runner import merge
    from ktdsl.bench.tables import build_tables
    from ktdsl.bench.trials import EXPERIMENTS, jobs_for

    workers = workers_of(jobs, backend, address, ship_code)
    experiments = EXPERIMENTS if only is None else tuple(e.strip() for e in only.split(",") if e.strip())
    try:
        planned = jobs_for(trials, seed, frozenset(experiments), robot=robot)
        started = time.perf_counter()
        results = merge(planned, run_counted(planned, workers))
    except KtError as error:
        raise fail(error) from None
    tables = build_tables(results)
    stderr.print(f"{len(planned)} jobs in {time.perf_counter() - started:.0f} s wall")
    document = {
        "trials": trials,
        "seed": seed,
        "experiments": [e for e in EXPERIMENTS if e in results],
        "tables": {name: table.to_json() for name, table in tables.items()},
        "measurements": results,
    }
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        for name, table in tables.items():
            (out / f"{name}.md").write_text(table.markdown(), encoding="utf-8")
            (out / f"{name}.json").write_text(json.dumps(table.to_json(), indent=2) + "\n", encoding="utf-8")
        (out / "measurements.json").write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    if output is PaperFormat.json:
        stdout.print(json.dumps(document, indent=2))
    else:
        stdout.print("\n".join(table.markdown() for table in tables.values()))
