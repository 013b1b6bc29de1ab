"""``--robot NAME``: which arm profile a command simulates; an unknown name is a usage error (exit 2)."""

from __future__ import annotations

from typing import Annotated

import typer


def _known_robot(name: str | None) -> str | None:
    if name is None:
        return None
    # Imported only when the option is given: the catalogue loads MuJoCo.
    from ktdsl.robot.arms.catalogue import UnknownRobot, robot_profile

    try:
        robot_profile(name)
    except UnknownRobot as error:
        raise typer.BadParameter(str(error)) from None
    return name


RobotOption = Annotated[
    str | None,
    typer.Option(
        "--robot",
        help="The arm, a profile of `kt robots` (default: the task file's robot line, else lwr).",
        callback=_known_robot,
        show_default=False,
    ),
]
