"""The KUKA LWR IV+-like arm with a WSG50-like gripper, authored for ktdsl: the default profile."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ktdsl.robot.arms.profile import GripperSpec, RobotProfile

LWR_XML: Path = Path(__file__).parent / "assets" / "lwr4.xml"
"""The arm + gripper MJCF; the Pinocchio controller model is built from this same file."""

LWR = RobotProfile(
    name="lwr",
    title="KUKA LWR IV+-like arm with a WSG50-like gripper (ktdsl's own model)",
    make_mjcf=lambda: LWR_XML,
    joints=("a1", "a2", "a3", "a4", "a5", "a6", "a7"),
    # Elbow up, gripper pointing straight down ~0.58 m in front of the base.
    home_q=np.array([0.0, 0.5, 0.0, 1.2, 0.0, np.pi - 1.7, 0.0]),
    torque_limits=np.array([176.0, 176.0, 100.0, 100.0, 100.0, 38.0, 38.0]),
    velocity_limits=np.deg2rad([110.0, 110.0, 128.0, 128.0, 204.0, 184.0, 184.0]),
    gripper=GripperSpec(fingers=("finger_l", "finger_r"), actuator="gripper", max_width=0.110, max_force=80.0),
    tcp_site="tcp",
    base_body="lwr_base",
    translational_stiffness=2000.0,
    rotational_stiffness=200.0,
    reach=0.79,
    payload=7.0,
    source="authored for ktdsl from the LWR IV+'s public figures (no third-party files)",
    restarts=(
        np.array([0.0, 0.9, 0.0, 1.6, 0.0, -0.8, 0.0]),
        np.array([0.0, 0.3, 0.0, 0.9, 0.0, 1.2, 0.0]),
        np.array([0.6, 0.6, -0.6, 1.4, 0.6, 1.0, 0.0]),
        np.array([-0.6, 0.6, 0.6, 1.4, -0.6, 1.0, 0.0]),
    ),
)
