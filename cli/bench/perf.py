"""``kt bench perf``: the performance figures of the other benches (sim, supervisor, parse, DMP) in one table."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Annotated

import typer

from cli.bench.parse import generate_ltm
from cli.bench.runtime import measure
from cli.bench.sim import DEFAULT_SCENE
from cli.console import fail, stdout
from ktdsl.errors import KtError


def _best(fn, repeats: int) -> tuple[float, object]:
    best, result = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - start)
    return best, result


def bench_perf(
    seconds: Annotated[float, typer.Option(min=0.01, max=3600.0, help="Sim s timed for each simulation case.")] = 3.0,
    behaviours: Annotated[int, typer.Option(min=1, help="Concrete behaviours in the supervisor bench.")] = 1000,
    schemas: Annotated[int, typer.Option(min=1, help="Schemas in the parse/format bench.")] = 10_000,
    seed: Annotated[int, typer.Option(min=0, help="Seed of the supervisor's distances and the DMP segment.")] = 0,
    output: Annotated[str, typer.Option("--format", help="md or json")] = "md",
    out: Annotated[Path | None, typer.Option(help="Also write the table here as perf.md and perf.json.")] = None,
) -> None:
    """Sim real-time factor, supervisor µs per behaviour per tick, parse/format rate, DMP vs movement_primitives."""
    from ktdsl.bench.dmp_bench import bench_dmp
    from ktdsl.bench.sim_bench import bench_sim
    from ktdsl.bench.tables import Table
    from ktdsl.grammar.formatter import format_file
    from ktdsl.grammar.parser import parse_text

    if output not in ("md", "json"):
        raise typer.BadParameter("--format must be md or json")
    try:
        sims = [bench_sim(DEFAULT_SCENE, seconds, particles=p, seed=seed) for p in (False, True)]
        dmp = {r.library: r for r in bench_dmp(seed=seed)}
    except KtError as error:
        raise fail(error) from None
    supervisor = measure([behaviours], 200, seed)[0]
    text = generate_ltm(schemas)
    parse_s, parsed = _best(lambda: parse_text(text, "<bench>"), 3)
    format_s, _ = _best(lambda: format_file(parsed), 3)
    ours, theirs = dmp["ktdsl"], dmp["movement_primitives"]
    ours_ms, theirs_ms = 1e3 * (ours.fit_s + ours.rollout_s), 1e3 * (theirs.fit_s + theirs.rollout_s)
    # (what, ktdsl, reference, ours / reference, unit); reference is None where there is nothing to compare.
    rows: list[tuple[str, float, float | None, str]] = [
        ("simulation, no particles (one core)", sims[0].real_time_factor, None, "× real time"),
        ("simulation, with particles (one core)", sims[1].real_time_factor, None, "× real time"),
        ("simulation with particles: stack / physics alone (CPU)", sims[1].ratio, None, "ratio"),
        (f"supervisor tick, {behaviours} behaviours (vs py_trees Parallel)", supervisor.ktdsl_us,
         supervisor.py_trees_us, "µs / behaviour / tick"),
        (f"parse, {schemas} schemas", schemas / parse_s, None, "schemas / s"),
        (f"format, {schemas} schemas", schemas / format_s, None, "schemas / s"),
        ("DMP fit + rollout, one segment (vs movement_primitives)", ours_ms, theirs_ms, "ms"),
        ("DMP position RMS to the demonstration", ours.position_rms_mm, theirs.position_rms_mm, "mm"),
        ("DMP orientation RMS to the demonstration", ours.angle_rms_deg, theirs.angle_rms_deg, "deg"),
    ]
    table = Table(
        "perf", "Performance (wall time on this machine)", ("what", "ktdsl", "reference", "ratio", "unit"),
        tuple((w, f"{v:,.3f}", "—" if r is None else f"{r:,.3f}", "—" if not r else f"{v / r:.2f}", u)
              for w, v, r, u in rows),
        {"rows": [{"what": w, "ktdsl": round(v, 4), "reference": None if r is None else round(r, 4),
                   "ratio": None if not r else round(v / r, 3), "unit": u} for w, v, r, u in rows]},
        ("ratio = ktdsl / reference: below 1 is faster (or more accurate) than the reference.",),
    )
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "perf.md").write_text(table.markdown(), encoding="utf-8")
        (out / "perf.json").write_text(json.dumps(table.to_json(), indent=2) + "\n", encoding="utf-8")
    stdout.print(json.dumps(table.to_json(), indent=2) if output == "json" else table.markdown())
