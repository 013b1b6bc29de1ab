import numpy as np
from dmp_demos import minimum_jerk

from ktdsl.grammar.model import Atom, Compound
from ktdsl.grammar.params import Params
from ktdsl.robot.learning.pose_dmp import PoseDMP
from ktdsl.robot.learning.primitive_player import PrimitivePlayer
from ktdsl.robot.learning.set_down import (
    BLEND_TIME,
    SEARCH_RADIUS,
    SEARCH_STEP,
    SET_DOWN_GAP,
    Obstacle,
    blend,
    clear_offset,
    leaving_fraction,
)

DT = 0.002
BOTTLE = 0.035
"""The held bottle's footprint radius, m."""
TEA_BOX = np.array([[0.0, 0.0, 0.025, 0.02, 0.0]])
"""A 5 x 4 cm box, as sim.placement.table_footprints gives it."""
HEAD = Compound(functor="noa5", args=(Atom(name="cup"),))
UPRIGHT = np.array([1.0, 0.0, 0.0, 0.0])


def gap_to_box(spot, box_xy, yaw=0.0):
    c, s = np.cos(yaw), np.sin(yaw)
    local = np.array([[c, s], [-s, c]]) @ (np.asarray(spot) - box_xy)
    return float(np.linalg.norm(np.maximum(np.abs(local) - TEA_BOX[0, 2:4], 0.0)))


def test_a_clear_place_is_kept():
    box = Obstacle(TEA_BOX, np.array([0.2, 0.0]), 0.0)
    assert not clear_offset(np.array([0.0, 0.0]), BOTTLE, [box]).any()
    assert not clear_offset(np.array([0.0, 0.0]), BOTTLE, []).any()


def test_a_place_against_a_box_moves_just_clear_of_it():
    for yaw in (0.0, 0.5):
        box = Obstacle(TEA_BOX, np.array([0.05, 0.01]), yaw)
        spot = np.array([0.0, 0.0])
        assert gap_to_box(spot, box.xy, yaw) < BOTTLE + SET_DOWN_GAP
        shift = clear_offset(spot, BOTTLE, [box])
        assert gap_to_box(spot + shift, box.xy, yaw) >= BOTTLE + SET_DOWN_GAP - 1e-9
        # The nearest clear ring: one step less would still touch, in any direction.
        needed = BOTTLE + SET_DOWN_GAP
        assert np.linalg.norm(shift) <= needed - gap_to_box(spot, box.xy, yaw) + 2 * SEARCH_STEP


def test_a_place_boxed_in_is_kept_as_taught():
    ring = [Obstacle(TEA_BOX, SEARCH_RADIUS * np.array([np.cos(a), np.sin(a)]), a) for a in np.linspace(0, 6, 24)]
    crowded = ring + [Obstacle(TEA_BOX, np.zeros(2), 0.0)]
    assert not clear_offset(np.zeros(2), BOTTLE, crowded).any()


def pour_and_set_down():
    """In the cup's frame: carry in beside the cup, stay there (the pour), then go back 30 cm and down."""
    t = np.linspace(0.0, 9.0, 451)
    beside, back = np.array([0.10, 0.0, 0.20]), np.array([0.10, 0.30, 0.08])
    start = np.array([0.10, 0.30, 0.20])
    p = np.empty((len(t), 3))
    for i, ti in enumerate(t):
        if ti < 3.0:
            p[i] = start + (beside - start) * minimum_jerk(np.array([ti / 3.0]))[0]
        elif ti < 6.0:
            p[i] = beside
        else:
            p[i] = beside + (back - beside) * minimum_jerk(np.array([(ti - 6.0) / 3.0]))[0]
    poses = np.hstack([p, np.tile(UPRIGHT, (len(t), 1))])
    return PoseDMP.fit(t, poses).to_primitive(HEAD, frame="cup")


def test_a_pour_leaves_its_cup_once_it_heads_back():
    dmp = PoseDMP.from_primitive(pour_and_set_down())
    # After the pour (6 s of 9), before it is halfway back (7.5 s): 2 cm off the pour, plus the DMP's lag.
    assert 6.0 / 9.0 < leaving_fraction(dmp) < 7.5 / 9.0


def test_the_blend_waits_for_the_path_to_leave_then_rises_smoothly():
    assert blend(1.0, leaves=2.0, finish=10.0) == 0.0
    assert 0.0 < blend(2.0 + BLEND_TIME / 2, leaves=2.0, finish=10.0) < 1.0
    assert blend(2.0 + BLEND_TIME, leaves=2.0, finish=10.0) == 1.0
    assert blend(0.5, leaves=0.0, finish=0.5) == 1.0


def play(player, seconds):
    return np.array([player.step(DT).pose[:3] for _ in range(int(round(seconds / DT)))])


def test_a_set_down_shift_moves_the_end_and_leaves_the_pour_where_it_was():
    primitive = pour_and_set_down()
    cup = np.array([0.6, 0.0, 0.75, 1.0, 0.0, 0.0, 0.0])
    start = cup[:3] + np.array(primitive.start[:3])
    start_pose = np.concatenate([start, UPRIGHT])
    shift = np.array([0.05, 0.0, 0.0])
    asked = []

    def set_down(goal):
        asked.append(goal.copy())
        return shift

    plain = play(PrimitivePlayer(primitive, lambda: cup, start_pose, Params()), 11.0)
    player = PrimitivePlayer(primitive, lambda: cup, start_pose, Params(), set_down=set_down)
    moved = play(player, 11.0)
    assert len(asked) == 1 and np.allclose(asked[0][:3], cup[:3] + np.array(primitive.goal[:3]))
    pour = int(round(6.0 / DT))
    assert np.abs(moved[:pour] - plain[:pour]).max() < 1e-9
    assert np.linalg.norm(moved[-1] - (plain[-1] + shift)) < 1e-3
    assert np.allclose(player.goal()[:3], cup[:3] + np.array(primitive.goal[:3]) + shift)
