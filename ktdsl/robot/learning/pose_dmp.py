"""A full-pose DMP (position DMP plus quaternion DMP) and its exact round trip through ``Primitive``.

A ``dmp`` primitive stores ``start`` and ``goal`` as ``[x, y, z, qw, qx, qy, qz]`` in its frame and
``weights`` as 6 rows (3 position, m; 3 orientation, rad) of N columns. Numbers are rounded to
:data:`DECIMALS` places when the primitive is made, so the model equals what the task file shows
and a second teaching of the same demonstration prints the same text.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from ktdsl.errors import RobotError
from ktdsl.grammar.model import Atom, Primitive, Term
from ktdsl.robot.geometry.rotations import matrix_to_quat, quat_to_matrix
from ktdsl.robot.geometry.shapes import as_array
from ktdsl.robot.learning.dmp import FitSettings, PositionDMP
from ktdsl.robot.learning.motion_kernels import POSE_DMP_OUT, pose_dmp_steps
from ktdsl.robot.learning.quaternion_dmp import QuaternionDMP

DECIMALS = 4
"""Places kept in a task file: 0.1 mm on positions and forcing weights, 1e-4 on quaternion parts."""


def rounded(values: ArrayLike) -> tuple[float, ...]:
    """``values`` (n,) rounded to :data:`DECIMALS`, with ``-0.0`` spelled ``0.0`` (one text per value)."""
    return tuple(float(x) + 0.0 for x in np.round(np.asarray(values, dtype=float), DECIMALS))


def canonical_quat(q: np.ndarray) -> np.ndarray:
    """The spelling of an orientation (4,) with ``w >= 0``, as stored."""
    return matrix_to_quat(quat_to_matrix(q))


class PoseDMPState(NamedTuple):
    """The state of a running pose DMP; rates are in real time (τ included), world frame."""

    p: np.ndarray
    """Position, shape (3,)."""
    q: np.ndarray
    """Orientation, shape (4,) ``(w, x, y, z)``."""
    twist: np.ndarray
    """[ṗ, ω], shape (6,)."""
    accel: np.ndarray
    """[p̈, ω̇], shape (6,): the controller's feed-forward."""
    s: float
    """Phase."""


class PoseTarget(NamedTuple):
    """What a pose DMP's step needs of one execution's start and goal: :meth:`PoseDMP.target`."""

    goal: np.ndarray
    """The goal pose (7,), world frame."""
    goal_rotation: np.ndarray
    """R(q_g), shape (3, 3)."""
    start_error: np.ndarray
    """K [g − p0, e(q0)], shape (6,): the stiffness times the start's offset from the goal."""


@dataclass(frozen=True, eq=False)
class PoseDMP:
    """Position and orientation DMPs learned together from one segment (same T, K, γ and basis)."""

    position: PositionDMP
    orientation: QuaternionDMP

    @classmethod
    def fit(cls, t: ArrayLike, poses: ArrayLike, settings: FitSettings | None = None) -> PoseDMP:
        """Learn from ``t`` shape (n,) and ``poses`` shape (n, 7) ``[x, y, z, qw, qx, qy, qz]``."""
        t = as_array("t", t, (None,))
        poses = as_array("poses", poses, (len(t), 7))
        return cls(
            PositionDMP.fit(t, poses[:, :3], settings),
            QuaternionDMP.fit(t, poses[:, 3:], settings),
        )

    @property
    def duration(self) -> float:
        return self.position.duration

    @cached_property
    def _weights(self) -> np.ndarray:
        """Both DMPs' weights, shape (6, N), position rows first, as the compiled step takes them."""
        return np.ascontiguousarray(np.vstack([self.position.weights, self.orientation.weights]))

    @property
    def start_pose(self) -> np.ndarray:
        """The demonstrated start (7,)."""
        return np.concatenate([self.position.p0, self.orientation.q0])

    @property
    def goal_pose(self) -> np.ndarray:
        """The goal (7,)."""
        return np.concatenate([self.position.g, self.orientation.qg])

    def target(self, start: np.ndarray, goal: np.ndarray) -> PoseTarget:
        """The goal terms of an execution from ``start`` (7,) to ``goal`` (7,), world frame.

        Made apart from :meth:`step` because a goal in an object's frame moves only when perception
        sees the object move, far less often than the DMP steps.
        """
        goal_rotation = quat_to_matrix(goal[3:])
        error = np.concatenate([goal[:3] - start[:3], pin.log3(goal_rotation @ quat_to_matrix(start[3:]).T)])
        return PoseTarget(goal, goal_rotation, self.position.stiffness * error)

    def step(
        self, state: PoseDMPState, dt: float, target: PoseTarget, tau: float, rotation: np.ndarray, steps: int = 1
    ) -> PoseDMPState:
        """Advance by ``steps`` steps of ``dt`` s toward ``target``; ``rotation`` (3, 3) turns the forcing terms into
        the world.

        This is :meth:`PositionDMP.step <ktdsl.robot.learning.dmp.PositionDMP.step>` and :meth:`QuaternionDMP.step
        <ktdsl.robot.learning.quaternion_dmp.QuaternionDMP.step>` at once, on 6-vectors [position, rotation vector],
        with the arithmetic compiled (motion_kernels.py), since it runs at every physics step: the tests hold it
        to the two to rounding error.
        """
        position = self.position
        out = np.empty(POSE_DMP_OUT)
        pose_dmp_steps(
            out,
            state.p,
            state.q,
            state.twist,
            state.s,
            position.basis.centers,
            position.basis.widths,
            self._weights,
            rotation,
            target.goal,
            target.goal_rotation,
            target.start_error,
            position.stiffness,
            position.damping,
            position.gamma,
            tau,
            dt,
            steps,
        )
        return PoseDMPState(out[:3], out[3:7], out[7:13], out[13:19], float(out[19]))

    def to_primitive(self, head: Term, frame: str = "world") -> Primitive:
        """A ``dmp`` primitive named ``head`` whose poses are in ``frame``, rounded to :data:`DECIMALS`."""
        start, goal = self.start_pose, self.goal_pose
        start[3:], goal[3:] = canonical_quat(start[3:]), canonical_quat(goal[3:])
        weights = np.vstack([self.position.weights, self.orientation.weights])
        return Primitive(
            head=head,
            motion="dmp",
            frame=frame,
            duration=rounded([self.duration])[0],
            start=rounded(start),
            goal=rounded(goal),
            weights=tuple(rounded(row) for row in weights),
        )

    @classmethod
    def from_primitive(cls, primitive: Primitive, stiffness: float = 70.0) -> PoseDMP:
        """The DMPs of a ``dmp`` primitive (poses stay in the primitive's frame)."""
        if primitive.motion != "dmp":
            raise RobotError(f"Expected a dmp primitive, got motion '{primitive.motion}'")
        if primitive.start is None or primitive.goal is None or primitive.weights is None:
            raise RobotError(f"The dmp primitive {_name(primitive.head)} needs start, goal and weights")
        start = as_array("start", primitive.start, (7,))
        goal = as_array("goal", primitive.goal, (7,))
        weights = np.array(primitive.weights, dtype=float) if _rectangular(primitive.weights) else None
        if weights is None or weights.shape[0] != 6:
            raise RobotError(
                f"Expected the weights of {_name(primitive.head)} as 6 rows of equal length (3 position, 3 orientation)"
            )
        return cls(
            PositionDMP(primitive.duration, start[:3], goal[:3], weights[:3], stiffness),
            QuaternionDMP(primitive.duration, start[3:], goal[3:], weights[3:], stiffness),
        )


def _rectangular(rows: tuple[tuple[float, ...], ...]) -> bool:
    return len({len(row) for row in rows}) == 1


def _name(head: Term) -> str:
    return head.name if isinstance(head, Atom) else getattr(head, "functor", "?")
