"""``kt bench``: the benchmark command group, one module per benchmark, each printing numbers."""

from __future__ import annotations

import typer

from cli.bench.faults import bench_faults
from cli.bench.paper import bench_paper
from cli.bench.parse import bench_parse
from cli.bench.perf import bench_perf
from cli.bench.runtime import bench_runtime
from cli.bench.sim import bench_sim
from cli.bench.soak import bench_soak
from cli.bench.sweep import bench_sweep

app = typer.Typer(help="Benchmarks that print numbers.", no_args_is_help=True)
app.command("parse")(bench_parse)
app.command("runtime")(bench_runtime)
app.command("sim")(bench_sim)
app.command("paper")(bench_paper)
app.command("sweep")(bench_sweep)
app.command("perf")(bench_perf)
app.command("soak")(bench_soak)
app.command("faults")(bench_faults)
