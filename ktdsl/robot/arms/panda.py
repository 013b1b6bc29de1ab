"""The Franka Emika Panda with its hand, generated from the ``example-robot-data`` package's URDF."""

from __future__ import annotations

import re
import sysconfig
from pathlib import Path

import mujoco
import numpy as np

from ktdsl.errors import RobotError
from ktdsl.robot.arms.franka_hand import GENERATOR, finish_franka, franka_hand, franka_profile, write_compiled_inertias
from ktdsl.robot.arms.model_cache import cached_model, source_hash

PACKAGE = "example-robot-data"
URDF = "example-robot-data/robots/panda_description/urdf/panda.urdf"
"""Relative to the package's share folder, which ``package://`` URLs name."""
# strippath=false keeps the absolute mesh paths; fusestatic=false keeps the hand and TCP links as bodies;
# the .dae visuals need a converter MuJoCo lacks, and the STL collision meshes show the arm well enough;
# balanceinertia=false keeps the identified inertias exactly as the URDF states them.
MUJOCO_EXTENSION = (
    '<mujoco><compiler strippath="false" fusestatic="false" discardvisual="true" balanceinertia="false"/></mujoco>'
)
ARMATURE, DAMPING = 0.1, 1.0
"""Rotor inertia (kg·m²) and viscous damping (N·m·s/rad) per joint, as MuJoCo Menagerie's panda.xml."""


def share_folder() -> Path:
    """``cmeel.prefix/share`` of the installed wheel, where ``package://example-robot-data/`` points."""
    share = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share"
    if not (share / URDF).is_file():
        raise RobotError(
            f"the panda profile needs the {PACKAGE} package (pip install 'ktdsl[arms]'); no {share / URDF}"
        )
    return share


def build_panda(folder: Path) -> None:
    """Write ``panda.xml`` into ``folder``: the URDF in MuJoCo, finished for ktdsl, readable by Pinocchio."""
    share = share_folder()
    urdf = (share / URDF).read_text().replace("package://", f"{share}/")
    urdf = re.sub(r"(<robot[^>]*>)", lambda match: match.group(1) + MUJOCO_EXTENSION, urdf, count=1)
    spec = mujoco.MjSpec.from_string(urdf)
    spec.modelname = "panda"
    for joint in spec.joints:
        joint.armature, joint.damping = ARMATURE, [DAMPING, 0.0, 0.0]
    for geom in spec.geoms:
        geom.rgba = [0.93, 0.93, 0.93, 1.0] if geom.type == mujoco.mjtGeom.mjGEOM_MESH else [0.2, 0.2, 0.2, 1.0]
    # The rubber tips are the last box of each finger in the URDF (screw mount, sledge, diagonal, tip).
    pads = {finger: [f"{finger}_pad"] for finger in ("panda_leftfinger", "panda_rightfinger")}
    for finger, (name,) in pads.items():
        spec.body(finger).geoms[-1].name = name
    finish_franka(spec, PANDA, hand="panda_hand", pads=pads)
    write_compiled_inertias(spec)
    (folder / "panda.xml").write_text(spec.to_xml())


def panda_mjcf() -> Path:
    """The generated Panda MJCF, built at first use into the cache."""
    share = share_folder()
    key = source_hash(str(share), share / URDF, Path(__file__), GENERATOR)
    return cached_model("panda", key, "panda.xml", build_panda)


PANDA = franka_profile(
    name="panda",
    title="Franka Emika Panda with the Franka Hand (example-robot-data's URDF)",
    make_mjcf=panda_mjcf,
    joints=tuple(f"panda_joint{i}" for i in range(1, 8)),
    velocity_limits=np.array([2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]),
    gripper=franka_hand(("panda_finger_joint1", "panda_finger_joint2")),
    base_body="panda_link0",
    source="example-robot-data 6.0.0 (BSD-3-Clause; the Panda description inside it is Apache-2.0, Franka Emika)",
)
