"""``kt bench parse``: parse throughput of a generated long-term memory of N schemas, against Lark alone."""

from __future__ import annotations

import json
import statistics
import time
from collections.abc import Callable
from typing import Annotated

import typer

from ktdsl.grammar.parser import GRAMMAR, parse_text


def generate_ltm(schemas: int) -> str:
    """A deterministic LTM: each schema decomposes into two children, like add(Obj) of the paper."""
    lines = [
        f"schema(task{i}(Obj), [(take{i}(Obj), hand.free), (pour{i}(Obj), Obj.taken & ~cup.full)], Obj.used)."
        for i in range(schemas)
    ]
    return "\n".join(lines) + "\n"


def lark_alone() -> Callable[[str], object]:
    """The baseline: the same grammar through Lark as it comes (LALR, its contextual lexer, a parse
    tree, garbage collector on), with no model, no positions and no comments kept."""
    from lark import Lark

    return Lark(GRAMMAR.read_text(), parser="lalr", lexer="contextual", maybe_placeholders=False).parse


def _timed(parse: Callable[[str], object], text: str) -> tuple[float, float, object]:
    start, cpu_start = time.perf_counter(), time.process_time()
    result = parse(text)
    return time.perf_counter() - start, time.process_time() - cpu_start, result


def bench_parse(
    schemas: Annotated[
        int, typer.Option("--schemas", min=1, max=1_000_000, help="Number of schemas to generate.")
    ] = 10_000,
    repeat: Annotated[int, typer.Option("--repeat", min=1, max=100, help="Timed parses of each parser.")] = 5,
    output: Annotated[str, typer.Option("--format", help="text or json")] = "text",
) -> None:
    """Generate an LTM of N schemas in memory, parse it into the model and with Lark alone; print CPU
    seconds (min and median), schemas/s and their ratio."""
    if output not in ("text", "json"):
        raise typer.BadParameter("--format must be text or json")
    text = generate_ltm(schemas)
    baseline = lark_alone()
    runs: dict[str, list[tuple[float, float]]] = {"ktdsl": [], "lark": []}
    for _ in range(repeat):
        # Alternated so that both see the same load; each result is dropped before the next parse so
        # that freeing it is not charged to the next one.
        wall, cpu, parsed = _timed(lambda source: parse_text(source, "<bench>"), text)
        if len(parsed.statements) != schemas:
            raise typer.Exit(1)
        del parsed
        runs["ktdsl"].append((wall, cpu))
        wall, cpu, tree = _timed(baseline, text)
        del tree
        runs["lark"].append((wall, cpu))
    figures = {
        name: {
            "cpu_min_s": min(cpu for _, cpu in samples),
            "cpu_median_s": statistics.median(cpu for _, cpu in samples),
            "wall_min_s": min(wall for wall, _ in samples),
        }
        for name, samples in runs.items()
    }
    ratio = figures["ktdsl"]["cpu_min_s"] / figures["lark"]["cpu_min_s"]
    if output == "json":
        typer.echo(json.dumps({"schemas": schemas, "bytes": len(text), "repeats": repeat, **figures,
                               "ratio_cpu_min": ratio}, indent=2))
        return
    typer.echo(f"schemas: {schemas}  bytes: {len(text)}  repeats: {repeat}  (CPU time of this process)")
    labels = {"ktdsl": "ktdsl, model", "lark": "Lark alone, parse tree"}
    for name, figure in figures.items():
        typer.echo(
            f"{labels[name]:<24} cpu min {figure['cpu_min_s']:.3f} s  median {figure['cpu_median_s']:.3f} s"
            f"  ({schemas / figure['cpu_min_s']:,.0f} schemas/s)  wall min {figure['wall_min_s']:.3f} s"
        )
    typer.echo(f"ratio ktdsl / Lark alone (cpu min): {ratio:.2f}  (below 1: the model costs less than Lark's tree)")
