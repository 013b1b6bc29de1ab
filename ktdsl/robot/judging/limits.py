"""The arm's limits during a run: the peak commanded torque over the joint torque limits, and the joint range margin."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.world import World


@dataclass(frozen=True)
class LimitReport:
    """The worst moments of a run, against the arm's limits (its profile's)."""

    peak_torque_ratio: float
    """max over steps and joints of |τ commanded| / τ_max (MuJoCo clamps at 1; above 1 the command saturated)."""
    peak_torque_joint: str
    peak_torque_time: float
    joint_margin_rad: float
    """The least distance, rad, any joint came to either end of its range (negative: a limit was passed)."""
    joint_margin_joint: str

    @property
    def exceeded(self) -> bool:
        return self.peak_torque_ratio > 1.0 or self.joint_margin_rad < 0.0

    def to_json(self) -> dict:
        return {"peak_torque_ratio": round(self.peak_torque_ratio, 4), "peak_torque_joint": self.peak_torque_joint,
                "peak_torque_time_s": round(self.peak_torque_time, 3),
                "joint_margin_rad": round(self.joint_margin_rad, 4), "joint_margin_joint": self.joint_margin_joint,
                "exceeded": self.exceeded}

    def render(self) -> str:
        return (f"peak torque {self.peak_torque_ratio:.2f} of the limit ({self.peak_torque_joint} at "
                f"{self.peak_torque_time:.2f} s), joint range margin {np.rad2deg(self.joint_margin_rad):.1f}° "
                f"({self.joint_margin_joint}){'  LIMIT EXCEEDED' if self.exceeded else ''}")


class LimitWatch:
    """Call :meth:`sample` after each control step; it reads the commanded torques and joint angles only."""

    def __init__(self, world: World) -> None:
        self._arm = Arm(world.model, world.data, world.robot)
        self._joints = world.robot.joints
        self._data = world.data
        ranges = world.model.jnt_range[self._arm.joint_ids]
        self._low, self._high = ranges[:, 0].copy(), ranges[:, 1].copy()
        self._inverse_limits = 1.0 / world.robot.torque_limits
        self._peak, self._peak_joint, self._peak_time = 0.0, 0, 0.0
        self._margin, self._margin_joint = np.inf, 0
        # It runs at every physics step: views into the simulator's state and scratch arrays, made once.
        self._tau, self._q = self._arm.tau, self._arm.q
        self._ratios, self._margins, self._to_high = np.empty(7), np.empty(7), np.empty(7)

    def sample(self) -> None:
        # argmax, a C method, not max: ndarray.max goes through Python-level wrappers.
        ratios = np.multiply(np.abs(self._tau, out=self._ratios), self._inverse_limits, out=self._ratios)
        k = ratios.argmax()
        if ratios[k] > self._peak:
            self._peak, self._peak_joint, self._peak_time = float(ratios[k]), int(k), float(self._data.time)
        q = self._q
        margins = np.minimum(np.subtract(q, self._low, out=self._margins),
                             np.subtract(self._high, q, out=self._to_high), out=self._margins)
        j = margins.argmin()
        if margins[j] < self._margin:
            self._margin, self._margin_joint = float(margins[j]), int(j)

    def report(self) -> LimitReport:
        return LimitReport(self._peak, self._joints[self._peak_joint], self._peak_time, self._margin,
                           self._joints[self._margin_joint])
