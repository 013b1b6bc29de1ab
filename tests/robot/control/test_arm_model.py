"""Pinocchio's model of the arm against MuJoCo's, on seeded random configurations."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from ktdsl.robot.arms.lwr import LWR_XML
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.sim.arm import Arm, attach_arm

TOL = 1e-9
SCENE = """
<mujoco>
  <option cone="elliptic" impratio="10"/>
  <worldbody><site name="robot_mount" pos="0.3 0.2 0.5" euler="20 -30 60"/></worldbody>
</mujoco>
"""


def configurations(model: ArmModel, n: int = 20, seed: int = 0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield rng.uniform(model.lower, model.upper), rng.normal(size=7), rng.uniform(0.0, 0.055)


@pytest.fixture(scope="module", params=["standalone", "tilted_mount"])
def sim(request):
    if request.param == "standalone":
        model = mujoco.MjModel.from_xml_path(str(LWR_XML))
    else:
        spec = mujoco.MjSpec.from_string(SCENE)
        attach_arm(spec)
        model = spec.compile()
    data = mujoco.MjData(model)
    arm = Arm(model, data)
    return arm, ArmModel.for_arm(arm)


def place(arm: Arm, q, dq, finger):
    arm.data.qpos[arm.finger_qpos_adr] = finger
    arm.set_q(q, dq)


def test_fk_matches_mujoco(sim):
    arm, model = sim
    for q, dq, finger in configurations(model):
        place(arm, q, dq, finger)
        diff = pin.log6(model.fk(q).actInv(arm.tcp_pose_base())).vector
        assert np.abs(diff).max() < TOL


def test_jacobian_matches_mujoco_and_finite_differences(sim):
    arm, model = sim
    jp, jr = np.zeros((3, arm.model.nv)), np.zeros((3, arm.model.nv))
    rot = model.base_pose.rotation
    for q, dq, finger in configurations(model):
        place(arm, q, dq, finger)
        mujoco.mj_jacSite(arm.model, arm.data, jp, jr, arm.tcp_site_id)
        jac_world = np.vstack([rot.T @ jp[:, arm.dof_adr], rot.T @ jr[:, arm.dof_adr]])
        jac = model.jacobian(q)
        assert np.abs(jac - jac_world).max() < TOL
        # Central differences of FK: position directly, orientation through log3 of the relative rotation.
        eps = 1e-6
        fd = np.zeros((6, 7))
        for i in range(7):
            step = np.zeros(7)
            step[i] = eps
            plus, minus = model.fk(q + step), model.fk(q - step)
            fd[:3, i] = (plus.translation - minus.translation) / (2 * eps)
            fd[3:, i] = pin.log3(plus.rotation @ minus.rotation.T) / (2 * eps)
        assert np.abs(jac - fd).max() < 1e-8


def test_gravity_matches_mujoco_for_any_finger_opening(sim):
    arm, model = sim
    for q, _, finger in configurations(model):
        place(arm, q, np.zeros(7), finger)
        assert np.abs(model.gravity(q) - arm.data.qfrc_bias[arm.dof_adr]).max() < TOL


def test_mass_and_nle_match_mujoco_up_to_the_finger_term(sim):
    arm, model = sim
    full = np.zeros((arm.model.nv, arm.model.nv))
    for q, dq, finger in configurations(model, n=5):
        place(arm, q, dq, finger)
        mujoco.mj_fullM(arm.model, arm.data, full)
        mass = model.mass(q)
        np.testing.assert_allclose(mass, mass.T)
        assert np.abs(mass - full[np.ix_(arm.dof_adr, arm.dof_adr)]).max() < 1e-3
    # With the fingers where the model locks them, and still, everything agrees to round-off.
    q, dq, _ = next(configurations(model, seed=1))
    arm.data.qvel[:] = 0.0
    place(arm, q, dq, 0.055 / np.sqrt(2.0))
    mujoco.mj_fullM(arm.model, arm.data, full)
    assert np.abs(model.mass(q) - full[np.ix_(arm.dof_adr, arm.dof_adr)]).max() < TOL
    assert np.abs(model.nle(q, dq) - arm.data.qfrc_bias[arm.dof_adr]).max() < TOL


def test_state_agrees_with_single_queries_and_bias_acceleration(sim):
    _, model = sim
    q, dq, _ = next(configurations(model, seed=2))
    state = model.state(q, dq)
    assert np.abs(pin.log6(state.pose.actInv(model.fk(q))).vector).max() < 1e-12
    np.testing.assert_allclose(state.jacobian, model.jacobian(q), atol=1e-12)
    np.testing.assert_allclose(state.mass, model.mass(q), atol=1e-12)
    np.testing.assert_allclose(state.nle, model.nle(q, dq), atol=1e-12)
    # Without the masses (most steps) the lean pass gives the same kinematics and bias torques.
    lean = model.state(q, dq, masses=False)
    assert lean.mass is None and lean.mass_inv is None
    np.testing.assert_array_equal(lean.pose.homogeneous, state.pose.homogeneous)
    np.testing.assert_array_equal(lean.jacobian, state.jacobian)
    np.testing.assert_array_equal(lean.dj_dq, state.dj_dq)
    np.testing.assert_allclose(lean.nle, state.nle, rtol=0.0, atol=1e-12)
    # J̇·dq against the time derivative of J along dq, by central differences.
    eps = 1e-6
    jdot = (model.jacobian(q + eps * dq) - model.jacobian(q - eps * dq)) / (2 * eps)
    np.testing.assert_allclose(state.dj_dq, jdot @ dq, atol=1e-7)
