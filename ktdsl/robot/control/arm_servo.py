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
from numba import carray, njit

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
    float_pointer,
    function_addresses,
    int_pointer,
)

SETPOINT_PERIOD = 0.01
"""s between two set-points from the Robot Manager: the supervisor's tick, 5 physics steps of 2 ms."""
MAX_EXTRAPOLATION = SETPOINT_PERIOD
"""s the servo carries a set-point on at most: if none follows, it holds where that left it (a watchdog)."""


# The servo's workspace: one float64 array, so a compiled call takes a handful of arguments (numba's dispatch
# costs about 0.1 µs an argument, a 2 ms step has 18 µs of physics). Offsets of its fields:
BASE, POSE, JACOBIAN, DJ_DQ, NLE, MASS, MASS_INV = 0, 16, 32, 74, 80, 87, 136
INERTIA, DAMPING, PROJECTOR_T, POSTURE_DAMPING = 185, 221, 257, 306
SQRT_K, STIFFNESS, TORQUE_LIMITS, TAU, SCALARS, SCRATCH = 313, 319, 325, 332, 339, 343
"""SCALARS: ω²_min, 2ζ, 2ζ₀, K₀; SCRATCH: MuJoCo's Jacobian and its rate, 2 × 3 × nv each."""
# And its integers: MuJoCo's function addresses (mujoco_calls.py), the model and data, the arm, and where in
# MuJoCo's arrays the arm's entries are.
FIRST_DOF, SITE, SITE_BODY, NV, NC = 6, 7, 8, 9, 10
MODEL, DATA = 4, 5
AT_SITE_XPOS, AT_SITE_XMAT, AT_QPOS, AT_QVEL, AT_CTRL = range(11, 16)
AT_M, AT_ROW_START, AT_ROW_COUNT, AT_COLUMNS, AT_BIAS = range(16, 21)
_INTEGERS = 21


@njit(cache=True, nogil=True)
def arm_state_into(integers, work, masses):
    """The arm's terms after ``mj_step1`` into ``work``, in the base frame ``work[BASE]`` (4, 4): the TCP pose
    (4, 4), the Jacobian (6, 7), J̇·q̇ (6,), C·q̇ + g (7,) and, if ``masses``, the arm's block of M (7, 7).

    MuJoCo's sparse M holds in each dof's row its ancestors up to the diagonal (``data.M``, ``model.M_rowadr``,
    ``M_rownnz``, ``M_colind``).
    """
    nv, first = integers[NV], integers[FIRST_DOF]
    base = work[BASE : BASE + 16].reshape((4, 4))
    pose = work[POSE : POSE + 16].reshape((4, 4))
    jacobian = work[JACOBIAN : JACOBIAN + 42].reshape((6, 7))
    scratch = work[SCRATCH : SCRATCH + 12 * nv].reshape((4, 3, nv))
    address = work.ctypes.data + 8 * SCRATCH
    row = 8 * 3 * nv
    call_jac_site(integers[JAC_SITE], integers[MODEL], integers[DATA], address, address + row, integers[SITE])
    point_address = integers[AT_SITE_XPOS]
    call_jac_dot(
        integers[JAC_DOT], integers[MODEL], integers[DATA], address + 2 * row, address + 3 * row, point_address,
        integers[SITE_BODY],
    )  # fmt: skip
    point = carray(float_pointer(point_address), 3)
    rotation = carray(float_pointer(integers[AT_SITE_XMAT]), 9)
    qvel = carray(float_pointer(integers[AT_QVEL]), 7)
    for i in range(3):
        pose[i, 3] = (
            base[0, i] * (point[0] - base[0, 3])
            + base[1, i] * (point[1] - base[1, 3])
            + base[2, i] * (point[2] - base[2, 3])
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
                    base[0, i] * scratch[half, 0, dof] + base[1, i] * scratch[half, 1, dof]
                    + base[2, i] * scratch[half, 2, dof]
                )  # fmt: skip
                rate += (
                    base[0, i] * scratch[2 + half, 0, dof] + base[1, i] * scratch[2 + half, 1, dof]
                    + base[2, i] * scratch[2 + half, 2, dof]
                ) * qvel[c]  # fmt: skip
            work[DJ_DQ + 3 * half + i] = rate
    bias = carray(float_pointer(integers[AT_BIAS]), 7)
    for c in range(7):
        work[NLE + c] = bias[c]
    if masses:
        mass = work[MASS : MASS + 49].reshape((7, 7))
        inertia = carray(float_pointer(integers[AT_M]), integers[NC])
        columns = carray(int_pointer(integers[AT_COLUMNS]), integers[NC])
        row_start = carray(int_pointer(integers[AT_ROW_START]), 7)
        row_count = carray(int_pointer(integers[AT_ROW_COUNT]), 7)
        for c in range(7):
            for k in range(row_start[c], row_start[c] + row_count[c]):
                j = columns[k] - first
                if 0 <= j < 7:
                    mass[c, j] = inertia[k]
                    mass[j, c] = inertia[k]
        mass_inverse_into(work[MASS_INV : MASS_INV + 49].reshape((7, 7)), mass)


@njit(cache=True, nogil=True)
def mass_inverse_into(out, mass):
    """``out`` (7, 7) ← M⁻¹, symmetrised (LAPACK's inverse, through SciPy, as in every compiled caller)."""
    inverse = np.linalg.inv(mass)
    n = mass.shape[0]
    for i in range(n):
        for j in range(n):
            out[i, j] = 0.5 * (inverse[i, j] + inverse[j, i])


@njit(cache=True, nogil=True)
def advance_reference_into(rotation, translation, twist, accel, held, age):
    """The set-point ``held`` = [R (9), p (3), twist (6), accel (6)] carried on by ``age`` s (negative: back),
    along its twist and acceleration: p + v·t + ½a·t², exp((ω + ½α·t)·t)·R, twist + accel·t. Beyond
    :data:`MAX_EXTRAPOLATION` it stops there, at rest (no set-point followed: the watchdog)."""
    stopped = age > MAX_EXTRAPOLATION
    if stopped:
        age = MAX_EXTRAPOLATION
    turn = np.empty(3)
    for i in range(3):
        translation[i] = held[9 + i] + (held[12 + i] + 0.5 * held[18 + i] * age) * age
        turn[i] = (held[15 + i] + 0.5 * held[21 + i] * age) * age
    for i in range(6):
        twist[i] = 0.0 if stopped else held[12 + i] + held[18 + i] * age
        accel[i] = 0.0 if stopped else held[18 + i]
    step = np.empty((3, 3))
    exp3_into(step, turn)
    for i in range(3):
        for j in range(3):
            rotation[i, j] = step[i, 0] * held[j] + step[i, 1] * held[3 + j] + step[i, 2] * held[6 + j]


BLEND_NONE, BLEND_TORQUE, BLEND_IMPEDANCE = 0, 1, 2
"""What :func:`impedance_step` fades out: nothing, a torque given (gravity compensation), or the law at another
set-point."""
NO_SETPOINT, NO_TORQUE = np.zeros(24), np.zeros(7)
"""The ``before_held`` and ``before_torque`` of a step that blends nothing."""


@njit(cache=True, nogil=True)
def impedance_step(integers, work, held, posture, age, redesign, alpha, before_kind, before_held, before_torque):
    """One physics step under the impedance law: ``mj_step1``, the arm's terms, the design when ``redesign``,
    the set-point ``held`` carried on by ``age`` s, the law (into ``work[TAU]`` and the arm's motors), ``mj_step2``.

    During a mode switch's blend the torque is ``alpha``·τ + (1 − ``alpha``)·τ_before, where τ_before is
    ``before_torque`` (``before_kind`` :data:`BLEND_TORQUE`) or the law at the set-point ``before_held``
    (:data:`BLEND_IMPEDANCE`), as :meth:`~ktdsl.robot.control.mode_switch.ModeSwitch.torque` blends them.

    The same kernels as :meth:`ArmServo.state` with
    :meth:`~ktdsl.robot.control.cartesian_impedance.CartesianImpedance.torque`, in the same order, so the
    two give the same torques to the bit.
    """
    call_model_data(integers[STEP1], integers[MODEL], integers[DATA])
    arm_state_into(integers, work, redesign)
    jacobian = work[JACOBIAN : JACOBIAN + 42].reshape((6, 7))
    inertia = work[INERTIA : INERTIA + 36].reshape((6, 6))
    damping = work[DAMPING : DAMPING + 36].reshape((6, 6))
    projector_t = work[PROJECTOR_T : PROJECTOR_T + 49].reshape((7, 7))
    posture_damping = work[POSTURE_DAMPING : POSTURE_DAMPING + 7]
    sqrt_k = work[SQRT_K : SQRT_K + 6]
    min_omega2, two_zeta, two_zeta_posture, posture_stiffness = work[SCALARS : SCALARS + 4]
    if redesign:
        mass_inv = work[MASS_INV : MASS_INV + 49].reshape((7, 7))
        task_space_design(inertia, damping, projector_t, jacobian, mass_inv, sqrt_k, min_omega2, two_zeta)
        for j in range(7):
            posture_damping[j] = two_zeta_posture * math.sqrt(posture_stiffness * work[MASS + 8 * j])
    rotation, translation, twist, accel = np.empty((3, 3)), np.empty(3), np.empty(6), np.empty(6)
    advance_reference_into(rotation, translation, twist, accel, held, age)
    q = carray(float_pointer(integers[AT_QPOS]), 7)
    dq = carray(float_pointer(integers[AT_QVEL]), 7)
    tau = work[TAU : TAU + 7]
    pose = work[POSE : POSE + 16].reshape((4, 4))
    dj_dq, nle = work[DJ_DQ : DJ_DQ + 6], work[NLE : NLE + 7]
    stiffness, torque_limits = work[STIFFNESS : STIFFNESS + 6], work[TORQUE_LIMITS : TORQUE_LIMITS + 7]
    impedance_torque(
        tau, pose, rotation, translation, jacobian, q, dq, dj_dq, nle, twist, accel, inertia, damping, projector_t,
        posture_damping, stiffness, posture_stiffness, posture, torque_limits,
    )  # fmt: skip
    if before_kind != BLEND_NONE:
        before = before_torque
        if before_kind == BLEND_IMPEDANCE:
            before = np.empty(7)
            impedance_torque(
                before, pose, before_held[:9].reshape((3, 3)), before_held[9:12], jacobian, q, dq, dj_dq, nle,
                before_held[12:18], before_held[18:], inertia, damping, projector_t, posture_damping, stiffness,
                posture_stiffness, posture, torque_limits,
            )  # fmt: skip
        for j in range(7):
            tau[j] = alpha * tau[j] + (1.0 - alpha) * before[j]
    ctrl = carray(float_pointer(integers[AT_CTRL]), 7)
    for j in range(7):
        ctrl[j] = tau[j]
    call_model_data(integers[STEP2], integers[MODEL], integers[DATA])


class ArmServo:
    """The arm's terms from MuJoCo's forward pass, and the physics step under the impedance law.

    ``begin`` (``mj_step1``), :meth:`state`, a torque, ``finish`` (the motors and ``mj_step2``) is the general
    step, for any law or blend of laws; :func:`impedance_step` on :attr:`integers` and :attr:`work` is the same
    for the impedance law alone, as one compiled call. Everything is in the arm's base frame, the frame of the
    Pinocchio model.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, arm: Arm, base: pin.SE3):
        self.model, self.data, self.arm = model, data, arm
        site, first = arm.tcp_site_id, int(arm.dof_adr[0])
        self.work = np.zeros(SCRATCH + 12 * model.nv)
        self.work[BASE : BASE + 16] = base.homogeneous.ravel()
        integers = np.zeros(_INTEGERS, dtype=np.int64)
        integers[:4] = function_addresses()
        integers[MODEL], integers[DATA] = model._address, data._address
        integers[FIRST_DOF], integers[SITE], integers[SITE_BODY] = first, site, model.site_bodyid[site]
        integers[NV], integers[NC] = model.nv, len(data.M)
        # Addresses of the arm's entries: MuJoCo allocates every array of a model and its data once, so they hold
        # for the servo's life (it keeps both).
        at = (
            data.site_xpos[site], data.site_xmat[site], data.qpos[arm.qpos_adr[0] :], data.qvel[first:],
            data.ctrl[arm.actuator_ids[0] :], data.M, model.M_rowadr[first:], model.M_rownnz[first:], model.M_colind,
            data.qfrc_bias[first:],
        )  # fmt: skip
        integers[AT_SITE_XPOS:] = [a.ctypes.data for a in at]
        self.integers = integers
        work = self.work
        self.design = (
            work[INERTIA : INERTIA + 36].reshape(6, 6), work[DAMPING : DAMPING + 36].reshape(6, 6),
            work[PROJECTOR_T : PROJECTOR_T + 49].reshape(7, 7), work[POSTURE_DAMPING : POSTURE_DAMPING + 7],
        )  # fmt: skip
        """Λ, D, Nᵀ and D₀ as :func:`impedance_step` makes them (views of :attr:`work`)."""

    def set_law(
        self, sqrt_k: np.ndarray, min_omega2: float, two_zeta: float, two_zeta_posture: float,
        stiffness: np.ndarray, posture_stiffness: float, torque_limits: np.ndarray,
    ) -> None:  # fmt: skip
        """The impedance law's constants :func:`impedance_step` uses: √K (6,), ω²_min, 2ζ, 2ζ₀, K (6,), K₀ and the
        torque limits (7,)."""
        work = self.work
        work[SQRT_K : SQRT_K + 6], work[STIFFNESS : STIFFNESS + 6] = sqrt_k, stiffness
        work[TORQUE_LIMITS : TORQUE_LIMITS + 7] = torque_limits
        work[SCALARS : SCALARS + 4] = min_omega2, two_zeta, two_zeta_posture, posture_stiffness

    def begin(self) -> None:
        """``mj_step1``: the forward pass of the positions and velocities the step starts from."""
        mujoco.mj_step1(self.model, self.data)

    def state(self, q: np.ndarray, dq: np.ndarray, masses: bool = True) -> ArmState:
        """The arm's terms after :meth:`begin`, as :meth:`ArmModel.state <ktdsl.robot.control.arm_model.ArmModel.state>`
        gives them; ``q`` and ``dq`` are the data's own (MuJoCo's pass was made at them)."""
        del q, dq
        work = self.work
        arm_state_into(self.integers, work, masses)
        mass = work[MASS : MASS + 49].reshape(7, 7).copy() if masses else None
        mass_inv = work[MASS_INV : MASS_INV + 49].reshape(7, 7).copy() if masses else None
        return ArmState(
            pin.SE3(work[POSE : POSE + 16].reshape(4, 4)), work[JACOBIAN : JACOBIAN + 42].reshape(6, 7).copy(),
            work[DJ_DQ : DJ_DQ + 6].copy(), mass, mass_inv, work[NLE : NLE + 7].copy(),
        )  # fmt: skip

    def finish(self, tau: np.ndarray) -> None:
        """Command ``tau`` (7,), N·m, and ``mj_step2``: the rest of the physics step."""
        self.arm.apply(tau)
        mujoco.mj_step2(self.model, self.data)
