"""``kt bench sim``: the real-time factor of the whole simulated robot stack on one core, beside physics alone."""

from __future__ import annotations

import json
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from cli.console import fail, stdout
from ktdsl.errors import KtError

DEFAULT_SCENE = Path(__file__).resolve().parents[2] / "scenes" / "kitchen.xml"


class SimFormat(StrEnum):
    text = "text"
    json = "json"


def bench_sim(
    scene: Annotated[Path, typer.Option(help="The MJCF scene.")] = DEFAULT_SCENE,
    seconds: Annotated[float, typer.Option(min=0.01, max=3600.0, help="Sim s to time for each case.")] = 5.0,
    rounds: Annotated[
        int, typer.Option(min=1, max=20, help="Times each case and its replay run; the least CPU time counts.")
    ] = 5,
    output: Annotated[SimFormat, typer.Option("--format", help="text table, or JSON rows.")] = SimFormat.text,
) -> None:
    """Real-time factor of arm + scene + impedance control + perception, and of the same motion's physics alone.

    Times are CPU times of this process (one thread), the least of ``--rounds`` runs of the same motion, so
    other processes' load does not count.
    """
    from ktdsl.bench.sim_bench import bench_sim as run_bench
    from ktdsl.bench.sim_bench import warm_up

    try:
        loading = warm_up(scene)
        results = [run_bench(scene, seconds, particles=p, rounds=rounds) for p in (False, True)]
    except KtError as error:
        raise fail(error) from None
    if output is SimFormat.json:
        rows = [
            {
                "particles": r.particles, "sim_s": round(r.sim_seconds, 4), "steps": r.steps,
                "wall_s": round(r.wall_seconds, 4), "cpu_s": round(r.cpu_seconds, 4),
                "physics_cpu_s": round(r.physics_cpu_seconds, 4), "step_us": round(r.step_us, 2),
                "physics_step_us": round(r.physics_step_us, 2), "real_time": round(r.cpu_real_time_factor, 2),
                "physics_real_time": round(r.physics_real_time_factor, 2), "ratio": round(r.ratio, 4),
            }
            for r in results
        ]
        stdout.print_json(json.dumps({"kernels_load_cpu_s": round(loading, 3), "rounds": rounds, "cases": rows}))
        return
    stdout.print(
        f"{'case':<20}{'sim s':>7}{'µs/step':>9}{'× real time':>13}"
        f"{'physics µs/step':>17}{'physics × real time':>21}{'stack/physics':>15}"
    )
    for r in results:
        case = "with particles" if r.particles else "without particles"
        stdout.print(
            f"{case:<20}{r.sim_seconds:7.2f}{r.step_us:9.1f}{r.cpu_real_time_factor:13.1f}"
            f"{r.physics_step_us:17.1f}{r.physics_real_time_factor:21.1f}{r.ratio:15.3f}"
        )
    stdout.print(
        f"CPU time of this process, the least of {rounds} rounds; physics: the same world replaying the stack's"
        " commands, mj_step alone."
    )
    stdout.print(f"Loading the compiled kernels took {loading:.2f} s CPU before timing (once per process).")
