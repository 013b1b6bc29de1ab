"""Far-object motions keep the LWR's wrist centre out of a ball round its shoulder: its elbow stays off its stop."""

import mujoco
import numpy as np
import pytest

from ktdsl.grammar.model import Atom, Compound, Primitive
from ktdsl.grammar.params import Params
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.cartesian_impedance import CartesianImpedance, CartesianReference
from ktdsl.robot.control.elbow_geometry import ELBOW_JOINT, elbow_geometry
from ktdsl.robot.geometry.frames import pose_to_se3, se3_to_pose
from ktdsl.robot.learning.primitive_player import PrimitivePlayer
from ktdsl.robot.learning.wrist_clearance import WristClearance
from tests.robot.arm_alone import arm_alone

HEAD = Compound(functor="foa1", args=(Atom(name="water"),))
DT = 0.002
# Coffee, run seed 9 taught at 1009, before the fix: after setting the jar down and backing away (Q0, base
# frame), foa1(water) runs to the bottle's approach on the far side. Its straight line passes in front of the
# base at shoulder height while the hand turns, and needed the elbow at up to 138° (the stop is at 120°).
Q0 = np.array([-0.85, 0.643, 0.072, 1.823, 1.075, 1.128, -1.08])
GOAL = (0.37, 0.3979, 0.1986, 0.3725, -0.378, 0.606, -0.5926)
FOA = Primitive(head=HEAD, motion="linear", frame="world", duration=3.0, goal=GOAL)


@pytest.fixture(scope="module")
def model():
    return ArmModel()


@pytest.fixture(scope="module")
def clearance(model):
    elbow = elbow_geometry(model)
    return WristClearance(elbow.shoulder, elbow.wrist_in_tcp, elbow.least_wrist_distance())


def test_the_lwrs_elbow_angle_follows_from_the_tcp_pose(model):
    elbow = elbow_geometry(model)
    assert elbow is not None
    assert elbow.elbow_limit == pytest.approx(np.deg2rad(120.0))
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(model.lower, model.upper)
        assert elbow.elbow_angle(model.fk(q)) == pytest.approx(abs(q[ELBOW_JOINT]), abs=1e-9)
    # At its stop the wrist centre is 0.395 m from the shoulder; the clearance keeps it 5° short of that.
    assert elbow.distance_at(elbow.elbow_limit) == pytest.approx(0.3951, abs=1e-4)
    assert elbow.least_wrist_distance() > elbow.distance_at(elbow.elbow_limit) + 0.02


def test_an_arm_whose_elbow_is_offset_has_no_such_geometry():
    from ktdsl.robot.arms.catalogue import robot_profile

    assert elbow_geometry(ArmModel(profile=robot_profile("panda"))) is None


def references(player, seconds):
    out = []
    for _ in range(round(seconds / DT)):
        out.append(player.step(DT))
    return out


def test_the_straight_line_would_fold_the_elbow_past_its_stop_and_the_kept_one_does_not(model, clearance):
    start = se3_to_pose(model.fk(Q0))
    elbow = elbow_geometry(model)
    plain = references(PrimitivePlayer(FOA, None, start, Params()), 4.0)
    kept_player = PrimitivePlayer(FOA, None, start, Params(), wrist_clearance=clearance)
    kept = references(kept_player, 4.0)
    fold = [elbow.elbow_angle(pose_to_se3(r.pose)) for r in plain]
    assert max(fold) > elbow.elbow_limit + np.deg2rad(10.0)
    distances = [clearance.distance(r.pose) for r in kept]
    assert min(distances) >= clearance.radius - 1e-9
    # Same orientations, the path only pushed out, continuous, and it arrives at the same goal.
    assert all(np.allclose(a.pose[3:], b.pose[3:]) for a, b in zip(plain[:10], kept[:10], strict=True))
    path = np.array([r.pose[:3] for r in kept])
    # No jump: 1 m/s at most, at the kink where the line enters the ball.
    assert np.linalg.norm(np.diff(path, axis=0), axis=1).max() < 1.0 * DT
    assert np.linalg.norm(path[-1] - np.array(GOAL[:3])) < 1e-3
    assert kept_player.done(kept[-1].pose, kept[-1].twist)


def test_a_motion_clear_of_the_ball_is_unchanged_and_a_folded_goal_is_still_reached(model, clearance):
    home = se3_to_pose(model.fk(LWR.home_q))
    aside = tuple(home + [0.1, 0.1, 0, 0, 0, 0, 0])
    away = Primitive(head=HEAD, motion="linear", frame="world", duration=1.0, goal=aside)
    plain = references(PrimitivePlayer(away, None, home, Params()), 1.0)
    kept = references(PrimitivePlayer(away, None, home, Params(), wrist_clearance=clearance), 1.0)
    assert all(np.array_equal(a.pose, b.pose) and np.array_equal(a.twist, b.twist)
               for a, b in zip(plain, kept, strict=True))
    folded_q = LWR.home_q.copy()
    folded_q[ELBOW_JOINT] = np.deg2rad(118.0)  # beyond the clearance's 115°, short of the stop
    folded = se3_to_pose(model.fk(folded_q))
    inward = Primitive(head=HEAD, motion="linear", frame="world", duration=1.0, goal=tuple(folded))
    player = PrimitivePlayer(inward, None, home, Params(), wrist_clearance=clearance)
    last = references(player, 3.0)[-1]
    assert np.linalg.norm(last.pose[:3] - folded[:3]) < 1e-3 and player.done(last.pose, last.twist)


def test_on_the_arm_the_elbow_stays_off_its_stop(model, clearance):
    """Tracking the plain FOA the arm rests on the elbow's stop; tracking the kept one (5° short), 2° or more off."""
    upper = model.upper[ELBOW_JOINT]

    def worst_margin(wrist_clearance):
        arm = arm_alone(Q0, opening=0.1)
        control = CartesianImpedance(ArmModel.for_arm(arm))
        player = PrimitivePlayer(FOA, None, se3_to_pose(arm.tcp_pose_base()), Params(), wrist_clearance=wrist_clearance)
        margin = np.inf
        for _ in range(round(3.5 / DT)):
            ref = player.step(DT)
            arm.apply(control.torque(arm.q, arm.dq, CartesianReference.at(pose_to_se3(ref.pose), ref.twist, ref.accel)))
            mujoco.mj_step(arm.model, arm.data)
            margin = min(margin, upper - arm.q[ELBOW_JOINT])
        return margin, np.linalg.norm(se3_to_pose(arm.tcp_pose_base())[:3] - np.array(GOAL[:3]))

    plain_margin, _ = worst_margin(None)
    assert plain_margin < np.deg2rad(0.5)
    margin, miss = worst_margin(clearance)
    assert margin > np.deg2rad(2.0)
    assert miss < 0.01
