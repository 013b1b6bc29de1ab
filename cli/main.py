"""The ``kt`` entry point: one Typer app; each command group lives in its own module."""

from __future__ import annotations

import os

import typer

from cli import bench, grammar_cmds, scene_cmd, seed_cmd
from cli.diff_cmd import diff
from cli.robots import list_cmd as robots_cmd
from cli.run_cmd import run
from cli.studio_cmd import studio
from cli.teach_cmd import teach
from ktdsl.blas_threads import use_one_blas_thread

MUJOCO_GL_VALUES = ("", "egl", "osmesa", "glfw", "glx", "disable", "disabled", "off", "false", "0",
                    "enable", "enabled", "on", "true", "1")
"""What mujoco accepts in MUJOCO_GL on Linux; anything else makes ``import mujoco`` raise."""

app = typer.Typer(
    name="kt",
    help="Teach a robot structured tasks by one kinesthetic demonstration, then run them.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

app.add_typer(bench.app, name="bench")
app.add_typer(seed_cmd.import_app, name="import")
app.add_typer(seed_cmd.export_app, name="export")
grammar_cmds.register(app)
scene_cmd.register(app)
robots_cmd.register(app)
app.command()(teach)
app.command()(run)
app.command()(diff)
app.command()(studio)


@app.callback()
def main() -> None:
    """Teach a robot structured tasks by one kinesthetic demonstration, then run them."""
    backend = os.environ.get("MUJOCO_GL", "")
    if backend.lower().strip() not in MUJOCO_GL_VALUES:
        raise typer.BadParameter(f"MUJOCO_GL={backend!r} is not a GL backend mujoco knows: egl, osmesa, glfw or glx")
    use_one_blas_thread()


if __name__ == "__main__":
    app()
