"""Every robot profile: its generated MJCF is cached, and MuJoCo and Pinocchio agree on it exactly."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ktdsl.robot.arms.catalogue import PROFILES, UnknownRobot, robot_profile
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.arms.panda import PANDA
from ktdsl.robot.control.arm_model import ArmModel, finger_lock
from ktdsl.robot.sim.arm import Arm


@pytest.mark.parametrize("name", sorted(PROFILES))
def test_mujoco_and_pinocchio_agree_on_fk_mass_and_gravity(name):
    profile = PROFILES[name]
    model = mujoco.MjModel.from_xml_path(str(profile.mjcf_path()))
    data = mujoco.MjData(model)
    arm = Arm(model, data, profile)
    pinocchio = ArmModel(profile=profile)
    data.qpos[arm.finger_qpos_adr] = finger_lock(profile)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = rng.uniform(pinocchio.lower, pinocchio.upper)
        arm.set_q(q)
        pose = pinocchio.fk(q)
        np.testing.assert_allclose(pose.translation, arm.tcp_pose_base().translation, atol=1e-12)
        np.testing.assert_allclose(pose.rotation, arm.tcp_pose_base().rotation, atol=1e-12)
        full = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, full)
        np.testing.assert_allclose(pinocchio.mass(q), full[np.ix_(arm.dof_adr, arm.dof_adr)], atol=1e-12)
        np.testing.assert_allclose(pinocchio.gravity(q), data.qfrc_bias[arm.dof_adr], atol=1e-10)
    np.testing.assert_allclose(model.actuator_ctrlrange[arm.actuator_ids, 1], profile.torque_limits)
    assert profile.dof == 7 and len(profile.home_q) == 7


@pytest.mark.parametrize("name", sorted(PROFILES))
def test_every_ready_pose_puts_the_tcp_where_the_lwr_puts_it(name):
    # The demonstrations are in object frames; an arm starting elsewhere would still teach, but the
    # same start keeps the first segment's approach the same for every arm.
    expected = ArmModel(profile=LWR).fk(LWR.home_q)
    profile = PROFILES[name]
    reached = ArmModel(profile=profile).fk(profile.home_q)
    np.testing.assert_allclose(reached.translation, expected.translation, atol=1e-3)
    np.testing.assert_allclose(reached.rotation, expected.rotation, atol=1e-3)


def test_the_panda_is_generated_once_into_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("KTDSL_CACHE", str(tmp_path))
    path = PANDA.mjcf_path()
    assert path.parent.parent == tmp_path / "robots" and path.parent.name.startswith("panda-")
    assert path.read_text().startswith('<mujoco model="panda">')
    stamp = path.stat().st_mtime_ns
    assert PANDA.mjcf_path() == path and path.stat().st_mtime_ns == stamp
    # Only the published folder is left: the build's temporary folder was renamed into place.
    assert [p.name for p in (tmp_path / "robots").iterdir()] == [path.parent.name]


def test_an_unknown_robot_lists_the_profiles():
    assert robot_profile() is LWR and robot_profile("panda") is PANDA
    with pytest.raises(UnknownRobot, match="unknown robot 'ur5'; the profiles are: lwr, panda, fr3"):
        robot_profile("ur5")


def test_an_arm_family_is_taught_from_its_own_variant_of_a_demonstration(tmp_path):
    from ktdsl.robot.manager.teaching import demo_for

    shared = tmp_path / "coffee.demo"
    shared.write_text("say done\n")
    assert demo_for(shared, PANDA) == shared
    (tmp_path / "coffee.franka.demo").write_text("say done\n")
    assert demo_for(shared, PANDA) == tmp_path / "coffee.franka.demo"
    assert demo_for(shared, LWR) == shared
