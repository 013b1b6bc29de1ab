"""The hand spring on the real arm: it pulls the gravity-compensated TCP to a pose, no harder than a person."""

import mujoco
import numpy as np

from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.gravity_compensation import GravityCompensation
from ktdsl.robot.people.hand_spring import HandSpring, TeacherGains, site_pose
from ktdsl.robot.people.min_jerk import PoseSample, quat_conj, quat_log, quat_mul
from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.world import build_world

ZERO = np.zeros(3)


def arm_and_spring():
    world = build_world("scenes/kitchen.xml", seed=0, particles=False, settle_steps=0)
    m, d = world.model, world.data
    arm = Arm(m, d)
    arm.set_q(LWR.home_q)
    mujoco.mj_forward(m, d)
    spring = HandSpring(m, d, arm.tcp_site_id, int(m.site_bodyid[arm.tcp_site_id]))
    return m, d, arm, spring


def test_the_spring_pulls_the_gravity_compensated_tcp_to_the_wanted_pose():
    m, d, arm, spring = arm_and_spring()
    control = GravityCompensation(ArmModel.for_arm(arm))
    start, quat = site_pose(m, d, arm.tcp_site_id)
    want = PoseSample(start + np.array([0.05, -0.08, 0.04]), quat, ZERO, ZERO)
    for _ in range(int(2.0 / m.opt.timestep)):
        spring.push(want)
        arm.apply(control.torque(arm.q, arm.dq))
        mujoco.mj_step(m, d)
    p, q = site_pose(m, d, arm.tcp_site_id)
    assert np.linalg.norm(p - want.position) < 0.01
    assert np.degrees(np.linalg.norm(quat_log(quat_mul(want.quat, quat_conj(q))))) < 5.0
    spring.release()
    assert not d.xfrc_applied[spring.body_id].any()


def test_a_far_target_is_pulled_at_the_strength_of_a_persons_arm():
    m, d, arm, spring = arm_and_spring()
    start, quat = site_pose(m, d, arm.tcp_site_id)
    spring.push(PoseSample(start + np.array([0.0, 0.0, 1.0]), quat, ZERO, ZERO))
    force = d.xfrc_applied[spring.body_id, :3]
    assert np.isclose(np.linalg.norm(force), TeacherGains().max_force)
    assert force[2] > 0.99 * np.linalg.norm(force)
