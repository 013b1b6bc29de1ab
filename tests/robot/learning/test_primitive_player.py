"""Primitive player: references re-referred from the object frame every step; moved goals are reached."""

import numpy as np
import pinocchio as pin
import pytest
from dmp_demos import CUP, DOWN, HOME, RATE, curve, minimum_jerk, orientations, pose, pouring_demo, rms

from ktdsl.errors import RobotError
from ktdsl.grammar.model import Atom, Compound, Primitive
from ktdsl.grammar.params import Params
from ktdsl.robot.geometry.frames import Frame
from ktdsl.robot.geometry.rotations import matrix_to_quat
from ktdsl.robot.learning.pose_dmp import PoseDMP
from ktdsl.robot.learning.primitive_player import PrimitivePlayer, motion_done
from ktdsl.robot.learning.segmentation import Segmenter

DT = 0.002
IDENTITY = np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])


def at_origin():
    """An object frame that coincides with the world."""
    return IDENTITY


HEAD = Compound(functor="noa2", args=(Atom(name="water"),))


def object_pose(p, yaw, tilt=0.0):
    return np.concatenate([p, matrix_to_quat(pin.exp3(np.array([0.0, 0.0, yaw])) @ pin.exp3(np.array([tilt, 0, 0])))])


def noa_primitive(seed=0):
    t, p = curve(seed)
    local = np.hstack([p * 0.5, orientations(seed, t)])  # a 10-20 cm near-object motion
    return t, local, PoseDMP.fit(t, local).to_primitive(HEAD, frame="water")


def play(player, seconds, on_step=None):
    """Perfect tracking: the TCP is where the reference is. Returns the references and the done time."""
    refs, done_at = [], None
    for k in range(int(round(seconds / DT))):
        if on_step is not None:
            on_step(k)
        ref = player.step(DT)
        refs.append(ref)
        if done_at is None and player.done(ref.pose, ref.twist):
            done_at = (k + 1) * DT
    return refs, done_at


def test_noa_reaches_and_reproduces_in_a_moved_object_frame():
    t, local, primitive = noa_primitive()
    where = object_pose([0.6, -0.1, 0.05], yaw=0.8, tilt=0.3)  # the tilt must not matter
    frame = Frame.of_object(where)
    start = frame.pose_to_world(np.array(primitive.start))
    player = PrimitivePlayer(primitive, lambda: where, start, Params())
    refs, done_at = play(player, 4.0)
    assert done_at is not None and primitive.duration <= done_at < primitive.duration + 1.0
    path = np.array([r.pose[:3] for r in refs[: len(t) - 1]])
    assert rms(path - frame.point_to_world(local[1 : len(t), :3])) < 1e-3
    goal = frame.pose_to_world(np.array(primitive.goal))
    assert np.linalg.norm(refs[-1].pose[:3] - goal[:3]) < 1e-4


def test_noa_still_reaches_an_object_moved_during_execution():
    _, _, primitive = noa_primitive(1)
    where = {"pose": object_pose([0.5, 0.2, 0.1], yaw=0.0)}
    start = Frame.of_object(where["pose"]).pose_to_world(np.array(primitive.start))
    player = PrimitivePlayer(primitive, lambda: where["pose"], start, Params())

    def nudge(k):
        if k == 400:
            where["pose"] = object_pose([0.55, 0.25, 0.1], yaw=0.3)

    refs, done_at = play(player, 5.0, nudge)
    goal = Frame.of_object(where["pose"]).pose_to_world(np.array(primitive.goal))
    assert done_at is not None
    assert np.linalg.norm(refs[-1].pose[:3] - goal[:3]) < 1e-4


def test_speed_factor_runs_the_dmp_faster():
    _, _, primitive = noa_primitive(2)
    start = np.array(primitive.start)
    slow, slow_done = play(PrimitivePlayer(primitive, at_origin, start, Params(), speed=1.0), 5.0)
    fast, fast_done = play(PrimitivePlayer(primitive, at_origin, start, Params(), speed=2.0), 5.0)
    assert fast_done < 0.6 * slow_done
    assert np.linalg.norm(fast[-1].pose[:3] - slow[-1].pose[:3]) < 1e-4
    # Feed-forward acceleration is consistent with the twist.
    twist = np.array([r.twist[:3] for r in fast])
    accel = np.array([r.accel[:3] for r in fast])
    assert np.allclose(np.diff(twist, axis=0) / DT, accel[1:], atol=1e-6)


def test_a_motion_that_ends_where_it_starts_is_not_done_at_once():
    t = np.linspace(0.0, 2.0, 201)
    m = minimum_jerk(t / 2.0)
    bump = np.stack([np.zeros_like(t), 0.05 * np.sin(np.pi * m), 0.05 * np.sin(np.pi * m)], axis=1)
    poses = np.hstack([bump, np.tile([1.0, 0.0, 0.0, 0.0], (len(t), 1))])
    primitive = PoseDMP.fit(t, poses).to_primitive(HEAD)
    player = PrimitivePlayer(primitive, None, poses[0], Params())
    refs, done_at = play(player, 3.0)
    assert done_at >= 2.0
    assert max(np.linalg.norm(r.pose[:3]) for r in refs) > 0.04


def test_foa_reaches_a_moved_goal_at_the_commanded_speed():
    goal_local = (-0.1, 0.0, 0.05, 0.0, 1.0, 0.0, 0.0)
    primitive = Primitive(head=HEAD, motion="linear", frame="cup", duration=3.0, goal=goal_local)
    cup = object_pose([0.4, -0.3, 0.05], yaw=-1.2)
    start = np.array([0.3, 0.3, 0.5, 0.0, 1.0, 0.0, 0.0])
    params = Params(exec_speed=0.3)
    player = PrimitivePlayer(primitive, lambda: cup, start, params)
    refs, done_at = play(player, 5.0)
    goal = Frame.of_object(cup).pose_to_world(np.array(goal_local))
    distance = np.linalg.norm(goal[:3] - start[:3])
    assert max(np.linalg.norm(r.twist[:3]) for r in refs) == pytest.approx(0.3)
    assert distance / 0.3 < done_at < distance / 0.3 + 0.6
    assert np.linalg.norm(refs[-1].pose[:3] - goal[:3]) < 1e-4


def test_done_needs_the_goal_and_stillness():
    primitive = Primitive(head=HEAD, motion="linear", duration=1.0, goal=(0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0))
    player = PrimitivePlayer(primitive, None, np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]), Params())
    at_goal = np.array([0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    assert player.done(at_goal, np.zeros(6))
    assert not player.done(at_goal, np.array([0.1, 0, 0, 0, 0, 0]))
    assert not player.done(at_goal + [0.02, 0, 0, 0, 0, 0, 0], np.zeros(6))
    turned = np.concatenate([at_goal[:3], matrix_to_quat(pin.exp3(np.array([0.0, 0.0, 0.2])))])
    assert not player.done(turned, np.zeros(6))


def test_motion_done_answers_for_the_playing_motion_and_reads_the_tcp_only_once_it_may_be_done():
    t = np.linspace(0.0, 1.0, 101)
    poses = np.hstack([np.stack([0.1 * minimum_jerk(t), 0 * t, 0 * t], axis=1), np.tile([1.0, 0, 0, 0], (len(t), 1))])
    player = PrimitivePlayer(PoseDMP.fit(t, poses).to_primitive(HEAD), None, poses[0], Params())
    reads = []

    def tcp_pose():
        reads.append("pose")
        return poses[-1]

    def still():
        return np.zeros(6)

    assert not motion_done("noa2", "noa2", player, tcp_pose, still)  # before its duration: not even asked
    assert not motion_done("noa2", "noa2", None, tcp_pose, still)
    assert reads == []
    play(player, 1.5)
    assert motion_done("noa2", "noa2", player, tcp_pose, still)
    assert not motion_done("foa1", "noa2", player, tcp_pose, still)  # another segment than the one playing
    assert reads == ["pose"]


def test_a_motion_held_back_by_contact_is_done_once_its_set_point_arrived_and_the_arm_settled():
    goal = (0.1, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
    primitive = Primitive(head=HEAD, motion="linear", duration=1.0, goal=goal)
    player = PrimitivePlayer(primitive, None, np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]), Params(exec_speed=0.5))
    pressed = np.array([0.07, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])  # 3 cm short: the held spoon touches the cup floor
    while np.linalg.norm(player.reference.pose[:3] - goal[:3]) > 1e-3:
        player.step(0.002)
    assert not player.done(pressed, np.zeros(6))
    while player.elapsed < 2.0:
        player.step(0.002)
    assert player.done(pressed, np.zeros(6))
    assert not player.done(pressed, np.array([0.05, 0, 0, 0, 0, 0]))
    assert not player.done(pressed - [0.09, 0, 0, 0, 0, 0, 0], np.zeros(6))  # 12 cm short: not contact


def test_an_object_frame_needs_the_objects_pose():
    _, _, primitive = noa_primitive(0)
    with pytest.raises(RobotError, match="frame of 'water'"):
        PrimitivePlayer(primitive, None, np.array(primitive.start))


def test_gripper_primitives_are_not_played():
    primitive = Primitive(head=HEAD, motion="gripper", command="close")
    with pytest.raises(RobotError, match="gripper primitives are not motions"):
        PrimitivePlayer(primitive, None, np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]))


def test_starting_from_the_arms_velocity_keeps_the_reference_continuous():
    _, _, primitive = noa_primitive(3)
    start = np.array(primitive.start)
    moving = np.array([0.1, -0.05, 0.0, 0.0, 0.0, 0.2])
    player = PrimitivePlayer(primitive, at_origin, start, Params(), tcp_twist_now=moving)
    first = player.step(DT)
    assert np.linalg.norm(first.twist - moving) < 0.05
    assert np.linalg.norm(first.pose[:3] - start[:3] - moving[:3] * DT) < 1e-4
    refs, done_at = play(player, 4.0)
    assert done_at is not None
    assert np.linalg.norm(refs[-1].pose[:3] - np.array(primitive.goal[:3])) < 1e-4


def replay(segments, objects, tcp, speed=1.0):
    """Play learned segments in order with perfect tracking; the held bottle rides with the TCP.

    Returns the execution time and, per segment, the TCP poses (n, 7) it went through.
    """
    held, elapsed, paths = None, 0.0, []
    for segment in segments:
        primitive = segment.primitive
        if primitive.motion == "gripper":
            held = "water" if primitive.command == "close" else None
            paths.append(tcp[None, :])
            continue
        frame_pose = None if segment.target == "world" else (lambda name=segment.target: objects[name])
        player = PrimitivePlayer(primitive, frame_pose, tcp, Params(), speed=speed)
        path = []
        for _ in range(int(10.0 / DT)):
            ref = player.step(DT)
            tcp = ref.pose
            path.append(tcp)
            if held == "water":
                objects["water"] = np.concatenate([tcp[:3], objects["water"][3:]])
            if player.done(ref.pose, ref.twist):
                break
        else:
            raise AssertionError(f"{segment.kind.value}({segment.target}) never finished")
        elapsed += player.elapsed
        paths.append(np.array(path))
    return elapsed, paths


def test_learned_pouring_replays_with_moved_objects():

    demo = pouring_demo()
    segments = demo.feed(Segmenter())
    taught = demo.samples[-1][0] - demo.samples[0][0]
    bottle = object_pose([0.45, 0.35, 0.10], yaw=0.5)
    cup = object_pose([0.65, -0.05, 0.05], yaw=-0.7)
    objects = {"water": bottle.copy(), "cup": cup.copy()}
    elapsed, paths = replay(segments, objects, pose(HOME, DOWN))
    # The grasp NOA ends at the moved bottle.
    assert np.linalg.norm(paths[1][-1, :3] - bottle[:3]) < Params().goal_tolerance
    # The pour, seen from the moved and turned cup, is the demonstrated pour.
    pour = segments[4]
    taught_pour = np.array(
        [
            Frame.of_object(np.array([*CUP, 1, 0, 0, 0])).pose_to_frame(tcp)[:3]
            for t, tcp, _, _ in demo.samples
            if pour.start_time <= t <= pour.end_time
        ]
    )
    stride = int(round(1 / (DT * RATE)))  # player steps per demonstration sample
    played = Frame.of_object(cup).point_to_frame(paths[4][stride - 1 :: stride, :3])
    n = min(len(taught_pour) - 1, len(played))
    assert rms(played[:n] - taught_pour[1 : n + 1]) < 5e-3
    # Fixed-speed FOAs make the whole task faster than it was taught, at the taught NOA speed.
    assert elapsed < taught


def test_progress_is_the_share_of_a_dmps_duration_and_of_a_linear_motions_way():
    _, _, noa = noa_primitive(2)
    player = PrimitivePlayer(noa, at_origin, np.array(noa.start), Params(), speed=2.0)
    half = noa.duration / 2.0 / 2.0
    for _ in range(round(half / DT)):
        player.step(DT)
    assert player.progress == pytest.approx(0.5, abs=DT)
    foa = Primitive(head=HEAD, motion="linear", duration=1.0, goal=(0.2, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0))
    player = PrimitivePlayer(foa, None, np.array([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]), Params())
    assert player.progress == 0.0
    shares = []
    for _ in range(round(5.0 / DT)):
        player.step(DT)
        shares.append(player.progress)
    assert shares[-1] == pytest.approx(1.0, abs=1e-3) and np.all(np.diff(shares) >= -1e-9)
