"""Execution mode: Cartesian impedance control of the TCP with a null-space posture term."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from ktdsl.errors import RobotError
from ktdsl.robot.control.arm_model import ArmModel, ArmState
from ktdsl.robot.control.arm_servo import (
    BLEND_NONE,
    NO_SETPOINT,
    NO_TORQUE,
    ArmServo,
    advance_reference_into,
    impedance_step,
)
from ktdsl.robot.control.impedance_kernel import impedance_torque, reference_to_base, task_space_design

DESIGN_PERIOD = 0.01
"""s between two designs of Λ, D and Nᵀ: the supervisor's tick, 5 physics steps of 2 ms. In that time
the arm moves its joints by at most ~0.01 rad, and Λ(q) changes by under 1 %."""
_SLACK = 1e-9
"""s: sim times are sums of 2 ms steps, so a period of 5 steps may end a rounding error early."""


class CartesianReference(NamedTuple):
    """A TCP set-point in the arm's base frame, as arrays: the compiled law reads them at every step."""

    rotation: np.ndarray
    """Desired TCP orientation, shape (3, 3)."""
    translation: np.ndarray
    """Desired TCP position, m, shape (3,)."""
    twist: np.ndarray
    """Desired TCP twist [v, ω], shape (6,), base-aligned axes (as the Jacobian's rows)."""
    accel: np.ndarray
    """Desired TCP acceleration [a, α], shape (6,), base-aligned axes; the feed-forward term."""

    @classmethod
    def at(cls, pose: pin.SE3, twist: np.ndarray, accel: np.ndarray) -> CartesianReference:
        """The set-point ``pose`` moving at ``twist`` (6,) with ``accel`` (6,)."""
        return cls(pose.rotation.copy(), pose.translation.copy(), np.asarray(twist, float), np.asarray(accel, float))

    @classmethod
    def hold(cls, pose: pin.SE3) -> CartesianReference:
        """Stay at ``pose``: zero velocity and acceleration."""
        return cls.at(pose, np.zeros(6), np.zeros(6))

    @classmethod
    def from_world(cls, pose: np.ndarray, twist: np.ndarray, accel: np.ndarray, base: np.ndarray) -> CartesianReference:
        """A world-frame reference, pose (7,) ``[x, y, z, qw, qx, qy, qz]``, twist and accel (6,), in the base
        frame whose world pose is the homogeneous ``base`` (4, 4)."""
        rotation, rest = np.empty((3, 3)), np.empty(15)
        reference_to_base(rotation, rest, pose, twist, accel, base)
        return cls(rotation, rest[:3], rest[3:9], rest[9:])

    @property
    def pose(self) -> pin.SE3:
        """The desired TCP pose."""
        return pin.SE3(self.rotation, self.translation)

    def packed(self) -> np.ndarray:
        """The set-point as the servo's kernels read it, (24,): [R row by row, p, twist, accel]."""
        return np.concatenate([self.rotation.ravel(), self.translation, self.twist, self.accel])

    @classmethod
    def carried_on(cls, packed: np.ndarray, age: float) -> CartesianReference:
        """The set-point ``packed`` carried on by ``age`` s along its twist and acceleration (see arm_servo.py)."""
        rotation, translation, twist, accel = np.empty((3, 3)), np.empty(3), np.empty(6), np.empty(6)
        advance_reference_into(rotation, translation, twist, accel, packed, age)
        return cls(rotation, translation, twist, accel)


@dataclass(frozen=True)
class ImpedanceGains:
    """Stiffness and damping of the TCP spring and of the null-space posture spring."""

    translational: float = 2000.0
    """N/m, the paper's execution stiffness."""
    rotational: float = 200.0
    """N·m/rad, the paper's execution stiffness."""
    damping_ratio: float = 1.0
    """ζ of every task-space mode w.r.t. the task-space inertia Λ(q); 1 is critical damping."""
    nullspace_stiffness: float = 10.0
    """N·m/rad pulling the joints to the posture, in the null space of the TCP task."""
    nullspace_damping_ratio: float = 1.0
    """ζ of the posture spring w.r.t. the diagonal of M(q)."""
    min_mode_frequency: float = 1.0
    """rad/s; task-space modes slower than this (near singularities, where Λ diverges) are treated as
    this fast, which bounds Λ and D."""


class TaskSpaceDesign(NamedTuple):
    """The configuration-dependent gains of the law at one q: they change with the arm's pose, far slower
    than the 2 ms physics step, so they are made at the supervisor's rate (:data:`DESIGN_PERIOD`)."""

    inertia: np.ndarray
    """Λ(q), task-space inertia, shape (6, 6), bounded by ``min_mode_frequency``."""
    damping: np.ndarray
    """D(q), shape (6, 6), critical damping of every mode of (K, Λ)."""
    projector_t: np.ndarray
    """Nᵀ(q) = I − Jᵀ·Λ·J·M⁻¹, shape (7, 7), the dynamically consistent null-space projector."""
    posture_damping: np.ndarray
    """D₀(q), N·m·s/rad, shape (7,), from the diagonal of M(q)."""


class CartesianImpedance:
    """τ = Jᵀ[Λ(a_d − J̇q̇) + K·e + D·ė] + C(q, q̇)q̇ + g(q) + Nᵀτ₀, saturated at the torque limits.

    With this law the closed-loop task-space error obeys Λ·ë + D·ė + K·e = 0. D is designed by double
    diagonalisation of (K, Λ), which damps each eigen-mode of that coupled spring-mass system with
    exactly the ratio ζ: with S = K^½·J·M⁻¹·Jᵀ·K^½ = V·diag(ω²)·Vᵀ (ω the modal frequencies),
    Λ = K^½·V·diag(ω⁻²)·Vᵀ·K^½ and D = 2ζ·K^½·V·diag(ω⁻¹)·Vᵀ·K^½ — one 6×6 eigh per design. The orientation error is
    log3(R_d·Rᵀ), the rotation vector taking the TCP to the set-point in base-aligned axes. Nᵀ =
    I − Jᵀ·Λ·J·M⁻¹ is the dynamically consistent null-space projector, so the posture torque τ₀ =
    K₀(q₀ − q) − D₀q̇ produces no TCP acceleration.

    Parameters
    ----------
    gains : default the profile's stiffness with the damping and posture terms of :class:`ImpedanceGains`.
    posture : q₀, rad, shape (7,); default the profile's ``home_q``.
    design_period : s between two designs of Λ, D and Nᵀ (the eigh and the inverse mass matrix), when
        :meth:`torque` is given the time; the error, J, J̇·dq and C·dq + g are those of every step.
    dynamics : where the pose, J, J̇·dq, M and C·dq + g come from: the Pinocchio ``model`` (default), or the
        simulated arm's :class:`~ktdsl.robot.control.arm_servo.ArmServo`, MuJoCo's own terms of the step.
    """

    def __init__(
        self,
        model: ArmModel,
        gains: ImpedanceGains | None = None,
        posture: np.ndarray | None = None,
        design_period: float = DESIGN_PERIOD,
        dynamics: ArmModel | ArmServo | None = None,
    ):
        self.model = model
        self.dynamics = model if dynamics is None else dynamics
        profile = model.profile
        default = ImpedanceGains(profile.translational_stiffness, profile.rotational_stiffness)
        self.gains = default if gains is None else gains
        g = self.gains
        self.stiffness = np.array([g.translational] * 3 + [g.rotational] * 3)
        self.posture = model.profile.home_q.copy() if posture is None else np.array(posture, dtype=float)
        self._sqrt_k = np.sqrt(self.stiffness)
        self._min_omega2 = g.min_mode_frequency**2
        self._two_zeta = 2.0 * g.damping_ratio
        self._two_zeta_posture = 2.0 * g.nullspace_damping_ratio
        self._torque_high = model.profile.torque_limits
        self.design_period = design_period
        self.design: TaskSpaceDesign | None = None
        """The last design; :meth:`torque` makes it."""
        self._designed_at = -float("inf")
        self._design_expires = -float("inf")
        self._servo = self.dynamics if isinstance(self.dynamics, ArmServo) else None
        self._servo_design: TaskSpaceDesign | None = None
        if self._servo is not None:
            self._servo_design = TaskSpaceDesign(*self._servo.design)
            self._servo.set_law(
                self._sqrt_k, self._min_omega2, self._two_zeta, self._two_zeta_posture, self.stiffness,
                g.nullspace_stiffness, self._torque_high,
            )  # fmt: skip

    def torque(
        self, q: np.ndarray, dq: np.ndarray, reference: CartesianReference, t: float | None = None
    ) -> np.ndarray:
        """Joint torques, N·m, shape (7,), at ``q``, ``dq`` (shape (7,)) to track ``reference``.

        ``t``: the time, s; with it the design (Λ, D, Nᵀ, D₀) is made again only every ``design_period`` s
        (and whenever ``t`` leaves the period, e.g. a new run); without it, at every call: the exact law.
        """
        fresh = self._design_due(t)
        state = self.dynamics.state(q, dq, masses=fresh)
        if fresh:
            try:
                self.design = self.design_at(state)
            except np.linalg.LinAlgError as error:
                raise RobotError(f"The task-space design failed at q = {np.asarray(q).tolist()}: {error}") from None
            self._designed(t)
        return self.torque_at(state, q, dq, reference)

    def step(
        self,
        held: np.ndarray,
        age: float,
        t: float,
        alpha: float = 1.0,
        before_kind: int = BLEND_NONE,
        before_held: np.ndarray = NO_SETPOINT,
        before_torque: np.ndarray = NO_TORQUE,
    ) -> None:
        """One physics step of the simulated arm under this law, as one compiled call (``dynamics`` must be an
        :class:`~ktdsl.robot.control.arm_servo.ArmServo`); the torque applied is then the arm's ``tau``.

        ``held``: the set-point (:meth:`CartesianReference.packed`), carried on by ``age`` s. The torque is the
        one :meth:`torque` gives after :meth:`ArmServo.begin <ktdsl.robot.control.arm_servo.ArmServo.begin>` with
        that reference carried on (:meth:`CartesianReference.carried_on`), to the bit. ``alpha`` and the
        ``before_*`` arguments blend another law out (:func:`~ktdsl.robot.control.arm_servo.impedance_step`).
        """
        servo = self._servo
        if servo is None:
            raise RobotError("CartesianImpedance.step needs the simulated arm's servo as its dynamics")
        # A design the general path made (during a blend) is not in the servo's workspace: make it there.
        fresh = self._design_due(t) or self.design is not self._servo_design
        try:
            impedance_step(
                servo.integers, servo.work, held, self.posture, age, fresh, alpha, before_kind, before_held,
                before_torque,
            )
        except np.linalg.LinAlgError as error:
            raise RobotError(f"The task-space design failed at q = {servo.arm.q.tolist()}: {error}") from None
        if fresh:
            self.design = self._servo_design
            self._designed(t)

    def _design_due(self, t: float | None) -> bool:
        """Whether the design is to be made anew at ``t`` (always without a time, or outside the period)."""
        return t is None or not self._designed_at <= t < self._design_expires

    def _designed(self, t: float | None) -> None:
        self._designed_at = -float("inf") if t is None else t
        self._design_expires = self._designed_at + self.design_period - _SLACK

    def design_at(self, state: ArmState) -> TaskSpaceDesign:
        """Λ(q), D(q), Nᵀ(q) and D₀(q) from an :class:`ArmState` computed with its mass matrices."""
        assert state.mass is not None and state.mass_inv is not None
        jac = state.jacobian
        rows, joints = jac.shape
        lam, damping, projector_t = np.empty((rows, rows)), np.empty((rows, rows)), np.empty((joints, joints))
        task_space_design(
            lam, damping, projector_t, jac, state.mass_inv, self._sqrt_k, self._min_omega2, self._two_zeta
        )
        d_posture = self._two_zeta_posture * np.sqrt(self.gains.nullspace_stiffness * state.mass.diagonal())
        return TaskSpaceDesign(lam, damping, projector_t, d_posture)

    def torque_at(self, state: ArmState, q: np.ndarray, dq: np.ndarray, reference: CartesianReference) -> np.ndarray:
        """As :meth:`torque`, from an :class:`ArmState` already computed at (q, dq), with the last :attr:`design`."""
        design = self.design
        assert design is not None, "torque_at needs a design: call torque first"
        # The whole law is compiled (impedance_kernel.py), since this runs at every physics step.
        tau = np.empty(len(q))
        impedance_torque(
            tau,
            state.pose.homogeneous,
            reference.rotation,
            reference.translation,
            state.jacobian,
            q,
            dq,
            state.dj_dq,
            state.nle,
            reference.twist,
            reference.accel,
            design.inertia,
            design.damping,
            design.projector_t,
            design.posture_damping,
            self.stiffness,
            self.gains.nullspace_stiffness,
            self.posture,
            self._torque_high,
        )
        return tau
