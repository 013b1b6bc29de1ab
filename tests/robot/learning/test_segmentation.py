"""Streaming segmentation of a synthetic pouring demonstration (paper Sect. 4.1: nine segments)."""

import numpy as np
import pytest
from dmp_demos import CUP, DOWN, HOME, RADIUS, RATE, pose, pouring_demo
from hypothesis import given, settings
from hypothesis import strategies as st

from ktdsl.errors import RobotError
from ktdsl.grammar.params import Params
from ktdsl.robot.geometry.frames import Frame
from ktdsl.robot.learning.pose_dmp import PoseDMP
from ktdsl.robot.learning.proximity import ProximitySpheres
from ktdsl.robot.learning.segmentation import Segmenter
from ktdsl.runtime.interface import SegmentKind

EXPECTED = [
    (SegmentKind.FOA, "water", "linear"),
    (SegmentKind.NOA, "water", "dmp"),
    (SegmentKind.GRIPPER, "water", "gripper"),
    (SegmentKind.FOA, "cup", "linear"),
    (SegmentKind.NOA, "cup", "dmp"),
    (SegmentKind.FOA, "world", "linear"),
    (SegmentKind.GRIPPER, "world", "gripper"),
    (SegmentKind.NOA, "water", "dmp"),
    (SegmentKind.FOA, "world", "linear"),
]


@pytest.fixture(scope="module")
def segments():
    return pouring_demo().feed(Segmenter())


def test_pouring_gives_the_nine_expected_segments(segments):
    assert [(s.kind, s.target, s.primitive.motion) for s in segments] == EXPECTED
    assert [s.primitive.command for s in segments if s.kind is SegmentKind.GRIPPER] == ["close", "open"]
    for s in segments:
        assert s.primitive.frame == (s.target if s.kind is not SegmentKind.GRIPPER else "world")
        assert s.primitive.duration == pytest.approx(s.end_time - s.start_time, abs=1e-4)


def test_segments_join_and_cut_at_the_sphere_surface(segments):
    motions = [s for s in segments if s.kind is not SegmentKind.GRIPPER]
    # Sphere crossings share their boundary sample.
    assert motions[0].end_time == motions[1].start_time
    assert motions[2].end_time == motions[3].start_time
    assert motions[3].end_time == motions[4].start_time
    assert motions[5].end_time == motions[6].start_time
    # The FOAs that end in a sphere end on its surface (within one sample's travel).
    for foa in (motions[0], motions[2]):
        assert RADIUS - 0.01 < np.linalg.norm(foa.primitive.goal[:3]) <= RADIUS
    # The grasp NOA ends at the bottle's origin; the gripper commands cut at their own time.
    assert np.allclose(segments[1].primitive.goal[:3], 0.0, atol=1e-4)
    close = segments[2]
    assert close.start_time == close.end_time == pytest.approx(4.01)


def test_pour_dmp_reproduces_the_demonstrated_pour(segments):
    pour = segments[4]
    demo = [(t, tcp) for t, tcp, _, _ in pouring_demo().samples if pour.start_time <= t <= pour.end_time]
    local = np.array([Frame.of_object(np.array([*CUP, 1, 0, 0, 0])).pose_to_frame(tcp) for _, tcp in demo])
    dmp = PoseDMP.from_primitive(pour.primitive)
    assert np.allclose(dmp.start_pose[:3], local[0, :3], atol=1e-4)
    pd0 = (local[1, :3] - local[0, :3]) * RATE
    _, rolled, _ = dmp.position.rollout(dt=1 / RATE, rate0=pd0)
    n = min(len(rolled), len(local))
    assert np.sqrt(np.mean(np.sum((rolled[:n] - local[:n, :3]) ** 2, axis=1))) < 2e-3
    _, settled, _ = dmp.position.rollout(dt=0.002, duration=4 * dmp.duration)
    assert np.linalg.norm(settled[-1] - local[-1, :3]) < 1e-4


def test_goals_are_the_same_when_the_whole_scene_moves(segments):
    moved = Frame(np.array([-0.1, 0.2, 0.0]), 0.6)
    again = pouring_demo(transform=moved).feed(Segmenter())
    assert [(s.kind, s.target) for s in again] == [(s.kind, s.target) for s in segments]
    for a, b in zip(segments, again, strict=True):
        if a.primitive.motion == "gripper" or a.target == "world":
            continue  # world goals move with the scene; object-frame goals must not
        assert np.allclose(a.primitive.goal, b.primitive.goal, atol=2e-4)
        if a.primitive.weights is not None:
            assert np.allclose(np.array(a.primitive.weights), np.array(b.primitive.weights), atol=2e-3)


def test_late_held_flag_and_grazing_do_not_make_extra_segments(segments):
    late = pouring_demo(held_delay=3).feed(Segmenter())
    assert [(s.kind, s.target) for s in late] == [(k, t) for k, t, _ in EXPECTED]
    grazing = pouring_demo(graze=True).feed(Segmenter())
    assert [(s.kind, s.target) for s in grazing] == [(k, t) for k, t, _ in EXPECTED]
    noisy = pouring_demo(noise=0.005).feed(Segmenter())  # 5 mm perception noise on object positions
    assert [(s.kind, s.target) for s in noisy] == [(k, t) for k, t, _ in EXPECTED]


@pytest.mark.parametrize("demo", [{"held_delay": 3}, {"noise": 0.005}])
def test_without_the_chatter_rule_there_would_be_slivers(demo):
    no_rule = Segmenter(Params(min_segment_duration=0.0), min_samples=3, min_duration=0.0)
    segments = pouring_demo(**demo).feed(no_rule)
    slivers = [s for s in segments if s.kind is not SegmentKind.GRIPPER and s.end_time - s.start_time < 0.1]
    assert slivers  # the rule is what removes them


def test_same_demonstration_same_segments():
    a = pouring_demo().feed(Segmenter())
    b = pouring_demo().feed(Segmenter())
    assert [s.primitive.model_dump_json() for s in a] == [s.primitive.model_dump_json() for s in b]


def test_bad_input_is_a_robot_error_listing_valid_names():
    segmenter = Segmenter()
    tcp = pose(HOME, DOWN)
    cup = np.array([*CUP, 1.0, 0.0, 0.0, 0.0])
    with pytest.raises(RobotError, match="Valid commands: open, close"):
        segmenter.gripper(0.0, "squeeze")
    with pytest.raises(RobotError, match="Available names: cup"):
        segmenter.observe(0.0, tcp, {"cup": cup}, held="water")
    segmenter.observe(0.1, tcp, {"cup": cup})
    with pytest.raises(RobotError, match="increasing"):
        segmenter.observe(0.05, tcp, {"cup": cup})
    with pytest.raises(RobotError, match="twice"):
        segmenter.observe(0.1, tcp, {"cup": cup})
    segmenter.gripper(0.12, "close")
    segmenter.observe(0.12, tcp, {"cup": cup})  # a command may share its time with a sample
    with pytest.raises(RobotError, match="increasing"):
        segmenter.gripper(0.11, "open")
    with pytest.raises(RobotError, match="Expected tcp_pose with 7 elements, got 3"):
        segmenter.observe(0.2, HOME, {"cup": cup})


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.integers(0, 10_000), st.integers(0, 3))
def test_segments_cover_a_random_demonstration(seed, n_commands):
    """Completeness (Sect. 4.1): the motion segments tile the demonstration; kinds match the spheres."""
    rng = np.random.default_rng(seed)
    objects = {f"obj{i}": np.array([*rng.uniform(-0.4, 0.4, 2), 0.1, 1.0, 0.0, 0.0, 0.0]) for i in range(3)}
    waypoints = rng.uniform([-0.5, -0.5, 0.05], [0.5, 0.5, 0.3], (6, 3))
    t = np.arange(0.0, 10.0, 1 / RATE)
    path = np.stack([np.interp(t, np.linspace(0, 10, 6), waypoints[:, j]) for j in range(3)], axis=1)
    commands = sorted(rng.choice(np.arange(20, len(t) - 20), n_commands, replace=False))
    segmenter, segments = Segmenter(), []
    for k, (tk, p) in enumerate(zip(t, path, strict=True)):
        if k in commands:
            segments += segmenter.gripper(tk - 0.5 / RATE, "close" if len(segments) % 2 else "open")
        segments += segmenter.observe(tk, pose(p, DOWN), objects)
    segments += segmenter.finish(t[-1])
    motions = [s for s in segments if s.kind is not SegmentKind.GRIPPER]
    covered = sum(s.end_time - s.start_time for s in motions)
    # Only the sample gaps at gripper commands and the slivers dropped there or at the end may be missing.
    assert covered >= t[-1] - (n_commands + 1) * (0.1 + 2 / RATE) - 1e-9
    for a, b in zip(motions, motions[1:], strict=False):
        assert b.start_time >= a.end_time
    for s in motions:
        end = next(p for tk, p in zip(t, path, strict=True) if tk == s.end_time)
        if s.kind is SegmentKind.NOA:
            assert s.target in objects
        elif s.target != "world":  # a FOA ends on the surface of the sphere it enters
            assert np.linalg.norm(end - objects[s.target][:3]) <= RADIUS


def _walk(segmenter, path, objects, commands=(), rate=RATE):
    """Feed a straight-line TCP path (waypoints at 1 s intervals) sampled at ``rate``; ``commands``: (t, word)."""
    t = np.arange(0.0, len(path) - 1 + 1e-9, 1 / rate)
    points = np.stack([np.interp(t, np.arange(len(path)), np.array(path)[:, j]) for j in range(3)], axis=1)
    segments, due = [], list(commands)
    for tk, p in zip(t, points, strict=True):
        while due and due[0][0] <= tk:
            segments += segmenter.gripper(due.pop(0)[0], "close")
        segments += segmenter.observe(tk, pose(p, DOWN), objects)
    return segments + segmenter.finish(t[-1])


OBJECTS = {"cup": np.array([0.0, 0.0, 0.1, 1.0, 0.0, 0.0, 0.0]), "water": np.array([0.6, 0.0, 0.1, 1, 0, 0, 0])}


def test_a_short_clip_of_a_sphere_is_merged_back_and_noted():
    # The hand clips the cup's sphere (radius 0.12 m) for about 0.2 s on its way to the water.
    path = [(-0.6, 0.11, 0.1), (0.0, 0.11, 0.1), (0.6, 0.11, 0.1), (0.6, 0.0, 0.1)]
    merged = Segmenter()
    segments = _walk(merged, path, OBJECTS)
    assert [(s.kind, s.target) for s in segments] == [(SegmentKind.FOA, "water"), (SegmentKind.NOA, "water")]
    assert any("merged into the segment before it" in note for note in merged.notes)
    sliced = _walk(Segmenter(Params(min_segment_duration=0.0)), path, OBJECTS)
    assert (SegmentKind.NOA, "cup") in [(s.kind, s.target) for s in sliced]


def test_a_short_segment_before_a_command_joins_the_segment_before_it():
    # Into the water's sphere, then 0.2 s before "close" the TCP crosses into the cup's (larger, nearer) sphere.
    spheres = ProximitySpheres(0.12, {"cup": 0.5})
    path = [(0.6, 0.3, 0.1), (0.6, 0.0, 0.1), (0.35, 0.0, 0.1)]
    segmenter = Segmenter(spheres=spheres)
    segments = _walk(segmenter, path, OBJECTS, commands=[(1.62, "close")])
    before = [s for s in segments if s.kind is not SegmentKind.GRIPPER and s.end_time <= 1.62]
    assert [(s.kind, s.target) for s in before] == [(SegmentKind.FOA, "water"), (SegmentKind.NOA, "water")]
    assert any("merged into the segment before it" in note for note in segmenter.notes)
    last = before[-1]
    assert last.end_time == pytest.approx(1.62, abs=1.5 / RATE)  # the tail's motion is kept, not dropped


def test_passing_through_a_sphere_without_stopping_is_noted():
    path = [(-0.6, 0.0, 0.1), (0.0, 0.0, 0.1), (0.6, 0.0, 0.1)]
    segmenter = Segmenter()
    _walk(segmenter, path, OBJECTS)
    assert any("passed through cup's proximity sphere" in note for note in segmenter.notes)
    stopping = Segmenter()
    _walk(stopping, [(-0.6, 0.0, 0.1), (0.0, 0.0, 0.1), (0.0, 0.0, 0.1), (0.6, 0.0, 0.1)], OBJECTS)
    assert not any("passed through" in note for note in stopping.notes)


def test_an_approach_through_one_sphere_into_another_is_noted():
    # Towards a spoon 0.2 m past the cup: the spoon's sphere is entered while the cup's is still nearer.
    objects = {**OBJECTS, "spoon": np.array([0.2, 0.0, 0.1, 1.0, 0.0, 0.0, 0.0])}
    segmenter = Segmenter()
    _walk(segmenter, [(-0.6, 0.0, 0.1), (0.0, 0.0, 0.1), (0.2, 0.0, 0.1), (0.2, 0.0, 0.1)], objects)
    assert any("passed through cup's proximity sphere on its way to spoon" in note for note in segmenter.notes)
    straight = Segmenter()
    _walk(straight, [(0.2, 0.6, 0.1), (0.2, 0.3, 0.1), (0.2, 0.0, 0.1), (0.2, 0.0, 0.1)], objects)
    assert not any("passed through" in note for note in straight.notes)


def _carry(path, release_at, rate=RATE):
    """Grasp the bottle at 0.5 s, carry it along ``path`` (waypoints at 1 s), open at ``release_at``."""
    spheres = ProximitySpheres(0.12, {"cup": 0.35, "water": 0.25})
    segmenter = Segmenter(Params(pickup_put_back=1.0), spheres=spheres)
    cup, bottle = np.array([0.0, 0.0, 0.1, 1, 0, 0, 0]), np.array([0.25, 0.0, 0.1, 1, 0, 0, 0])
    t = np.arange(0.0, release_at + 0.5, 1 / rate)
    points = np.stack([np.interp(t, np.arange(len(path)), np.array(path)[:, j]) for j in range(3)], axis=1)
    segments, closed, opened = [], False, False
    for tk, p in zip(t, points, strict=True):
        if not closed and tk >= 0.5:
            segments += segmenter.gripper(tk, "close")
            closed = True
        if not opened and tk >= release_at:
            segments += segmenter.gripper(tk, "open")
            opened = True
        held = "water" if closed and not opened else None
        if held is not None:
            bottle = np.concatenate([p - (0.0, 0.0, 0.08), bottle[3:]])
        segments += segmenter.observe(tk, pose(p, DOWN), {"cup": cup, "water": bottle}, held)
    return segments + segmenter.finish(t[-1])


def test_setting_the_bottle_back_down_is_learned_where_it_was_picked_up():
    # Grasp, carry over the cup, back to where it stood: all of it inside the cup's large sphere.
    at_bottle, over_cup = (0.25, 0.0, 0.18), (0.0, 0.0, 0.3)
    segments = _carry([at_bottle, at_bottle, over_cup, over_cup, at_bottle, at_bottle], release_at=5.2)
    carried = [s for s in segments if 0.5 <= s.start_time and s.end_time <= 5.2 and s.kind is not SegmentKind.GRIPPER]
    assert [(s.kind, s.target) for s in carried] == [(SegmentKind.NOA, "cup"), (SegmentKind.NOA, "water")]
    put_back = carried[-1]
    assert put_back.primitive.frame == "water"
    assert carried[0].end_time == put_back.start_time
    # The way back starts where the hand stopped over the cup (3 s), not where it enters the bottle's sphere.
    assert put_back.start_time == pytest.approx(3.0, abs=1.5 / RATE)
    # Its goal is the TCP where it let go, in the frame of the bottle's pickup pose: 8 cm over its origin.
    assert np.allclose(put_back.primitive.goal[:3], (0.0, 0.0, 0.08), atol=1e-3)


def test_a_release_away_from_the_pickup_place_is_not_cut():
    # Drop it over the cup (a tea bag into the cup): the whole carry stays in the cup's frame.
    at_bottle, over_cup = (0.25, 0.0, 0.18), (0.0, 0.0, 0.3)
    segments = _carry([at_bottle, at_bottle, over_cup, over_cup], release_at=3.2)
    carried = [s for s in segments if 0.5 <= s.start_time and s.end_time <= 3.2 and s.kind is not SegmentKind.GRIPPER]
    assert [(s.kind, s.target) for s in carried] == [(SegmentKind.NOA, "cup")]
