"""Pose DMP: exact round trip through the ``Primitive`` model at the task file's 4 decimals."""

import numpy as np
import pytest
from dmp_demos import angle_between, curve, orientations, rms

from ktdsl.errors import RobotError
from ktdsl.grammar.model import Atom, Compound, Primitive
from ktdsl.robot.geometry.frames import Frame
from ktdsl.robot.learning.dmp import DMPState
from ktdsl.robot.learning.pose_dmp import PoseDMP, PoseDMPState
from ktdsl.robot.learning.quaternion_dmp import QuaternionDMPState

HEAD = Compound(functor="noa2", args=(Atom(name="water"),))


def demo(seed):
    t, p = curve(seed)
    return t, np.hstack([p, orientations(seed, t)])


def four_decimals(primitive: Primitive) -> Primitive:
    """What a task file printed with 4 decimals reads back as."""
    text = primitive.model_dump_json()
    again = Primitive.model_validate_json(text)

    def r(xs):
        return tuple(float(f"{x:.4f}") for x in xs)

    return again.model_copy(
        update={
            "duration": float(f"{again.duration:.4f}"),
            "start": r(again.start),
            "goal": r(again.goal),
            "weights": tuple(r(row) for row in again.weights),
        }
    )


@pytest.mark.parametrize("seed", [0, 1])
def test_printed_primitive_reproduces_the_demonstration(seed):
    t, poses = demo(seed)
    learned = PoseDMP.fit(t, poses)
    primitive = learned.to_primitive(HEAD, frame="water")
    assert primitive.motion == "dmp" and primitive.frame == "water"
    assert len(primitive.weights) == 6 and primitive.duration == pytest.approx(2.0)
    printed = four_decimals(primitive)
    assert printed == primitive  # to_primitive already rounds: the model is what the file shows
    replayed = PoseDMP.from_primitive(printed)
    _, p_orig, _ = learned.position.rollout(dt=0.002)
    _, p_back, _ = replayed.position.rollout(dt=0.002)
    _, q_back, _ = replayed.orientation.rollout(dt=0.002)
    assert np.max(np.linalg.norm(p_back - p_orig, axis=1)) < 1e-3
    assert rms(p_back - poses[:, :3]) < 1e-3
    assert np.degrees(rms(angle_between(q_back, poses[:, 3:]))) < 0.2


def test_same_demonstration_gives_the_same_primitive():
    t, poses = demo(2)
    a = PoseDMP.fit(t, poses).to_primitive(HEAD)
    b = PoseDMP.fit(t, poses.copy()).to_primitive(HEAD)
    assert a.model_dump_json() == b.model_dump_json()
    assert "-0.0," not in a.model_dump_json()


def test_from_primitive_rejects_malformed_primitives():
    t, poses = demo(0)
    primitive = PoseDMP.fit(t, poses).to_primitive(HEAD)
    with pytest.raises(RobotError, match="6 rows"):
        PoseDMP.from_primitive(primitive.model_copy(update={"weights": primitive.weights[:3]}))
    with pytest.raises(RobotError, match="needs start, goal and weights"):
        PoseDMP.from_primitive(primitive.model_copy(update={"start": None}))
    with pytest.raises(RobotError, match="Expected goal with 7 elements, got 3"):
        PoseDMP.from_primitive(primitive.model_copy(update={"goal": (0.0, 0.0, 0.0)}))
    with pytest.raises(RobotError, match="Expected a dmp primitive"):
        PoseDMP.from_primitive(primitive.model_copy(update={"motion": "linear"}))


def test_the_compiled_pose_step_is_the_position_and_orientation_steps_to_rounding_error():
    t, poses = demo(1)
    dmp = PoseDMP.from_primitive(PoseDMP.fit(t, poses).to_primitive(HEAD))
    start = poses[0] + np.array([0.02, -0.01, 0.03, 0.0, 0.0, 0.0, 0.0])
    start[3:] /= np.linalg.norm(start[3:])
    twist = np.array([0.05, 0.0, -0.02, 0.1, -0.2, 0.05])
    state = PoseDMPState(start[:3], start[3:], twist, np.zeros(6), 1.0)
    p = DMPState(start[:3], twist[:3], np.zeros(3), 1.0)
    q = QuaternionDMPState(start[3:], twist[3:], np.zeros(3), 1.0)
    for k in range(1500):
        # The goal frame turns and moves now and then, as a perceived object does.
        frame = Frame(np.array([0.4, 0.1 + 0.01 * (k // 300), 0.05]), 0.3 + 0.1 * (k // 300))
        goal = frame.pose_to_world(dmp.goal_pose)
        state = dmp.step(state, 0.002, dmp.target(start, goal), 1.5, frame.rotation)
        p = dmp.position.step(p, 0.002, start[:3], goal[:3], 1.5, frame.rotation)
        q = dmp.orientation.step(q, 0.002, start[3:], goal[3:], 1.5, frame.rotation)
        # Over 3 s of steps the compiled sums (other order, other rounding) stay within 1e-12 of NumPy's.
        close = {"rtol": 0.0, "atol": 1e-12}
        np.testing.assert_allclose(state.p, p.p, **close)
        np.testing.assert_allclose(state.q, q.q, **close)
        np.testing.assert_allclose(state.twist, np.concatenate([p.pd, q.omega]), **close)
        np.testing.assert_allclose(state.accel, np.concatenate([p.pdd, q.omegad]), atol=1e-9, rtol=0.0)
        assert state.s == p.s == q.s
