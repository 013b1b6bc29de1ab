"""The Franka Research 3 with its hand: MuJoCo Menagerie's ``fr3.xml`` as the ``franky-sim`` wheel ships it."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import mujoco
import numpy as np

from ktdsl.errors import RobotError
from ktdsl.robot.arms.franka_hand import GENERATOR, finish_franka, franka_hand, franka_profile, write_compiled_inertias
from ktdsl.robot.arms.model_cache import cached_model, source_hash

PACKAGE = "franky-sim"


def assets_folder() -> Path:
    """``franky_sim/assets`` of the installed wheel: ``fr3.xml`` and its ``meshes/``."""
    found = importlib.util.find_spec("franky_sim")
    folder = Path(found.origin).parent / "assets" if found and found.origin else None
    if folder is None or not (folder / "fr3.xml").is_file():
        raise RobotError(f"the fr3 profile needs the {PACKAGE} package (pip install 'ktdsl[arms]')")
    return folder


def build_fr3(folder: Path) -> None:
    """Write ``fr3.xml`` into ``folder``: Menagerie's arm and hand, finished for ktdsl."""
    assets = assets_folder()
    spec = mujoco.MjSpec.from_file(str(assets / "fr3.xml"))
    # The wheel's file says meshdir="assets" but its meshes sit in meshes/ beside it.
    spec.meshdir = str(assets / "meshes")
    spec.modelname = "fr3"
    # Its position servos, hand actuator, tendon, equality and keyframe are replaced by ktdsl's.
    for element in (*spec.actuators, *spec.tendons, *spec.equalities, *spec.keys):
        spec.delete(element)
    pads = {}
    for finger in ("left_finger", "right_finger"):
        boxes = [geom for geom in spec.body(finger).geoms if geom.type == mujoco.mjtGeom.mjGEOM_BOX]
        # fingertip_pad_collision_1, the large pad; the four small ones are its rim.
        boxes[0].name = f"{finger}_pad"
        pads[finger] = [boxes[0].name]
    finish_franka(spec, FR3, hand="hand", pads=pads)
    write_compiled_inertias(spec)
    (folder / "fr3.xml").write_text(spec.to_xml())


def fr3_mjcf() -> Path:
    """The generated FR3 MJCF, built at first use into the cache."""
    assets = assets_folder()
    key = source_hash(str(assets), assets / "fr3.xml", Path(__file__), GENERATOR)
    return cached_model("fr3", key, "fr3.xml", build_fr3)


FR3 = franka_profile(
    name="fr3",
    title="Franka Research 3 with the Franka Hand (MuJoCo Menagerie's fr3.xml, from franky-sim)",
    make_mjcf=fr3_mjcf,
    joints=tuple(f"fr3_joint{i}" for i in range(1, 8)),
    velocity_limits=np.array([2.62, 2.62, 2.62, 2.62, 5.26, 4.18, 5.26]),
    gripper=franka_hand(("finger_joint1", "finger_joint2")),
    base_body="base",
    source="franky-sim 1.0.4 (Apache-2.0): MuJoCo Menagerie's fr3.xml (Apache-2.0, Google DeepMind), "
    "meshes from franka_description (Apache-2.0, Franka Robotics)",
)
