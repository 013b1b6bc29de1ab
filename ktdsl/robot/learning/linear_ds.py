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
from numpy.typing import ArrayLike

from ktdsl.errors import RobotError
from ktdsl.robot.geometry.rotations import rotate, rotation_vector
from ktdsl.robot.geometry.shapes import as_array
from ktdsl.robot.learning.motion_kernels import FOA_OUT, fixed_speed_steps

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

    def start(self, pose: ArrayLike, twist: ArrayLike | None = None) -> LinearDSState:
        """Begin at ``pose`` (7,) with velocity ``twist`` (6,) (default at rest)."""
        pose = as_array("pose", pose, (7,)).copy()
        twist = np.zeros(6) if twist is None else as_array("twist", twist, (6,)).copy()
        return LinearDSState(pose, twist, np.zeros(6))

    def step(self, state: LinearDSState, goal: ArrayLike, dt: float, steps: int = 1) -> LinearDSState:
        """Advance by ``steps`` steps of ``dt`` s toward ``goal`` (7,), the end pose in world coordinates now."""
        goal = np.asarray(goal, dtype=float)
        if self.speed == 0.0:
            for _ in range(steps):
                state = self._step_linear(state, goal, dt)
            return state
        out = np.empty(FOA_OUT)
        fixed_speed_steps(
            out, state.pose, state.twist, goal, self.speed, self.settle_time, self.max_angular_speed, dt, steps
        )
        return LinearDSState(out[:7], out[7:13], out[13:])

    def _step_linear(self, state: LinearDSState, goal: np.ndarray, dt: float) -> LinearDSState:
        p, q = state.pose[:3], state.pose[3:]
        error = np.concatenate([goal[:3] - p, rotation_vector(q, goal[3:])])
        accel = self.stiffness * error - self.damping * state.twist
        twist = state.twist + accel * dt
        pose = np.concatenate([p + twist[:3] * dt, rotate(q, twist[3:] * dt)])
        return LinearDSState(pose, twist, accel)
