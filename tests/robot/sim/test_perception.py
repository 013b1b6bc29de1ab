"""Perception: 30 Hz sampling, base-frame poses, seeded noise, occlusion dropouts, the held object."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from ktdsl.errors import RobotError
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.gripper import Gripper
from ktdsl.robot.sim.perception import Perception, grasped_object
from ktdsl.robot.sim.world import build_world

SCENE = Path(__file__).resolve().parents[3] / "scenes" / "kitchen.xml"


@pytest.fixture
def world():
    return build_world(SCENE, seed=1, particles=False)


def run(world, perception, seconds: float, held: str | None = None) -> int:
    samples = 0
    for _ in range(int(round(seconds / world.model.opt.timestep))):
        mujoco.mj_step(world.model, world.data)
        samples += perception.update(held)
    return samples


def test_samples_at_30_hz_of_simulation_time(world):
    perception = Perception(world)
    assert run(world, perception, 2.0) == 60


def test_noise_free_poses_match_the_simulator_in_both_frames(world):
    perception = Perception(world)
    mount = world.data.site_xpos[world.site_id("robot_mount")]
    for name in world.objects:
        pose = perception.pose(name)
        pos, quat = world.body_pose(name)
        assert pose.pos == pytest.approx(pos, abs=1e-12)
        assert pose.quat == pytest.approx(quat, abs=1e-12)
        # The mount is not rotated in the kitchen, so the base frame is the world shifted to it.
        assert pose.pos_base == pytest.approx(pos - mount, abs=1e-12)
        assert not pose.stale and not pose.held
    arm = Arm(world.model, world.data)
    base_pose = arm.base_pose()
    cup = perception.pose("cup")
    assert cup.pos_base == pytest.approx(base_pose.actInv(cup.pos), abs=1e-12)


def test_noise_has_the_asked_spread_and_repeats_under_a_seed(world):
    truth, _ = world.body_pose("cup")
    errors = []
    a, b = Perception(world, pos_noise=0.01, seed=3), Perception(world, pos_noise=0.01, seed=3)
    for _ in range(300):
        world.data.time += 1 / 30
        a.update()
        b.update()
        errors.append(a.pose("cup").pos - truth)
        assert a.pose("cup").pos.tobytes() == b.pose("cup").pos.tobytes()
    assert np.std(errors) == pytest.approx(0.01, rel=0.1)
    assert np.abs(np.mean(errors)) < 0.002


def test_rotation_noise_perturbs_orientation(world):
    perception = Perception(world, rot_noise=0.05, seed=1)
    world.data.time += 1 / 30
    perception.update()
    _, quat = world.body_pose("water")
    angle = 2 * np.arccos(min(1.0, abs(float(np.dot(perception.pose("water").quat, quat)))))
    assert 0.0 < angle < 0.5


def test_dropouts_keep_the_last_pose_and_flag_it_stale(world):
    perception = Perception(world, dropout=0.5, seed=2)
    first = {name: pose.pos.copy() for name, pose in perception.poses.items()}
    world.set_body_pose("tea", world.body_pose("tea")[0] + np.array([0.0, 0.0, 0.001]))
    stale_seen = fresh_seen = 0
    for _ in range(60):
        world.data.time += 1 / 30
        perception.update()
        tea = perception.pose("tea")
        if tea.stale:
            stale_seen += 1
            assert tea.stamp < world.data.time
        else:
            fresh_seen += 1
            assert tea.pos[2] == pytest.approx(first["tea"][2] + 0.001)
    assert 15 < stale_seen < 45 and fresh_seen > 15


def test_held_object_is_marked(world):
    perception = Perception(world)
    run(world, perception, 0.05, held="water")
    assert perception.held == "water"
    assert perception.pose("water").held and not perception.pose("cup").held
    with pytest.raises(RobotError, match="objects: cup, water"):
        perception.update(held="kettle")


def test_distances_from_the_tcp(world):
    perception = Perception(world)
    tcp = world.data.site_xpos[world.site_id("tcp")]
    distances = perception.distances(tcp)
    assert set(distances) == set(world.objects)
    assert distances["cup"] == pytest.approx(np.linalg.norm(world.body_pose("cup")[0] - tcp))


def test_bad_settings(world):
    for kwargs in ({"rate": 0}, {"pos_noise": -1}, {"dropout": 1.0}):
        with pytest.raises(RobotError):
            Perception(world, **kwargs)
    with pytest.raises(RobotError, match="no object 'kettle'"):
        Perception(world).pose("kettle")


def test_grasped_object_is_the_one_between_both_fingers():
    world = build_world(SCENE, seed=0, particles=False, settle_steps=0)
    assert grasped_object(world, *LWR.fingers) is None
    # Hang the bottle (weightless) between the open pads of the downward-pointing gripper, then close.
    arm = Arm(world.model, world.data)
    grasp = world.model.site_pos[world.site_id("water_grasp")]
    world.set_body_pose("water", arm.tcp_pose().translation - grasp, np.array([1.0, 0, 0, 0]))
    world.set_body_pose("cap", world.body_pose("water")[0] + np.array([0, 0, 0.216]))
    world.model.body_gravcomp[[world.body_id("water"), world.body_id("cap")]] = 1.0
    Gripper(arm).close()
    for _ in range(400):
        world.data.ctrl[arm.actuator_ids] = world.data.qfrc_bias[arm.dof_adr]
        mujoco.mj_step(world.model, world.data)
    assert arm.finger_q.sum() == pytest.approx(0.068, abs=0.003)
    assert grasped_object(world, *LWR.fingers) == "water"
