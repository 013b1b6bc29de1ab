"""``kt scene``: build a task's (or a scene file's) world under a seed, list its objects, render a picture."""

from __future__ import annotations

import json
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from cli.console import stderr
from cli.robots.option import RobotOption
from ktdsl.errors import KtError, LocatedError


class OutputFormat(StrEnum):
    """How ``kt scene`` prints the objects it found."""

    text = "text"
    json = "json"


def scene_path(file: Path) -> Path:
    """The scene of ``file``: the file itself if it is MJCF, else the ``scene`` line of the task program."""
    if file.suffix == ".xml":
        return file
    from ktdsl.grammar.program import load_program

    program = load_program(file)
    if program.scene is None:
        raise KtError(f'{file} has no scene line (scene "scenes/kitchen.xml".)')
    return program.scene


def file_robot(file: Path) -> str | None:
    """The ``robot "NAME".`` line of a task file (``None`` for a scene file or a task without one)."""
    if file.suffix == ".xml":
        return None
    from ktdsl.grammar.program import load_program

    return load_program(file).robot


def scene(
    file: Annotated[Path, typer.Argument(help="A task file (.kt, its scene line is used) or a scene (.xml).")],
    png: Annotated[Path | None, typer.Option("--png", help="Write a picture of the settled scene here.")] = None,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of the object placement.")] = 0,
    width: Annotated[int, typer.Option("--width", min=16, max=4096, help="Picture width, px.")] = 640,
    height: Annotated[int, typer.Option("--height", min=16, max=4096, help="Picture height, px.")] = 480,
    camera: Annotated[str, typer.Option("--camera", help="A camera of the scene file.")] = "overview",
    particles: Annotated[bool, typer.Option("--particles/--no-particles", help="Fill the containers.")] = True,
    output: Annotated[OutputFormat, typer.Option("--format", help="How to print the objects.")] = OutputFormat.text,
    robot: RobotOption = None,
) -> None:
    """Build the world of FILE under --seed, print where each object stands, and render it with --png."""
    # Imported here so `kt --help` and the language commands do not pay for MuJoCo and a GL context.
    from ktdsl.robot.arms.catalogue import robot_profile
    from ktdsl.robot.sim.render import render_png
    from ktdsl.robot.sim.world import build_world

    try:
        arm = robot_profile(robot or file_robot(file))
        world = build_world(scene_path(file), seed=seed, particles=particles, robot=arm)
        if png is not None:
            render_png(world, png, width=width, height=height, camera=camera)
    except KtError as error:
        stderr.print(error.render() if isinstance(error, LocatedError) else f"error: {error}")
        raise typer.Exit(1) from None
    except OSError as error:
        stderr.print(f"error: cannot write {png}: {error.strerror}")
        raise typer.Exit(1) from None
    rows = []
    for name in world.objects:
        pos, quat = world.body_pose(name)
        rows.append(
            {"name": name, "pos": [round(float(v), 4) for v in pos], "quat": [round(float(v), 4) for v in quat]}
        )
    if output is OutputFormat.json:
        document = {"scene": str(world.scene_path), "seed": seed, "robot": world.robot.name, "objects": rows,
                    "png": str(png) if png else None}
        typer.echo(json.dumps(document, indent=2))
        return
    typer.echo(f"{world.scene_path} (seed {seed})")
    for row in rows:
        x, y, z = row["pos"]
        typer.echo(f"  {row['name']:<8} x {x:+.3f}  y {y:+.3f}  z {z:+.3f}")
    if png is not None:
        typer.echo(f"wrote {png} ({width}x{height})")


def register(app: typer.Typer) -> None:
    """Adds ``kt scene`` to the ``kt`` app."""
    app.command("scene")(scene)
