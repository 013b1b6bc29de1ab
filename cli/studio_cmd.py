"""``kt studio``: a thin wrapper over :class:`ktdsl.studio.server.StudioPage`."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from cli.console import fail, stdout
from cli.robots.option import RobotOption
from ktdsl.errors import KtError


class StudioMode(StrEnum):
    teach = "teach"
    run = "run"


def studio(
    file: Annotated[Path, typer.Argument(help="The task file (.kt) to teach or run.")],
    seed: Annotated[int, typer.Option(min=0, help="Fixes object placement.")] = 0,
    port: Annotated[int, typer.Option(help="The page's TCP port (the next free one if it is taken).")] = 8080,
    host: Annotated[str, typer.Option(help="The address to serve on; 0.0.0.0 opens the page to the network.")] = (
        "127.0.0.1"
    ),
    mode: Annotated[
        StudioMode, typer.Option(help="Start by teaching (like `kt teach`) or running (like `kt run`).")
    ] = StudioMode.teach,
    scenario: Annotated[
        Path | None, typer.Option(help="What the person does and says during a run (scenarios/*.scn).")
    ] = None,
    robot: RobotOption = None,
) -> None:
    """Serve FILE's robot on a web page: drag the arm by its handle, speak by buttons, watch the working memory."""
    from ktdsl.grammar.checker import load_valid_program
    from ktdsl.robot.people.fault_script import load_scenario
    from ktdsl.studio.live_session import Job
    from ktdsl.studio.server import StudioPage

    if not 0 < port < 65536:
        raise typer.BadParameter(f"--port {port} is not a TCP port (1-65535)")
    if not file.is_file():
        raise fail(KtError(f"{file}: no such task file"))
    try:
        # Checked here, so a bad file or scenario fails the command rather than the page.
        program = load_valid_program(file)
        if program.task is None or program.scene is None:
            raise KtError(f"{file}: the studio needs a `task` and a `scene`")
        if scenario is not None:
            load_scenario(scenario)  # a scenario may carry fault lines
    except KtError as error:
        raise fail(error) from None
    try:
        page = StudioPage(file, seed=seed, host=host, port=port, scenario=scenario, job=Job(mode.value), robot=robot)
    except OSError as error:
        raise fail(KtError(f"cannot serve on {host}:{port}: {error.strerror or error}")) from None
    if page.port != port:
        stdout.print(f"port {port} is taken; serving on {page.port}")
    stdout.print(f"kt studio: open http://{host}:{page.port} (Ctrl+C to stop)")
    try:
        page.serve()
    except KeyboardInterrupt:
        pass
