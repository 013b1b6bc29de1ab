"""The robot profiles by name, and the default arm."""

from __future__ import annotations

from ktdsl.errors import KtError
from ktdsl.robot.arms.fr3 import FR3
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.arms.panda import PANDA
from ktdsl.robot.arms.profile import RobotProfile

PROFILES: dict[str, RobotProfile] = {profile.name: profile for profile in (LWR, PANDA, FR3)}
DEFAULT_ROBOT = LWR.name


class UnknownRobot(KtError):
    """A robot name that no profile has."""


def robot_profile(name: str | None = None) -> RobotProfile:
    """The profile called ``name`` (default ``lwr``); an unknown name lists the known ones."""
    chosen = DEFAULT_ROBOT if name is None else name
    if chosen not in PROFILES:
        raise UnknownRobot(f"unknown robot {chosen!r}; the profiles are: {', '.join(PROFILES)} (see `kt robots`)")
    return PROFILES[chosen]
