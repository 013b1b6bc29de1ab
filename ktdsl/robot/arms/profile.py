"""What the rest of ktdsl knows about one arm: a frozen record of its names, limits, gripper and gains."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np


@dataclass(frozen=True)
class GripperSpec:
    """A parallel gripper as ktdsl drives it: two slide fingers moved by one force-limited position servo.

    Every profile's MJCF spells its gripper the same way (see ``assets/lwr4.xml``): finger slide joints
    whose openings add up to the pad distance on a fixed tendon, kept symmetric by a joint equality, and
    a position actuator on that tendon whose ``forcerange`` ktdsl sets per grasp.
    """

    fingers: tuple[str, str]
    """The two finger slide joints; each one's opening is its pad's distance from the centre plane, m."""
    actuator: str
    """The position servo on the pad distance."""
    max_width: float
    """The full stroke: the pad distance when open, m."""
    max_force: float
    """The grip force the hand may be asked for, N."""


@dataclass(frozen=True, eq=False)
class RobotProfile:
    """One arm: where its MJCF comes from and the facts the controller, the world and ``kt robots`` need.

    ``mjcf`` is resolved lazily (:meth:`mjcf_path`): a generated profile builds its file at first use.
    Joint quantities are in ``joints`` order, shape (dof,).
    """

    name: str
    title: str
    """What the arm is, for people: ``Franka Emika Panda with its hand``."""
    make_mjcf: Callable[[], Path] = field(repr=False)
    """Returns the path of the arm + gripper MJCF that MuJoCo attaches and Pinocchio reads."""
    joints: tuple[str, ...]
    """Arm joint names, which are also the names of their torque actuators."""
    home_q: np.ndarray
    """The ready posture, rad: gripper pointing straight down in front of the base, clear of the table."""
    torque_limits: np.ndarray
    """N·m; equal to the motors' ctrlrange."""
    velocity_limits: np.ndarray
    """rad/s; MJCF has no field for them."""
    gripper: GripperSpec
    tcp_site: str
    """The site between the pads; its z axis is the approach direction, its x axis the closing direction."""
    base_body: str
    """The arm's root body, attached at the scene's ``robot_mount`` site."""
    translational_stiffness: float
    """N/m, the Cartesian impedance's execution stiffness."""
    rotational_stiffness: float
    """N·m/rad."""
    reach: float
    """m, the maker's figure for the arm's reach."""
    payload: float
    """kg, the maker's rated payload."""
    source: str
    """Where the model comes from and under which licence."""
    gains_note: str = ""
    """Why the gains differ from the paper's 2000 N/m and 200 N·m/rad, if they do."""
    demo_family: str = ""
    """Demonstration scripts written for this arm's family are named ``TASK.<family>.demo`` (``""``: none)."""
    restarts: tuple[np.ndarray, ...] = ()
    """Extra IK starting postures for the reach check, besides ``home_q``."""

    @property
    def dof(self) -> int:
        return len(self.joints)

    @property
    def fingers(self) -> tuple[str, str]:
        return self.gripper.fingers

    def mjcf_path(self) -> Path:
        """The MJCF file, generated into the cache first if this profile is built from another package."""
        return self.make_mjcf()

    def joint_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper joint angles, rad, as the MJCF states them (every profile's file is in radians)."""
        # Parsed, not compiled: compiling would load every mesh for eight numbers.
        spec = mujoco.MjSpec.from_file(str(self.mjcf_path()))
        ranges = np.array([spec.joint(name).range for name in self.joints])
        return ranges[:, 0].copy(), ranges[:, 1].copy()
