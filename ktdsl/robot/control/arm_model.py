"""The controller's model of the arm: Pinocchio kinematics and dynamics built from the profile's own MJCF.

The fingers are locked (``pin.buildReducedModel``) so the model has exactly the 7 arm joints. That is
exact for what the controller needs: the TCP sits on the gripper body, so FK and Jacobians do not depend
on the fingers; the fingers move symmetrically with equal masses, so their joint centre of mass, and
with it the gravity torque on every arm joint, does not depend on the opening either. Only the mass
matrix changes with the opening (the fingers' 2·m·r² about the wrist axes), by under 1e-3 kg·m² against
joint inertias of 0.05-3 kg·m²; locking at mid-range of r² halves that error. (All of this holds for
every profile's gripper: the fingers are slides on the hand body, moved symmetrically.)
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np
import pinocchio as pin

from ktdsl.errors import RobotError
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.arms.profile import RobotProfile
from ktdsl.robot.sim.arm import Arm

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def finger_lock(profile: RobotProfile) -> float:
    """Finger opening (m) the model is locked at: it halves the worst mass-matrix error over the stroke."""
    return profile.gripper.max_width / 2 / np.sqrt(2.0)


class ArmState(NamedTuple):
    """Everything the Cartesian controllers need at one (q, dq), from one pass of Pinocchio."""

    pose: pin.SE3
    """TCP pose in the base frame."""
    jacobian: np.ndarray
    """TCP Jacobian, shape (6, 7), LOCAL_WORLD_ALIGNED."""
    dj_dq: np.ndarray
    """The bias acceleration J̇·dq of the TCP (classical, LOCAL_WORLD_ALIGNED), shape (6,)."""
    mass: np.ndarray | None
    """Joint-space mass matrix including armature, shape (7, 7), symmetric; ``None`` unless asked for (``masses``)."""
    mass_inv: np.ndarray | None
    """Its inverse, shape (7, 7), symmetric; ``None`` unless asked for (``masses``)."""
    nle: np.ndarray
    """Coriolis, centrifugal and gravity torques C(q, dq)·dq + g(q), N·m, shape (7,)."""


class ArmModel:
    """Pinocchio model of the 7 arm joints, with the TCP frame, expressed in the arm's base frame.

    Parameters
    ----------
    base_pose : pose of the arm's base body in the world; only its rotation matters here (gravity direction),
        and it maps world poses to the base frame with :meth:`to_base`.
    gravity_world : gravity vector in the world, m/s², shape (3,).
    profile : the arm; its MJCF is what Pinocchio reads.
    """

    def __init__(
        self,
        base_pose: pin.SE3 | None = None,
        gravity_world: tuple[float, float, float] | np.ndarray = (0.0, 0.0, -9.81),
        profile: RobotProfile = LWR,
    ):
        path = profile.mjcf_path()
        self.profile = profile
        full = pin.buildModelFromMJCF(str(path))
        missing = [n for n in (*profile.joints, *profile.fingers) if not full.existJointName(n)]
        if missing:
            raise RobotError(f"Joints {missing} do not exist in {path}. Available joints: {list(full.names)[1:]}")
        locked = [full.getJointId(n) for n in profile.fingers]
        reference = pin.neutral(full)
        for joint in locked:
            reference[full.idx_qs[joint]] = finger_lock(profile)
        self.model = pin.buildReducedModel(full, locked, reference)
        if not self.model.existFrame(profile.tcp_site):
            names = [f.name for f in self.model.frames]
            raise RobotError(f"Frame '{profile.tcp_site}' does not exist in {path}. Available frames: {names}")
        self.data = self.model.createData()
        self.tcp_frame = self.model.getFrameId(profile.tcp_site)
        self.base_pose = pin.SE3.Identity() if base_pose is None else base_pose
        g_base = self.base_pose.rotation.T @ np.asarray(gravity_world, dtype=float)
        self.model.gravity = pin.Motion(np.concatenate([g_base, np.zeros(3)]))
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()
        self._zero = np.zeros(self.model.nv)

    @classmethod
    def for_arm(cls, arm: Arm) -> ArmModel:
        """The model of an arm in a compiled scene: its base pose and the scene's gravity."""
        mujoco.mj_kinematics(arm.model, arm.data)
        return cls(base_pose=arm.base_pose(), gravity_world=arm.model.opt.gravity.copy(), profile=arm.profile)

    def to_base(self, pose_world: pin.SE3) -> pin.SE3:
        """A world pose in the base frame."""
        return self.base_pose.actInv(pose_world)

    def fk(self, q: np.ndarray) -> pin.SE3:
        """TCP pose in the base frame at joint angles ``q``, shape (7,)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return pin.SE3(self.data.oMf[self.tcp_frame])

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """TCP Jacobian at ``q`` (shape (7,)), shape (6, 7), LOCAL_WORLD_ALIGNED, rows [v, ω]."""
        return pin.computeFrameJacobian(self.model, self.data, q, self.tcp_frame, LWA)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques g(q), N·m, shape (7,)."""
        return pin.computeGeneralizedGravity(self.model, self.data, q).copy()

    def nle(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Non-linear effects C(q, dq)·dq + g(q), N·m, shape (7,)."""
        return pin.nonLinearEffects(self.model, self.data, q, dq).copy()

    def mass(self, q: np.ndarray) -> np.ndarray:
        """Mass matrix M(q) including armature, shape (7, 7), symmetric."""
        return _symmetric(pin.crba(self.model, self.data, q))

    def state(self, q: np.ndarray, dq: np.ndarray, masses: bool = True) -> ArmState:
        """Pose, Jacobian, J̇·dq, nle, and M and M⁻¹ if ``masses``, at (q, dq), shapes (7,), in one pass."""
        model, data, frame = self.model, self.data, self.tcp_frame
        # The recursive Newton-Euler pass alone gives nle; at most physics steps (see DESIGN_PERIOD) the
        # masses are not needed.
        nle = pin.nonLinearEffects(model, data, q, dq)
        if masses:
            mass = _symmetric(pin.crba(model, data, q))
            mass_inv = _symmetric(pin.computeMinverse(model, data, q))
        else:
            mass = mass_inv = None
        # A zero-acceleration pass leaves exactly J̇·dq in the frame's classical acceleration, and the
        # placements the Jacobian is made from.
        pin.forwardKinematics(model, data, q, dq, self._zero)
        pin.computeJointJacobians(model, data)
        pose = pin.updateFramePlacement(model, data, frame)
        jac = pin.getFrameJacobian(model, data, frame, LWA)
        dj_dq = pin.getFrameClassicalAcceleration(model, data, frame, LWA).vector
        return ArmState(pose, jac, dj_dq, mass, mass_inv, nle)


_STRICT_LOWER = ~np.triu(np.ones((7, 7), dtype=bool))


def _symmetric(upper: np.ndarray) -> np.ndarray:
    """The full matrix from Pinocchio's upper triangle (the strict lower part is left unset)."""
    full = upper.copy()
    np.copyto(full, upper.T, where=_STRICT_LOWER)
    return full
