"""Far-object motion (FOA): a point-to-point linear DS to an end pose, at a fixed Cartesian speed ε.

Two laws, chosen by ``speed`` (``Params.exec_speed``, ε):

- ``speed == 0``: the linear part of Eq. 3 (``ṗ = v``, ``v̇ = K (g - p) - D v``, and the same on the
  rotation vector ``e = log(Rg Rᵀ)``), the paper's own FOA. It converges slowly (the paper's executions
  trailed their teaching).
- ``speed > 0``: the paper's suggestion ``ṗ = ε v/‖v‖``. With the arm starting at rest the direction of
  the linear DS is the straight line to ``g``, so the wanted velocity is ``u (g - p)/‖g - p‖`` with the
  speed ``u = min(ε, ‖g - p‖/T_s)``: constant ε far away, and first-order convergence with time constant
  ``T_s`` (``settle_time``) inside the radius ``ε T_s``, so it stops at ``g`` instead of chattering around
  it. The commanded velocity follows the wanted one with acceleration at most ``ε/T_s``, which is just
  the deceleration the braking needs: the reference ramps up from rest and turns smoothly when a
  perceived goal jumps, so the controller's feed-forward stays bounded. The orientation rotates about
  ``e`` so that it arrives with the position (its speed is ``‖e‖`` over the time the position still
  needs), capped at ``max_angular_speed`` and acceleration-limited the same way.

Poses are ``[x, y, z, qw, qx, qy, qz]`` in the world; the goal may move between steps.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ktdsl.errors import RobotError
from ktdsl.robot.geometry.rotations import matrix_to_quat, quat_to_matrix, rotate, rotation_vector
from ktdsl.robot.geometry.shapes import as_array
from ktdsl.robot.geometry.vectors import norm
from ktdsl.robot.learning.motion_kernels import fixed_speed_rates

DEFAULT_SETTLE_TIME = 0.1
"""T_s, s: from 1 cm off to under 1 mm in about 0.25 s."""
DEFAULT_MAX_ANGULAR_SPEED = 1.5
"""rad/s: a wrist turn of 90° takes at least a second."""


class LinearDSState(NamedTuple):
    """The reference of a running FOA; rates are world-frame."""

    pose: np.ndarray
    """Pose (7,)."""
    twist: np.ndarray
    """Linear then angular velocity (6,)."""
    accel: np.ndarray
    """Linear then angular acceleration (6,), the controller's feed-forward."""


class LinearDS:
    """The FOA law of the module docstring; ``stiffness`` K applies when ``speed`` is 0."""

    def __init__(
        self,
        speed: float = 0.25,
        stiffness: float = 70.0,
        settle_time: float = DEFAULT_SETTLE_TIME,
        max_angular_speed: float = DEFAULT_MAX_ANGULAR_SPEED,
    ):
        if speed < 0.0:
            raise RobotError(f"Expected a non-negative FOA speed, got {speed}")
        if not (stiffness > 0.0 and settle_time > 0.0 and max_angular_speed > 0.0):
            raise RobotError("Expected a positive FOA stiffness, settle time and angular speed")
        self.speed = float(speed)
        self.stiffness = float(stiffness)
        self.damping = 2.0 * np.sqrt(self.stiffness)
        self.settle_time = float(settle_time)
        self.max_angular_speed = float(max_angular_speed)
        self._rates = np.empty(8)
        """Scratch for the compiled step (motion_kernels.py): velocity, ω, distance, angle."""
        self._goal_rotation: tuple[bytes, np.ndarray] = (b"", np.eye(3))
        """The last goal orientation's quaternion bytes and matrix: a goal stays put for many steps."""

    def start(self, pose: ArrayLike, twist: ArrayLike | None = None) -> LinearDSState:
        """Begin at ``pose`` (7,) with velocity ``twist`` (6,) (default at rest)."""
        pose = as_array("pose", pose, (7,)).copy()
        twist = np.zeros(6) if twist is None else as_array("twist", twist, (6,)).copy()
        return LinearDSState(pose, twist, np.zeros(6))

    def step(self, state: LinearDSState, goal: ArrayLike, dt: float) -> LinearDSState:
        """Advance by ``dt`` s toward ``goal`` (7,), the end pose in world coordinates now."""
        goal = np.asarray(goal, dtype=float)
        if self.speed == 0.0:
            return self._step_linear(state, goal, dt)
        return self._step_fixed_speed(state, goal, dt)

    def _step_linear(self, state: LinearDSState, goal: np.ndarray, dt: float) -> LinearDSState:
        p, q = state.pose[:3], state.pose[3:]
        error = np.concatenate([goal[:3] - p, rotation_vector(q, goal[3:])])
        accel = self.stiffness * error - self.damping * state.twist
        twist = state.twist + accel * dt
        pose = np.concatenate([p + twist[:3] * dt, rotate(q, twist[3:] * dt)])
        return LinearDSState(pose, twist, accel)

    def _step_fixed_speed(self, state: LinearDSState, goal: np.ndarray, dt: float) -> LinearDSState:
        p, q = state.pose[:3], state.pose[3:]
        offset = goal[:3] - p
        # rotation_vector and rotate spelled out, so the orientation's matrix is made once per step.
        r = quat_to_matrix(q)
        turn = pin.log3(self._rotation_of(goal[3:]) @ r.T)
        rates = self._rates
        fixed_speed_rates(rates, offset, turn, state.twist, self.speed, self.settle_time, self.max_angular_speed, dt)
        twist = rates[:6].copy()
        distance, angle = rates[6], rates[7]
        # Land on the goal rather than step over it.
        p_next = goal[:3].copy() if norm(twist[:3]) * dt >= distance else p + twist[:3] * dt
        omega = twist[3:]
        q_next = goal[3:].copy() if norm(omega) * dt >= angle else matrix_to_quat(pin.exp3(omega * dt) @ r, near=q)
        accel = (twist - state.twist) / dt
        return LinearDSState(np.concatenate([p_next, q_next]), twist, accel)

    def _rotation_of(self, quat: np.ndarray) -> np.ndarray:
        key = quat.tobytes()
        if self._goal_rotation[0] != key:
            self._goal_rotation = (key, quat_to_matrix(quat))
        return self._goal_rotation[1]
