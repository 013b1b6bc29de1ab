"""Where the objects are for a real arm: a pose file (JSON or YAML), a lab's Python hook, or fixed poses.

Every pose is ``[x, y, z, qw, qx, qy, qz]`` in the task's world frame (the scene's frame: metres, unit
quaternions). ``base`` is the pose of the arm's base (its link 0) in that frame: it maps the arm's own
frame, in which franky reports the end effector, to the world the task was taught in.

A pose file::

    base: [0, 0, 0.75, 1, 0, 0, 0]      # the kitchen's pedestal top (default: the scene's robot mount)
    physical: true                        # false: the objects are not there (a simulator without them)
    objects:
      water: [0.60, 0.25, 0.75, 1, 0, 0, 0]
      cup:   [0.64, 0.00, 0.75, 1, 0, 0, 0]

A hook is ``package.module:function``; the function takes no arguments and returns a mapping of object
name to pose, or an object with ``objects`` (that mapping) and optionally ``base`` and ``physical``. It is
called again at every perception sample (``perception_rate``), so a camera-backed hook tracks moved objects.
"""

from __future__ import annotations

import importlib
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ktdsl.errors import RobotError
from ktdsl.robot.geometry.rotations import normalized
from ktdsl.text_file import read_text

Pose = np.ndarray
"""(7,) ``[x, y, z, qw, qx, qy, qz]``."""


@dataclass(frozen=True)
class PoseSnapshot:
    """What a pose source says at one moment."""

    objects: Mapping[str, Pose]
    base: Pose | None = None
    """The arm's base in the world, if the source knows it (otherwise the scene's robot mount is used)."""
    physical: bool = True
    """Whether the objects are really there: a grasp must then close on something to hold it."""


PoseSource = Callable[[], PoseSnapshot]
"""Asked at every perception sample; returns the objects' poses now."""


def as_pose(value: object, where: str) -> Pose:
    """A 7-number pose with a unit quaternion (normalised), or a :class:`RobotError` naming ``where``."""
    try:
        pose = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise RobotError(f"{where}: expected 7 numbers [x, y, z, qw, qx, qy, qz], got {value!r}") from None
    if pose.shape != (7,) or not np.all(np.isfinite(pose)):
        raise RobotError(f"{where}: expected 7 finite numbers [x, y, z, qw, qx, qy, qz], got {value!r}")
    norm = float(np.linalg.norm(pose[3:]))
    if abs(norm - 1.0) > 1e-2:
        raise RobotError(f"{where}: the quaternion {pose[3:].tolist()} is not unit length (norm {norm:.3f})")
    pose[3:] = normalized(pose[3:])
    return pose


def snapshot_from(document: object, where: str) -> PoseSnapshot:
    """Read a pose file's content (or a hook's answer): ``objects``, optional ``base`` and ``physical``."""
    if isinstance(document, PoseSnapshot):
        return document
    if isinstance(document, Mapping) and "objects" not in document:
        document = {"objects": document}
    elif not isinstance(document, Mapping):
        fields = {name: getattr(document, name) for name in ("objects", "base", "physical") if hasattr(document, name)}
        if "objects" not in fields:
            raise RobotError(f"{where}: expected a mapping of object poses, got {type(document).__name__}")
        document = fields
    unknown = sorted(set(document) - {"objects", "base", "physical"})
    if unknown:
        raise RobotError(f"{where}: unknown key(s) {', '.join(map(str, unknown))}; expected objects, base, physical")
    objects = document["objects"]
    if not isinstance(objects, Mapping) or not objects:
        raise RobotError(f"{where}: `objects` must map each object's name to its pose")
    physical = document.get("physical", True)
    if not isinstance(physical, bool):
        raise RobotError(f"{where}: `physical` must be true or false, got {physical!r}")
    base = document.get("base")
    return PoseSnapshot(
        objects={str(name): as_pose(pose, f"{where}: {name}") for name, pose in objects.items()},
        base=None if base is None else as_pose(base, f"{where}: base"),
        physical=physical,
    )


def load_pose_file(path: str | Path) -> PoseSource:
    """Fixed poses from a ``.json``, ``.yaml`` or ``.yml`` file (the objects stay where the file says)."""
    path = Path(path)
    if path.suffix not in (".json", ".yaml", ".yml"):
        raise RobotError(f"pose file '{path}' must end in .json, .yaml or .yml")
    if not path.is_file():
        raise RobotError(f"pose file '{path}' does not exist")
    text = read_text(path, "pose file")
    if path.suffix == ".json":
        try:
            document = json.loads(text)
        except json.JSONDecodeError as error:
            raise RobotError(f"{path}:{error.lineno}:{error.colno}: not JSON: {error.msg}") from None
    else:
        import yaml

        try:
            document = yaml.safe_load(text)
        except yaml.YAMLError as error:
            mark = getattr(error, "problem_mark", None)
            place = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark is not None else str(path)
            raise RobotError(f"{place}: not YAML: {getattr(error, 'problem', None) or error}") from None
    snapshot = snapshot_from(document, str(path))
    return lambda: snapshot


def load_pose_hook(spec: str) -> PoseSource:
    """A lab's pose source, ``package.module:function`` (importable from the current directory or PYTHONPATH)."""
    module_name, _, function_name = spec.partition(":")
    if not module_name or not function_name:
        raise RobotError(f"pose hook {spec!r}: expected package.module:function")
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise RobotError(f"pose hook {spec!r}: cannot import {module_name}: {error}") from None
    function = getattr(module, function_name, None)
    if not callable(function):
        raise RobotError(f"pose hook {spec!r}: {module_name} has no function {function_name}")

    def ask() -> PoseSnapshot:
        return snapshot_from(function(), f"pose hook {spec}")

    return ask


def pose_source(spec: str) -> PoseSource:
    """``--poses``: a file when it names one (or ends like one), else a ``module:function`` hook."""
    if Path(spec).suffix in (".json", ".yaml", ".yml") or Path(spec).is_file():
        return load_pose_file(spec)
    return load_pose_hook(spec)


def fixed_poses(objects: Mapping[str, Pose], base: Pose | None, physical: bool) -> PoseSource:
    snapshot = PoseSnapshot(dict(objects), base, physical)
    return lambda: snapshot
