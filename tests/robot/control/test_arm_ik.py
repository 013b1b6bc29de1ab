"""Inverse kinematics: reachable poses are found inside the limits, unreachable ones are reported as such."""

import numpy as np
import pinocchio as pin
import pytest

from ktdsl.errors import RobotError
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.inverse_kinematics import solve_ik


@pytest.fixture(scope="module")
def model() -> ArmModel:
    return ArmModel()


def test_finds_poses_of_random_configurations(model):
    rng = np.random.default_rng(3)
    for _ in range(10):
        q_true = np.clip(LWR.home_q + rng.normal(scale=0.4, size=7), model.lower + 0.1, model.upper - 0.1)
        target = model.fk(q_true)
        solution = solve_ik(model, target, LWR.home_q)
        assert solution.converged, solution
        assert np.abs(pin.log6(model.fk(solution.q).actInv(target)).vector).max() < 1e-3
        assert np.all(solution.q >= model.lower) and np.all(solution.q <= model.upper)


def test_out_of_reach_is_not_converged(model):
    target = pin.SE3(np.diag([1.0, -1.0, -1.0]), np.array([1.2, 0.0, 0.3]))
    solution = solve_ik(model, target, LWR.home_q)
    assert not solution.converged
    assert solution.position_error > 0.1


def test_side_grasp_close_to_the_base_hits_the_elbow_limit(model):
    """A4 stops at 120°, so a horizontal approach at table height needs the TCP ~0.57 m out or more."""

    def side_grasp(r: float) -> pin.SE3:
        approach, fingers = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
        return pin.SE3(np.column_stack([fingers, np.cross(approach, fingers), approach]), np.array([r, 0.0, 0.09]))

    assert solve_ik(model, side_grasp(0.65), LWR.home_q).converged
    assert not solve_ik(model, side_grasp(0.50), LWR.home_q).converged


def test_bad_start_shape_is_refused(model):
    with pytest.raises(RobotError, match=r"q0 with shape \(7,\)"):
        solve_ik(model, model.fk(LWR.home_q), np.zeros(6))
