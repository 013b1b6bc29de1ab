"""``kt robots``: the arm profiles with their DoF, reach, payload, joint and torque limits."""

from __future__ import annotations

import json
from enum import StrEnum
from typing import Annotated

import numpy as np
import typer

from cli.console import stdout
from ktdsl.errors import KtError


class RobotsFormat(StrEnum):
    """How ``kt robots`` prints the profiles."""

    text = "text"
    json = "json"


def _degrees(values: np.ndarray) -> list[float]:
    return [round(float(v), 1) for v in np.rad2deg(values)]


def profile_rows() -> list[dict]:
    """One record per profile; joint limits come from its MJCF, so a profile whose package is missing says why."""
    from ktdsl.robot.arms.catalogue import DEFAULT_ROBOT, PROFILES

    rows = []
    for profile in PROFILES.values():
        row: dict = {
            "name": profile.name,
            "default": profile.name == DEFAULT_ROBOT,
            "title": profile.title,
            "dof": profile.dof,
            "reach_m": profile.reach,
            "payload_kg": profile.payload,
            "joints": list(profile.joints),
            "torque_limits_nm": [float(v) for v in profile.torque_limits],
            "velocity_limits_deg_s": _degrees(profile.velocity_limits),
            "gripper_stroke_m": profile.gripper.max_width,
            "gripper_force_n": profile.gripper.max_force,
            "stiffness": [profile.translational_stiffness, profile.rotational_stiffness],
            "gains_note": profile.gains_note or None,
            "source": profile.source,
        }
        try:
            lower, upper = profile.joint_limits()
            row["joint_limits_deg"] = [[lo, hi] for lo, hi in zip(_degrees(lower), _degrees(upper), strict=True)]
            row["mjcf"] = str(profile.mjcf_path())
        except KtError as error:
            row["joint_limits_deg"], row["mjcf"], row["unavailable"] = None, None, str(error)
        rows.append(row)
    return rows


def robots(
    output: Annotated[RobotsFormat, typer.Option("--format", help="text, or one JSON array.")] = RobotsFormat.text,
) -> None:
    """List the arm profiles `--robot` accepts (generating each one's MJCF into the cache if needed)."""
    rows = profile_rows()
    if output is RobotsFormat.json:
        typer.echo(json.dumps(rows, indent=2))
        return
    for row in rows:
        default = " (default)" if row["default"] else ""
        stdout.print(f"{row['name']}{default}: {row['title']}")
        stdout.print(f"  {row['dof']} DoF, reach {row['reach_m']:.3f} m, payload {row['payload_kg']:g} kg; "
                     f"gripper {row['gripper_stroke_m'] * 1000:.0f} mm, {row['gripper_force_n']:g} N")
        stdout.print(f"  impedance {row['stiffness'][0]:g} N/m, {row['stiffness'][1]:g} N·m/rad"
                     + (f" ({row['gains_note']})" if row["gains_note"] else ""))
        if row["joint_limits_deg"] is None:
            stdout.print(f"  unavailable: {row['unavailable']}")
        else:
            stdout.print(f"  {'joint':<14} {'limits, deg':>17} {'torque, N·m':>12} {'speed, deg/s':>13}")
            for name, (lo, hi), torque, speed in zip(row["joints"], row["joint_limits_deg"],
                                                     row["torque_limits_nm"], row["velocity_limits_deg_s"],
                                                     strict=True):
                stdout.print(f"  {name:<14} {lo:>8.1f} {hi:>8.1f} {torque:>12g} {speed:>13g}")
        stdout.print(f"  source: {row['source']}")


def register(app: typer.Typer) -> None:
    """Adds ``kt robots`` to the ``kt`` app."""
    app.command("robots")(robots)
