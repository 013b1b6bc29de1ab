"""An arm on the MuJoCo side: attaching a profile's MJCF to a scene, and a handle on the arm's state."""

from __future__ import annotations

import warnings

import mujoco
import numpy as np
import pinocchio as pin

from ktdsl.errors import RobotError
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.arms.profile import RobotProfile

REQUIRED_CONE = mujoco.mjtCone.mjCONE_ELLIPTIC
REQUIRED_IMPRATIO = 10.0

# Attaching with an empty prefix keeps the arm's names ("a1", "tcp") as the Pinocchio model spells them.
# MuJoCo warns that such a model may not save; ktdsl never saves merged scenes, so the warning is noise.
warnings.filterwarnings("ignore", message="Attaching a spec with an empty prefix", category=UserWarning)


def load_arm_spec(profile: RobotProfile = LWR) -> mujoco.MjSpec:
    """A fresh, editable spec of the profile's arm and gripper."""
    return mujoco.MjSpec.from_file(str(profile.mjcf_path()))


def attach_arm(scene_spec: mujoco.MjSpec, mount_site: str = "robot_mount", profile: RobotProfile = LWR) -> None:
    """Attach the profile's arm to ``scene_spec`` at the site ``mount_site``, with names unprefixed.

    The scene must set ``<option cone="elliptic" impratio="10"/>`` (grasps slip otherwise); the arm's own
    options are replaced by the scene's, so its timestep and integrator rule.
    """
    site = scene_spec.site(mount_site)
    if site is None:
        names = sorted(s.name for s in scene_spec.sites if s.name)
        raise RobotError(f"Site '{mount_site}' does not exist in the scene. Available sites: {names}")
    option = scene_spec.option
    if option.cone != REQUIRED_CONE or option.impratio < REQUIRED_IMPRATIO:
        raise RobotError(
            'The scene must set <option cone="elliptic" impratio="10"/> for the gripper to hold objects; '
            f"it has cone={mujoco.mjtCone(option.cone).name}, impratio={option.impratio:g}"
        )
    arm = load_arm_spec(profile)
    for field in ("timestep", "integrator", "cone", "impratio"):
        setattr(arm.option, field, getattr(option, field))
    # Copying now (not lazily at compile) lets the C-level warning be caught here instead of landing in
    # MUJOCO_LOG.TXT in the user's working directory at every compile.
    scene_spec.copy_during_attach = True
    previous = mujoco.get_mju_user_warning()
    caught: list[str] = []
    mujoco.set_mju_user_warning(caught.append)
    try:
        scene_spec.attach(arm, site=site, prefix="")
    finally:
        mujoco.set_mju_user_warning(previous)
    unexpected = [m for m in caught if "empty prefix" not in m]
    if unexpected:
        raise RobotError(f"Attaching the arm to the scene failed: {'; '.join(unexpected)}")


def _require(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str, count: int, label: str) -> int:
    index = mujoco.mj_name2id(model, kind, name)
    if index < 0:
        names = sorted(n for n in (mujoco.mj_id2name(model, kind, i) for i in range(count)) if n)
        raise RobotError(f"{label} '{name}' does not exist in the model. Available {label.lower()}s: {names}")
    return index


class Arm:
    """Indices of the arm in an ``MjModel``/``MjData`` and typed access to its state.

    Joint quantities are views in the profile's joint order; poses are ``pin.SE3``. Poses are read from
    ``data`` as it is, and ``mj_step`` leaves them one step behind ``qpos`` (it integrates after the
    kinematics): call ``mj_kinematics`` first when that 2 ms matters.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, profile: RobotProfile = LWR):
        self.model = model
        self.data = data
        self.profile = profile
        self.joint_ids = np.array([self.joint_id(n) for n in profile.joints])
        self.qpos_adr = model.jnt_qposadr[self.joint_ids]
        self.dof_adr = model.jnt_dofadr[self.joint_ids]
        self.actuator_ids = np.array([self.actuator_id(n) for n in profile.joints])
        self.finger_joint_ids = np.array([self.joint_id(n) for n in profile.fingers])
        self.finger_qpos_adr = model.jnt_qposadr[self.finger_joint_ids]
        self.finger_dof_adr = model.jnt_dofadr[self.finger_joint_ids]
        self.finger_bodies = tuple(model.body(model.jnt_bodyid[j]).name for j in self.finger_joint_ids)
        """The bodies the finger joints move (in lwr4.xml named as their joints, in the Franka hands not)."""
        self.gripper_actuator_id = self.actuator_id(profile.gripper.actuator)
        self.tcp_site_id = self.site_id(profile.tcp_site)
        self.base_body_id = self.body_id(profile.base_body)
        # The 7 joints are consecutive in every profile's model; slices give views, not copies,
        # and keep the 2 ms control loop cheap.
        self._qpos = _as_slice(self.qpos_adr)
        self._dof = _as_slice(self.dof_adr)
        self._ctrl = _as_slice(self.actuator_ids)

    def joint_id(self, name: str) -> int:
        return _require(self.model, mujoco.mjtObj.mjOBJ_JOINT, name, self.model.njnt, "Joint")

    def actuator_id(self, name: str) -> int:
        return _require(self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, name, self.model.nu, "Actuator")

    def site_id(self, name: str) -> int:
        return _require(self.model, mujoco.mjtObj.mjOBJ_SITE, name, self.model.nsite, "Site")

    def body_id(self, name: str) -> int:
        return _require(self.model, mujoco.mjtObj.mjOBJ_BODY, name, self.model.nbody, "Body")

    @property
    def q(self) -> np.ndarray:
        """Joint angles, rad, shape (7,) (a view into ``data.qpos``)."""
        return self.data.qpos[self._qpos]

    @property
    def dq(self) -> np.ndarray:
        """Joint velocities, rad/s, shape (7,) (a view into ``data.qvel``)."""
        return self.data.qvel[self._dof]

    @property
    def tau(self) -> np.ndarray:
        """The torque commanded at the last ``apply``, N·m, shape (7,) (a view into ``data.ctrl``)."""
        return self.data.ctrl[self._ctrl]

    def set_q(self, q: np.ndarray, dq: np.ndarray | None = None) -> None:
        """Place the arm at ``q`` (shape (7,)) with velocity ``dq`` (default zero), then ``mj_forward``."""
        self.data.qpos[self._qpos] = _check7(q, "q")
        self.data.qvel[self._dof] = 0.0 if dq is None else _check7(dq, "dq")
        mujoco.mj_forward(self.model, self.data)

    def apply(self, tau: np.ndarray) -> None:
        """Command joint torques ``tau``, N·m, shape (7,); MuJoCo clamps them to the torque limits."""
        self.data.ctrl[self._ctrl] = tau

    def base_pose(self) -> pin.SE3:
        """The pose of the arm's base body in the world."""
        return _se3(self.data.xmat[self.base_body_id], self.data.xpos[self.base_body_id])

    def tcp_pose(self) -> pin.SE3:
        """The TCP pose in the world."""
        return _se3(self.data.site_xmat[self.tcp_site_id], self.data.site_xpos[self.tcp_site_id])

    def tcp_position(self) -> np.ndarray:
        """The TCP position in the world, shape (3,) (a copy)."""
        return self.data.site_xpos[self.tcp_site_id].copy()

    def tcp_pose_base(self) -> pin.SE3:
        """The TCP pose in the arm's base frame (the frame of the Pinocchio model)."""
        return self.base_pose().actInv(self.tcp_pose())

    @property
    def finger_q(self) -> np.ndarray:
        """Finger openings, m, shape (2,): each pad's distance from the gripper's centre plane."""
        return self.data.qpos[self.finger_qpos_adr]

    @property
    def finger_dq(self) -> np.ndarray:
        """Finger opening rates, m/s, shape (2,)."""
        return self.data.qvel[self.finger_dof_adr]


def _as_slice(indices: np.ndarray) -> slice:
    start = int(indices[0])
    if not np.array_equal(indices, np.arange(start, start + len(indices))):
        raise RobotError(f"The arm's joints are not consecutive in the model (indices {indices.tolist()})")
    return slice(start, start + len(indices))


def _check7(x: np.ndarray, name: str) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.shape != (7,):
        raise RobotError(f"Expected {name} with shape (7,), got {x.shape}")
    return x


def _se3(xmat: np.ndarray, xpos: np.ndarray) -> pin.SE3:
    return pin.SE3(xmat.reshape(3, 3).copy(), xpos.copy())
