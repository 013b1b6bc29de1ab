"""``kt bench soak``: many consecutive runs in one process; memory growth and slowdown, first runs vs last."""

from __future__ import annotations

import json
from enum import StrEnum
from typing import Annotated

import typer

from cli.console import fail, stderr, stdout
from ktdsl.errors import KtError


class SoakFormat(StrEnum):
    text = "text"
    json = "json"


def bench_soak(
    runs: Annotated[int, typer.Option(min=2, help="Consecutive runs after the one teaching.")] = 200,
    task: Annotated[str, typer.Option(help="A bundled task with a demonstration (tasks/<task>.kt).")] = "pour",
    seed: Annotated[int, typer.Option(min=0, help="Teaching seed and the first run's seed (run i uses seed + i).")] = 0,
    max_time: Annotated[
        float, typer.Option(min=0.5, help="Sim s after which each run is cut and judged as it stands.")
    ] = 600.0,
    output: Annotated[SoakFormat, typer.Option("--format", help="text, or one JSON object.")] = SoakFormat.text,
) -> None:
    """Teach TASK once in a scratch copy, run it RUNS times in this process; compare the first 20 runs with the last 20.

    Exits 3 when the mean RSS or the mean CPU time per run grew by more than 10% (wall time is
    printed too, but on a shared machine it mostly measures the other processes).
    """
    from ktdsl.bench.soak import GROWTH_LIMIT, soak

    def progress(index: int, run) -> None:
        stderr.print(f"run {index + 1:>4}/{runs}  seed {run.seed:>4}  {run.wall_s:6.2f} s wall  "
                     f"{run.cpu_s:6.2f} s cpu  {run.sim_s:6.1f} s sim  {run.rss_mib:7.1f} MiB  "
                     f"{'ok' if run.success else 'FAILED'}")

    try:
        report = soak(runs, task=task, seed=seed, max_time=max_time, on_run=progress)
    except KtError as error:
        raise fail(error) from None
    summary = report.to_json()
    if output is SoakFormat.json:
        stdout.print(json.dumps(summary, indent=2))
    else:
        first, last, window = summary["first"], summary["last"], summary["window"]
        stdout.print(f"soak: {summary['runs']} runs of {task} (max {max_time:g} sim s each), "
                     f"{summary['successes']} succeeded; teaching took {summary['teach_wall_s']:.1f} s")
        stdout.print(f"{'':<22}{'CPU s / run':>13}{'wall s / run':>14}{'RSS MiB':>10}")
        for name, end in ((f"first {window} runs", first), (f"last {window} runs", last)):
            stdout.print(f"{name:<22}{end['cpu_s']:13.3f}{end['wall_s']:14.3f}{end['rss_mib']:10.1f}")
        stdout.print(f"{'growth':<22}{summary['slowdown']:13.1%}{summary['wall_slowdown']:14.1%}"
                     f"{summary['rss_growth']:10.1%}   (limit {GROWTH_LIMIT:.0%} on CPU time and RSS: "
                     f"{'met' if report.met else 'NOT met'})")
    raise typer.Exit(0 if report.met else 3)
