"""The simulated teacher on the real arm and kitchen: it pulls the TCP along its keyframes and speaks on time."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from ktdsl.errors import KtSemanticError, RobotError
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.gravity_compensation import GravityCompensation
from ktdsl.robot.judging.judges import fraction_inside, tilt
from ktdsl.robot.people.coworker import SimulatedCoworker, with_coworker_hand
from ktdsl.robot.people.demo_script import load_script, parse_script
from ktdsl.robot.people.min_jerk import quat_conj, quat_log, quat_mul
from ktdsl.robot.people.teacher import SimulatedTeacher, site_pose
from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.gripper import Gripper
from ktdsl.robot.sim.world import build_world

SCENE = "scenes/kitchen.xml"
SCRIPT = """\
say teach
move 3.0 to water offset -0.075 0.13 0.28 rpy -90 0 210
move 2.0 to water offset -0.075 0.13 0.12
pause 0.5
say close
move 1.5 by 0 0 0.08
tilt 2.5 60 axis tool
move 1.5 by 0 0 -0.05 in tool
at 14 say done
"""


def teach(script_text, seed, world=None, coworker=False):
    if world is None:
        world = build_world(SCENE, seed=seed, particles=False, settle_steps=0)
    m, d = world.model, world.data
    arm = Arm(m, d)
    arm.set_q(LWR.home_q)
    control = GravityCompensation(ArmModel.for_arm(arm))
    helper = SimulatedCoworker(m, d, parse_script(""), seed=seed) if coworker else None
    teacher = SimulatedTeacher(
        m, d, parse_script(script_text, "t.demo"), seed=seed, base=arm.base_pose().translation, coworker=helper
    )
    said, reached, path_error = [], [], 0.0
    while not teacher.done:
        said.extend(teacher.step())
        arm.apply(control.torque(arm.q, arm.dq))
        mujoco.mj_step(m, d)
        p, q = site_pose(m, d, arm.tcp_site_id)
        path_error = max(path_error, float(np.linalg.norm(p - teacher.desired.position)))
        for key in teacher.keyframes[len(reached) :]:
            if d.time >= key.time:
                angle = np.degrees(np.linalg.norm(quat_log(quat_mul(key.quat, quat_conj(q)))))
                reached.append((float(np.linalg.norm(p - key.position)), float(angle)))
    return teacher, said, reached, path_error, world


@pytest.fixture(scope="module")
def demo():
    return teach(SCRIPT, seed=5)


def test_tcp_follows_every_keyframe_within_1_cm(demo):
    teacher, _, reached, path_error, _ = demo
    assert len(reached) == len(teacher.keyframes) == 5
    assert max(e for e, _ in reached) < 0.01
    assert max(a for _, a in reached) < 5.0
    assert path_error < 0.01


def test_keyframes_are_relative_to_the_object_in_its_reach_frame(demo):
    teacher, _, _, _, world = demo
    water, _ = world.body_pose("water")
    bearing = np.arctan2(water[1], water[0])
    radial = np.array([np.cos(bearing), np.sin(bearing), 0.0])
    left = np.array([-np.sin(bearing), np.cos(bearing), 0.0])
    expected = water + (-0.075) * radial + 0.13 * left + np.array([0.0, 0.0, 0.28])
    # Seeded human variability nudges keyframes by at most 3 mm per axis.
    assert np.abs(teacher.keyframes[0].position - expected).max() <= 0.003 + 1e-9
    assert np.allclose(teacher.keyframes[2].position - teacher.keyframes[1].position, [0, 0, 0.08], atol=0.006)


def test_speech_comes_at_its_times(demo):
    teacher, said, _, _, _ = demo
    assert [u.text for u in said] == ["teach", "close", "done"]
    assert said[0].time == pytest.approx(0.0)
    # close follows two moves and a pause, each within ±10 % of its scripted length.
    assert 0.9 * 5.5 <= said[1].time <= 1.1 * 5.5
    assert said[2].time == pytest.approx(14.0)
    assert teacher.utterances == said


def test_same_seed_same_demonstration_other_seed_other_timing():
    short = "move 1.0 to water offset -0.1 0.1 0.3\npause 0.3\nsay done\n"
    a = teach(short, seed=1)
    b = teach(short, seed=1)
    c = teach(short, seed=2)
    assert [u.time for u in a[1]] == [u.time for u in b[1]]
    assert np.array_equal(a[4].data.qpos, b[4].data.qpos)
    assert a[1][0].time != c[1][0].time


def test_the_teacher_pushes_only_the_gripper_body(demo):
    teacher, _, _, _, world = demo
    teacher.step()
    pushed = np.flatnonzero(np.abs(world.data.xfrc_applied).sum(axis=1))
    assert set(pushed) <= {teacher.body_id}
    teacher.release()
    assert not world.data.xfrc_applied.any()


def test_hand_steps_wait_for_the_coworker():
    world = build_world(SCENE, seed=2, particles=False, settle_steps=0, welds={"cap_on": True}, edit=with_coworker_hand)
    teacher, said, reached, _, world = teach("hand uncap water\nsay teach\nmove 1.0 by 0 0 0.02\n", 2, world, True)
    weld = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_EQUALITY, "cap_on")
    assert world.data.eq_active[weld] == 0
    # The co-worker's 4.5 s (±10 %) uncap comes first; the teacher holds the arm meanwhile.
    assert 4.0 < said[0].time < 5.0
    assert reached[0][0] < 0.01


def test_bad_scripts_are_rejected():
    world = build_world(SCENE, seed=0, particles=False, settle_steps=0)
    m, d = world.model, world.data
    with pytest.raises(KtSemanticError, match="cannot carry out 'hand' steps"):
        SimulatedTeacher(m, d, parse_script("hand take water\n"), seed=0)
    with pytest.raises(KtSemanticError) as info:
        SimulatedTeacher(m, d, parse_script("move 1 to bottle\n"), seed=0)
    assert info.value.message == "unknown object 'bottle'; the scene has: cap, coffee, cup, spoon, tea, water"
    with pytest.raises(RobotError, match="no site named 'wrist' for the TCP; sites: .*tcp"):
        SimulatedTeacher(m, d, parse_script("pause 1\n"), seed=0, tcp_site="wrist")


@pytest.mark.slow
def test_the_bundled_pour_demo_pours_the_water_into_the_cup():
    seed = 7
    world = build_world(SCENE, seed=seed, settle_steps=0, edit=with_coworker_hand)
    m, d = world.model, world.data
    arm = Arm(m, d)
    arm.set_q(LWR.home_q)
    gripper = Gripper(arm)
    gripper.open()
    control = GravityCompensation(ArmModel.for_arm(arm))
    start, _ = world.body_pose("water")
    helper = SimulatedCoworker(m, d, parse_script(""), seed=seed)
    script = load_script(Path(__file__).resolve().parents[3] / "tasks" / "pour.demo")
    teacher = SimulatedTeacher(m, d, script, seed=seed, base=arm.base_pose().translation, coworker=helper)
    said = {}
    while not teacher.done:
        for utterance in teacher.step():
            said[utterance.text] = utterance.time
            # Standing in for the Robot Manager, which obeys the teacher's gripper commands.
            if utterance.text == "close":
                gripper.close()
            elif utterance.text == "open":
                gripper.open()
        arm.apply(control.torque(arm.q, arm.dq))
        mujoco.mj_step(m, d)
    mujoco.mj_step(m, d, 500)
    assert 45.0 < said["done"] - said["teach"] < 56.0
    assert fraction_inside(world, "water") >= 0.8
    back, _ = world.body_pose("water")
    assert np.linalg.norm(back[:2] - start[:2]) < 0.01
    assert tilt(world, "water") < np.radians(3) and tilt(world, "cup") < np.radians(3)


def test_the_hand_takes_the_arm_only_at_its_first_motion():
    world = build_world(SCENE, seed=0, particles=False, settle_steps=0)
    m, d = world.model, world.data
    arm = Arm(m, d)
    arm.set_q(LWR.home_q)
    control = GravityCompensation(ArmModel.for_arm(arm))
    teacher = SimulatedTeacher(m, d, parse_script("say teach\npause 0.5\nmove 1.0 by 0 0 0.05\n"), seed=0)
    pushed_while_waiting, moved = False, False
    while True:
        teacher.step()
        if teacher.hand_on:
            break
        pushed_while_waiting |= bool(d.xfrc_applied.any())
        if d.time >= 0.2 and not moved:
            # The robot moves the arm before the teacher takes it: the first keyframe starts from there.
            arm.set_q(LWR.home_q + np.array([0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0]))
            moved = True
        arm.apply(control.torque(arm.q, arm.dq))
        mujoco.mj_step(m, d)
    start, _ = site_pose(m, d, arm.tcp_site_id)
    assert not pushed_while_waiting
    assert np.linalg.norm(teacher.keyframes[0].position - (start + [0, 0, 0.05])) <= 0.003 * np.sqrt(3) + 1e-3
