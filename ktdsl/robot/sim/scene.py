"""The scene file as authored: loading it, its objects, and its weld equalities (a cap on its bottle)."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from pathlib import Path

import mujoco

from ktdsl.errors import RobotError

PARTICLE_SEPARATOR = "/particle"
"""Particle bodies are named ``<container>/particle<i>``; object names never contain a slash."""
MOUNT_SITE = "robot_mount"


def load_scene_spec(scene_path: str | Path) -> mujoco.MjSpec:
    """Parse a scene file into an MjSpec, turning MuJoCo's parse errors into RobotError."""
    path = Path(scene_path)
    if not path.is_file():
        raise RobotError(f"scene file {str(path)!r} does not exist")
    try:
        return mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:
        raise RobotError(f"{path}: not a valid MJCF scene: {exc}") from exc


def compile_scene(scene_path: str | Path) -> mujoco.MjModel:
    """The scene file alone, compiled; MuJoCo's compile errors (a missing material, a bad value) as RobotError."""
    try:
        return load_scene_spec(scene_path).compile()
    except ValueError as exc:
        raise RobotError(f"{scene_path}: the scene does not compile: {exc}") from None


def scene_objects(spec: mujoco.MjSpec) -> tuple[str, ...]:
    """The objects of a scene: top-level bodies with a free joint, in file order (before particles exist)."""
    return tuple(
        body.name
        for body in spec.worldbody.bodies
        if any(joint.type == mujoco.mjtJoint.mjJNT_FREE for joint in body.joints)
        and PARTICLE_SEPARATOR not in body.name
    )


def set_welds(spec: mujoco.MjSpec, welds: Mapping[str, bool]) -> None:
    """Switch the scene's named weld equalities on or off before compiling (``{"cap_on": True}``)."""
    named = {eq.name: eq for eq in spec.equalities if eq.type == mujoco.mjtEq.mjEQ_WELD and eq.name}
    unknown = sorted(set(welds) - set(named))
    if unknown:
        valid = ", ".join(sorted(named)) or "none"
        raise RobotError(f"no weld named {', '.join(unknown)} in the scene; welds: {valid}")
    for name, active in welds.items():
        named[name].active = bool(active)


def welded(spec: mujoco.MjSpec) -> set[str]:
    """Bodies on the second side of an active body weld (riders, such as a cap on its bottle)."""
    return {
        eq.name2
        for eq in spec.equalities
        if eq.type == mujoco.mjtEq.mjEQ_WELD and eq.active and eq.objtype == mujoco.mjtObj.mjOBJ_BODY
    }


def weldable_riders(spec: mujoco.MjSpec, objects: tuple[str, ...]) -> frozenset[str]:
    """Objects that a scene weld, active or not, can fix onto another object (a cap onto its bottle)."""
    return frozenset(
        eq.name2
        for eq in spec.equalities
        if eq.type == mujoco.mjtEq.mjEQ_WELD and eq.objtype == mujoco.mjtObj.mjOBJ_BODY
        and eq.name1 in objects and eq.name2 in objects
    )


def weld_riders(spec: mujoco.MjSpec, placed: tuple[str, ...]) -> dict[str, str]:
    """Bodies welded (by an active weld) to a placed body and not placed themselves: rider -> host."""
    riders: dict[str, str] = {}
    for eq in spec.equalities:
        if eq.type != mujoco.mjtEq.mjEQ_WELD or not eq.active or eq.objtype != mujoco.mjtObj.mjOBJ_BODY:
            continue
        for host, rider in ((eq.name1, eq.name2), (eq.name2, eq.name1)):
            if host in placed and rider not in placed and rider:
                riders[rider] = host
    return riders


def body_numerics(spec: mujoco.MjSpec, prefix: str, fields: str) -> Iterator[tuple[str, str, list[float]]]:
    """Each ``<numeric name="PREFIXNAME" data="FIELDS">`` of the scene: its full name, NAME and its numbers.

    Checked for what every such numeric needs: one number per word of ``fields``, and a body NAME.
    """
    count = len(fields.split())
    for numeric in spec.numerics:
        if not numeric.name.startswith(prefix):
            continue
        name, data = numeric.name[len(prefix) :], list(numeric.data)
        if len(data) != count:
            raise RobotError(f"numeric {numeric.name!r} needs {count} numbers: {fields}")
        if spec.body(name) is None:
            raise RobotError(f"numeric {numeric.name!r} names an unknown body {name!r}")
        yield numeric.name, name, data
