"""The arm's MJCF, attaching it to a scene, and the MuJoCo-side handle."""

import mujoco
import numpy as np
import pytest

from ktdsl.errors import RobotError
from ktdsl.robot.arms.lwr import LWR, LWR_XML
from ktdsl.robot.sim.arm import Arm, attach_arm, load_arm_spec

SCENE = """
<mujoco model="inline_scene">
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="table" pos="0.7 0 0.35"><geom type="box" size="0.3 0.4 0.02"/></body>
    <body name="bottle" pos="0.7 0 0.47"><freejoint/><geom type="cylinder" size="0.03 0.1" mass="0.3"/></body>
    <site name="robot_mount" pos="0.1 -0.2 0.3" euler="0 0 90"/>
  </worldbody>
</mujoco>
"""


def scene_with_arm() -> tuple[mujoco.MjModel, mujoco.MjData]:
    spec = mujoco.MjSpec.from_string(SCENE)
    attach_arm(spec, "robot_mount")
    model = spec.compile()
    return model, mujoco.MjData(model)


def test_arm_file_has_the_lwr_figures():
    model = mujoco.MjModel.from_xml_path(str(LWR_XML))
    arm = Arm(model, mujoco.MjData(model))
    limits = np.rad2deg(model.jnt_range[arm.joint_ids, 1])
    np.testing.assert_allclose(limits, [170, 120, 170, 120, 170, 120, 170])
    np.testing.assert_allclose(model.actuator_ctrlrange[arm.actuator_ids, 1], LWR.torque_limits)
    assert model.actuator_gainprm[arm.actuator_ids, 0].tolist() == [1.0] * 7
    assert not model.actuator_biasprm[arm.actuator_ids].any()
    arm_bodies = [model.body(n).id for n in ("lwr_base", *(f"lwr_link{i}" for i in range(1, 8)))]
    assert model.body_mass[arm_bodies].sum() == pytest.approx(16.0)
    stroke = model.jnt_range[arm.finger_joint_ids, 1].sum()
    assert stroke == pytest.approx(0.110)


def test_straight_arm_has_lwr_link_lengths():
    model = mujoco.MjModel.from_xml_path(str(LWR_XML))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    z = {name: data.xpos[model.body(name).id][2] for name in ("lwr_link2", "lwr_link4", "lwr_link6")}
    flange = data.site_xpos[model.site("flange").id][2]
    assert z["lwr_link2"] == pytest.approx(0.31)
    assert z["lwr_link4"] - z["lwr_link2"] == pytest.approx(0.40)
    assert z["lwr_link6"] - z["lwr_link4"] == pytest.approx(0.39)
    assert flange - z["lwr_link6"] == pytest.approx(0.078)


def test_attach_to_a_scene_keeps_names_and_mount_pose():
    model, data = scene_with_arm()
    arm = Arm(model, data)
    assert [model.joint(int(i)).name for i in arm.joint_ids] == list(LWR.joints)
    assert [model.actuator(int(i)).name for i in arm.actuator_ids] == list(LWR.joints)
    assert [model.joint(int(i)).name for i in arm.finger_joint_ids] == list(LWR.fingers)
    mujoco.mj_forward(model, data)
    base = arm.base_pose()
    np.testing.assert_allclose(base.translation, [0.1, -0.2, 0.3], atol=1e-12)
    np.testing.assert_allclose(base.rotation, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-12)
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC


def test_attach_leaves_no_mujoco_log(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scene_with_arm()
    assert list(tmp_path.iterdir()) == []


def test_tcp_pose_base_is_world_pose_seen_from_the_base():
    model, data = scene_with_arm()
    arm = Arm(model, data)
    arm.set_q(LWR.home_q)
    world = arm.tcp_pose()
    np.testing.assert_allclose(arm.base_pose().act(arm.tcp_pose_base()).homogeneous, world.homogeneous, atol=1e-12)
    # At LWR.home_q the gripper points straight down: the approach axis z is -z of the world.
    np.testing.assert_allclose(world.rotation[:, 2], [0, 0, -1], atol=1e-9)


def test_apply_writes_the_motor_controls():
    model, data = scene_with_arm()
    arm = Arm(model, data)
    tau = np.arange(7.0)
    arm.apply(tau)
    np.testing.assert_array_equal(data.ctrl[arm.actuator_ids], tau)
    np.testing.assert_array_equal(arm.tau, tau)


def test_missing_mount_site_lists_valid_sites():
    spec = mujoco.MjSpec.from_string(SCENE)
    with pytest.raises(RobotError, match=r"Site 'nowhere'.*robot_mount"):
        attach_arm(spec, "nowhere")


def test_scene_without_elliptic_cone_is_refused():
    spec = mujoco.MjSpec.from_string(SCENE.replace('cone="elliptic" impratio="10"', ""))
    with pytest.raises(RobotError, match='cone="elliptic"'):
        attach_arm(spec)


def test_missing_names_are_listed():
    model, data = scene_with_arm()
    arm = Arm(model, data)
    with pytest.raises(RobotError, match=r"Joint 'a8'.*'a1'"):
        arm.joint_id("a8")
    with pytest.raises(RobotError, match=r"Site 'tool'.*'tcp'"):
        arm.site_id("tool")


def test_model_without_the_arm_is_refused():
    model = mujoco.MjModel.from_xml_string(SCENE)
    with pytest.raises(RobotError, match="Joint 'a1' does not exist"):
        Arm(model, mujoco.MjData(model))


def test_load_arm_spec_compiles_standalone():
    model = load_arm_spec().compile()
    assert model.nu == 8 and model.nq == 9
