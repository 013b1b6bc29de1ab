"""The simulated arm's own controller: the impedance law at every physics step, on MuJoCo's model of the arm.

A torque-controlled arm runs its Cartesian impedance law in its own controller at the servo rate, on the
controller's own model of the arm, while the application streams set-points at a slower rate: the KUKA
LWR's Cartesian impedance mode takes FRI set-points, the Franka's (franky) takes them at 200 Hz and servos
at 1 kHz. The simulated arm does the same. The Robot Manager sends a set-point each supervisor tick
(:data:`SETPOINT_PERIOD`); between set-points the servo carries the reference on along its own twist and
acceleration, and at every 2 ms physics step it computes the law from MuJoCo's forward pass of that step:
the TCP pose, its Jacobian and J̇·q̇, the mass matrix and the bias forces C·q̇ + g. Those are the physics'
own terms, computed by ``mj_step1`` anyway, so the law costs no second pass of the dynamics; and the whole
step (``mj_step1``, the law, ``mj_step2``) is one compiled call (``sim/mujoco_calls.py``).

They agree with the Pinocchio model the rest of the controller uses (arm_model.py) to rounding in the pose,
Jacobian and J̇·q̇; the mass matrix and the bias forces differ by the fingers, which MuJoCo has at their
actual opening and Pinocchio locked at mid-stroke (under 4e-4 kg·m² and 3e-5 N·m; see
tests/robot/control/test_arm_servo.py).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pinocchio as pin
from numba import njit

from ktdsl.robot.control.arm_model import ArmState
from ktdsl.robot.control.impedance_kernel import impedance_torque, task_space_design
from ktdsl.robot.geometry.so3_kernels import exp3_into
from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.mujoco_calls import (
    JAC_DOT,
    JAC_SITE,
    STEP1,
    STEP2,
    call_jac_dot,
    call_jac_site,
    call_model_data,
    function_addresses,
)

SETPOINT_PERIOD = 0.01
"""s between two set-points from the Robot Manager: the supervisor's tick, 5 physics steps of 2 ms."""
MAX_EXTRAPOLATION = SETPOINT_PERIOD
"""s the servo carries a set-point on at most: if none follows, it holds where that left it (a watchdog)."""


@njit(cache=True, nogil=True)
def arm_state_into(
    functions, model, data, indices, base, site_xpos, site_xmat, qvel, inertia, row_start, row_count, columns,
    bias, jacobians, jacobian_rates, pose, jacobian, dj_dq, nle, mass, masses,
):  # fmt: skip
    """The arm's terms after ``mj_step1``, in the base frame ``base`` (4, 4): ``pose`` (4, 4), ``jacobian`` (6, 7),
    ``dj_dq`` (6,), ``nle`` (7,) and, if ``masses``, the arm's block of the mass matrix ``mass`` (7, 7).

    ``indices``: the arm's first dof, the TCP site and the site's body. ``jacobians`` and ``jacobian_rates``
    (2, 3, nv) are scratch for MuJoCo's translational and rotational rows; ``inertia``, ``row_start``,
    ``row_count`` and ``columns`` are MuJoCo's sparse mass matrix (``data.M``, ``model.M_rowadr``,
    ``M_rownnz``, ``M_colind``), each row holding its dof's ancestors up to the diagonal.
    """
    first, site, body = indices[0], indices[1], indices[2]
    call_jac_site(functions[JAC_SITE], model, data, jacobians[0].ctypes.data, jacobians[1].ctypes.data, site)
    point = site_xpos[site]
    call_jac_dot(
        functions[JAC_DOT], model, data, jacobian_rates[0].ctypes.data, jacobian_rates[1].ctypes.data,
        point.ctypes.data, body,
    )  # fmt: skip
    rotation = site_xmat[site]
    for i in range(3):
        pose[i, 3] = (
            base[0, i] * (point[0] - base[0, 3]) + base[1, i] * (point[1] - base[1, 3]) + base[2, i] * (point[2] - base[2, 3])
        )
        for j in range(3):
            pose[i, j] = base[0, i] * rotation[j] + base[1, i] * rotation[3 + j] + base[2, i] * rotation[6 + j]
        pose[3, i] = 0.0
    pose[3, 3] = 1.0
    for half in range(2):
        for i in range(3):
            rate = 0.0
            for c in range(7):
                dof = first + c
                jacobian[3 * half + i, c] = (
                    base[0, i] * jacobians[half, 0, dof] + base[1, i] * jacobians[half, 1, dof]
                    + base[2, i] * jacobians[half, 2, dof]
                )  # fmt: skip
                rate += (
                    base[0, i] * jacobian_rates[half, 0, dof] + base[1, i] * jacobian_rates[half, 1, dof]
                    + base[2, i] * jacobian_rates[half, 2, dof]
                ) * qvel[dof]  # fmt: skip
            dj_dq[3 * half + i] = rate
    for c in range(7):
        nle[c] = bias[first + c]
    if masses:
        for c in range(7):
            row = first + c
            for k in range(row_start[row], row_start[row] + row_count[row]):
                j = columns[k] - first
                if 0 <= j < 7:
                    mass[c, j] = inertia[k]
                    mass[j, c] = inertia[k]


@njit(cache=True, nogil=True)
def mass_inverse_into(out, mass):
    """``out`` (7, 7) ← M⁻¹, symmetrised (LAPACK's inverse, through SciPy, as in every compiled caller)."""
    inverse = np.linalg.inv(mass)
    n = mass.shape[0]
    for i in range(n):
        for j in range(n):
            out[i, j] = 0.5 * (inverse[i, j] + inverse[j, i])


@njit(cache=True, nogil=True)
def advance_reference_into(rotation, translation, twist, held, age):
    """The set-point ``held`` = [R (9), p (3), twist (6), accel (6)] carried on by ``age`` s (negative: back),
    along its twist and acceleration: p + v·t + ½a·t², exp((ω + ½α·t)·t)·R, twist + accel·t."""
    turn = np.empty(3)
    for i in range(3):
        translation[i] = held[9 + i] + (held[12 + i] + 0.5 * held[18 + i] * age) * age
        turn[i] = (held[15 + i] + 0.5 * held[21 + i] * age) * age
    for i in range(6):
        twist[i] = held[12 + i] + held[18 + i] * age
    step = np.empty((3, 3))
    exp3_into(step, turn)
    for i in range(3):
        for j in range(3):
            rotation[i, j] = step[i, 0] * held[j] + step[i, 1] * held[3 + j] + step[i, 2] * held[6 + j]


@njit(cache=True, nogil=True)
def impedance_step(
    functions, model, data, indices, base, site_xpos, site_xmat, qpos, qvel, ctrl, inertia, row_start, row_count,
    columns, bias, jacobians, jacobian_rates, pose, jacobian, dj_dq, nle, mass, mass_inv,
    held, age, redesign, design_inertia, design_damping, design_projector_t, design_posture_damping,
    sqrt_k, min_omega2, two_zeta, two_zeta_posture, stiffness, posture_stiffness, posture, torque_limits, tau,
):  # fmt: skip
    """One physics step under the impedance law: ``mj_step1``, the arm's terms, the design when ``redesign``
    (into the ``design_*`` arrays), the set-point ``held`` carried on by ``age`` s, the law into ``tau`` and
    the arm's motors (``indices[3]`` the first qpos, ``indices[4]`` the first actuator), ``mj_step2``.

    The same kernels as :meth:`ArmServo.state` with
    :meth:`~ktdsl.robot.control.cartesian_impedance.CartesianImpedance.torque`, in the same order, so the
    two give the same torques to the bit.
    """
    call_model_data(functions[STEP1], model, data)
    arm_state_into(
        functions, model, data, indices, base, site_xpos, site_xmat, qvel, inertia, row_start, row_count, columns,
        bias, jacobians, jacobian_rates, pose, jacobian, dj_dq, nle, mass, redesign,
    )  # fmt: skip
    first_dof, first_qpos, first_motor = indices[0], indices[3], indices[4]
    q, dq = qpos[first_qpos : first_qpos + 7], qvel[first_dof : first_dof + 7]
    if redesign:
        mass_inverse_into(mass_inv, mass)
        task_space_design(
            design_inertia, design_damping, design_projector_t, jacobian, mass_inv, sqrt_k, min_omega2, two_zeta
        )
        for j in range(7):
            design_posture_damping[j] = two_zeta_posture * math.sqrt(posture_stiffness * mass[j, j])
    rotation, translation, twist = np.empty((3, 3)), np.empty(3), np.empty(6)
    advance_reference_into(rotation, translation, twist, held, age)
    impedance_torque(
        tau, pose, rotation, translation, jacobian, q, dq, dj_dq, nle, twist, held[18:], design_inertia,
        design_damping, design_projector_t, design_posture_damping, stiffness, posture_stiffness, posture,
        torque_limits,
    )  # fmt: skip
    for j in range(7):
        ctrl[first_motor + j] = tau[j]
    call_model_data(functions[STEP2], model, data)


class ArmServo:
    """The arm's terms from MuJoCo's forward pass, and the physics step under the impedance law.

    ``begin`` (``mj_step1``), :meth:`state`, a torque, ``finish`` (the motors and ``mj_step2``) is the general
    step, for any law or blend of laws; :meth:`impedance_step` is the same for the impedance law alone, as one
    compiled call. Everything is in the arm's base frame, the frame of the Pinocchio model.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, arm: Arm, base: pin.SE3):
        self.model, self.data, self.arm = model, data, arm
        site = arm.tcp_site_id
        indices = np.array([arm.dof_adr[0], site, model.site_bodyid[site], arm.qpos_adr[0], arm.actuator_ids[0]])
        nv = model.nv
        self.pose, self.jacobian, self.dj_dq = np.zeros((4, 4)), np.zeros((6, 7)), np.zeros(6)
        self.nle, self.mass, self.mass_inv = np.zeros(7), np.zeros((7, 7)), np.zeros((7, 7))
        # Every array the kernels read, made once: data's arrays are views of buffers MuJoCo never moves.
        self._terms = (
            function_addresses(), model._address, data._address, indices, base.homogeneous, data.site_xpos,
            data.site_xmat,
        )  # fmt: skip
        self._sparse = (data.M, model.M_rowadr, model.M_rownnz, model.M_colind, data.qfrc_bias)
        self._scratch = (np.zeros((2, 3, nv)), np.zeros((2, 3, nv)))
        self._outputs = (self.pose, self.jacobian, self.dj_dq, self.nle, self.mass)
        self._motors = (data.qpos, data.qvel, data.ctrl)

    def begin(self) -> None:
        """``mj_step1``: the forward pass of the positions and velocities the step starts from."""
        mujoco.mj_step1(self.model, self.data)

    def state(self, q: np.ndarray, dq: np.ndarray, masses: bool = True) -> ArmState:
        """The arm's terms after :meth:`begin`, as :meth:`ArmModel.state <ktdsl.robot.control.arm_model.ArmModel.state>`
        gives them; ``q`` and ``dq`` are the data's own (MuJoCo's pass was made at them)."""
        del q, dq
        arm_state_into(*self._terms, self.data.qvel, *self._sparse, *self._scratch, *self._outputs, masses)
        if not masses:
            return ArmState(pin.SE3(self.pose), self.jacobian.copy(), self.dj_dq.copy(), None, None, self.nle.copy())
        mass_inverse_into(self.mass_inv, self.mass)
        return ArmState(
            pin.SE3(self.pose), self.jacobian.copy(), self.dj_dq.copy(), self.mass.copy(), self.mass_inv.copy(),
            self.nle.copy(),
        )  # fmt: skip

    def finish(self, tau: np.ndarray) -> None:
        """Command ``tau`` (7,), N·m, and ``mj_step2``: the rest of the physics step."""
        self.arm.apply(tau)
        mujoco.mj_step2(self.model, self.data)

    def impedance_step(self, held: np.ndarray, age: float, redesign: bool, design: tuple, law: tuple) -> np.ndarray:
        """One physics step under the impedance law (:func:`impedance_step`); returns the torque (7,) it applied.

        ``held``: the set-point as :func:`advance_reference_into` reads it; ``design``: Λ, D, Nᵀ, D₀ (made anew in
        place when ``redesign``); ``law``: √K, ω²_min, 2ζ, 2ζ₀, K, K₀, q₀, the torque limits.
        """
        qpos, qvel, ctrl = self._motors
        tau = np.empty(7)
        impedance_step(
            *self._terms, qpos, qvel, ctrl, *self._sparse, *self._scratch, *self._outputs, self.mass_inv, held, age,
            redesign, *design, *law, tau,
        )  # fmt: skip
        return tau
