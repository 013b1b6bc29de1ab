"""``kt bench runtime``: cost of one supervisor tick per concrete behaviour, beside a py_trees Parallel."""

from __future__ import annotations

import json
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Annotated

import numpy as np
import typer

from cli.console import fail
from ktdsl.errors import KtError
from ktdsl.grammar.model import Atom, Child, Compound, Const, Primitive, Schema, StateVar, Term
from ktdsl.grammar.params import Params
from ktdsl.runtime.interface import ControlMode, Event
from ktdsl.runtime.ltm import LTM
from ktdsl.runtime.supervisor import Supervisor

OBJECTS = 50
"""Distinct attention targets in the synthetic scene."""
STEPS_PER_GROUP = 25
"""Subtasks per abstract group, so the tree is four levels deep like a real task."""
KINDS = ("foa", "noa", "grip", "foa")
"""Each subtask is a chain of four segments, as Algorithm 1 would have learned it."""


@dataclass(frozen=True)
class Row:
    """One measured size."""

    behaviours: int
    """Concrete behaviours (segments) in the WM."""
    nodes: int
    """All allocated WM nodes, abstract ones included."""
    ktdsl_us: float
    """Supervisor tick cost, µs per concrete behaviour per tick."""
    py_trees_us: float
    """py_trees Parallel tick cost, µs per behaviour per tick."""


def synthetic_ltm(behaviours: int) -> LTM:
    """A learned task with ``behaviours`` segments: groups of subtasks of four chained segments each."""
    steps = max(1, behaviours // len(KINDS))
    statements: list[Schema | Primitive] = []
    groups: list[Child] = []
    counter = 0
    for g in range(0, steps, STEPS_PER_GROUP):
        subtasks: list[Child] = []
        for i in range(g, min(g + STEPS_PER_GROUP, steps)):
            obj = Atom(name=f"obj{i % OBJECTS}")
            head = Compound(functor=f"step{i}", args=(obj,))
            chain: list[Child] = []
            releaser: Const | StateVar = Const(value=True)
            for kind in KINDS:
                counter += 1
                name = f"{kind}{counter}"
                segment = Compound(functor=name, args=(Atom(name="close") if kind == "grip" else obj,))
                chain.append(Child(behavior=segment, releaser=releaser))
                statements.append(_primitive(kind, segment, obj.name))
                releaser = StateVar(subject=Atom(name=name), attribute="done")
            statements.append(Schema(head=head, children=tuple(chain), post=releaser))
            subtasks.append(Child(behavior=head, releaser=Const(value=True)))
        group = Atom(name=f"group{g // STEPS_PER_GROUP}")
        statements.append(Schema(head=group, children=tuple(subtasks), post=StateVar(
            subject=Atom(name=group.name), attribute="done")))
        groups.append(Child(behavior=group, releaser=Const(value=True)))
    statements.append(Schema(head=Atom(name="bench"), children=tuple(groups),
                             post=StateVar(subject=Atom(name="bench"), attribute="done")))
    return LTM.from_statements(statements, Params(), Atom(name="bench"))


def _primitive(kind: str, head: Term, frame: str) -> Primitive:
    if kind == "grip":
        return Primitive(head=head, motion="gripper", command="close")
    return Primitive(head=head, motion="dmp" if kind == "noa" else "linear", frame=frame, duration=1.0,
                     goal=(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0))


class BenchPort:
    """A robot that replays seeded random distances, one table per tick, and never finishes a segment."""

    def __init__(self, tables: Sequence[Mapping[str, float]]) -> None:
        self.tables = tables
        self.tick = 0
        self.dispatches = 0

    def now(self) -> float:
        return self.tick * 0.002

    def distances(self) -> Mapping[str, float]:
        return self.tables[self.tick % len(self.tables)]

    def poll(self) -> Sequence[Event]:
        return ()

    def set_mode(self, mode: ControlMode) -> None:
        pass

    def dispatch(self, name: str, primitive: Primitive) -> None:
        self.dispatches += 1

    def segment_done(self, name: str) -> bool:
        return False

    def announce(self, text: str) -> None:
        pass


def time_ktdsl(behaviours: int, ticks: int, seed: int) -> tuple[float, int]:
    """µs per concrete behaviour per full supervisor tick, and the WM's node count."""
    rng = np.random.default_rng(seed)
    names = [f"obj{i}" for i in range(OBJECTS)]
    tables = [dict(zip(names, row.tolist(), strict=True)) for row in rng.uniform(0.0, 2.5, (64, OBJECTS))]
    port = BenchPort(tables)
    sup = Supervisor(synthetic_ltm(behaviours), port)
    sup.tick()  # allocation and the start event are not part of a steady tick
    start = time.perf_counter()
    for _ in range(ticks):
        port.tick += 1
        sup.tick()
    elapsed = time.perf_counter() - start
    return elapsed / ticks / behaviours * 1e6, len(sup.wm)


def time_py_trees(behaviours: int, ticks: int) -> float:
    """µs per behaviour per tick of a py_trees Parallel of trivial RUNNING behaviours."""
    import py_trees  # bench-only dependency

    class Running(py_trees.behaviour.Behaviour):
        def update(self) -> py_trees.common.Status:
            return py_trees.common.Status.RUNNING

    root = py_trees.composites.Parallel(
        "bench", policy=py_trees.common.ParallelPolicy.SuccessOnAll(),
        children=[Running(f"b{i}") for i in range(behaviours)],
    )
    root.tick_once()
    start = time.perf_counter()
    for _ in range(ticks):
        root.tick_once()
    return (time.perf_counter() - start) / ticks / behaviours * 1e6


def measure(sizes: Sequence[int], ticks: int, seed: int) -> list[Row]:
    rows = []
    for n in sizes:
        # Fewer ticks at large sizes keep the run short; each still lasts well over the timer resolution.
        count = max(5, ticks * 1000 // max(n, 1000))
        ours, nodes = time_ktdsl(n, count, seed)
        rows.append(Row(n, nodes, round(ours, 4), round(time_py_trees(n, count), 4)))
    return rows


def bench_runtime(
    sizes: Annotated[
        list[int] | None, typer.Option("--size", min=1, max=1_000_000, help="Concrete behaviours; repeat for several.")
    ] = None,
    ticks: Annotated[
        int, typer.Option(min=1, max=100_000, help="Ticks at 1,000 behaviours (scaled down above).")
    ] = 200,
    seed: Annotated[int, typer.Option(min=0, help="Seed of the random distances.")] = 0,
    output: Annotated[str, typer.Option("--format", help="text or json")] = "text",
) -> None:
    """Tick WMs of 100, 1,000 and 10,000 concrete behaviours; print µs per behaviour per tick beside py_trees."""
    if output not in ("text", "json"):
        raise typer.BadParameter("--format must be text or json")
    try:
        import py_trees  # noqa: F401  (the comparison needs it)
    except ImportError:
        raise fail(KtError("kt bench runtime compares with py_trees: pip install -e '.[bench]'")) from None
    rows = measure(sizes or [100, 1000, 10000], ticks, seed)
    if output == "json":
        typer.echo(json.dumps([asdict(r) for r in rows], indent=2))
        return
    typer.echo("tick = distances in, λ/μ/e, releasers and post-conditions, winners out (full Supervisor.tick)")
    typer.echo(f"{'behaviours':>10} {'WM nodes':>9} {'ktdsl µs/b/tick':>16} {'py_trees µs/b/tick':>19} {'ratio':>7}")
    for r in rows:
        ratio = r.py_trees_us / r.ktdsl_us if r.ktdsl_us else float("inf")
        typer.echo(f"{r.behaviours:>10} {r.nodes:>9} {r.ktdsl_us:>16.3f} {r.py_trees_us:>19.3f} {ratio:>6.1f}x")
