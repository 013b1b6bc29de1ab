"""The co-worker's mocap hand on the real kitchen: take and put back, uncap, pour into the cup."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from ktdsl.errors import KtSemanticError, RobotError
from ktdsl.robot.judging.judges import fraction_inside, tilt
from ktdsl.robot.people.coworker import DEFAULT_DURATIONS, HAND_BODY, SimulatedCoworker, with_coworker_hand
from ktdsl.robot.people.demo_script import HAND_ACTIONS, load_script, parse_script
from ktdsl.robot.sim.world import build_world

ROOT = Path(__file__).resolve().parents[3]
SCENE = ROOT / "scenes" / "kitchen.xml"


def run(world, text, seed=0):
    script = parse_script(text, "test.scn")
    coworker = SimulatedCoworker(world.model, world.data, script, seed=seed)
    said = []
    while not coworker.done:
        said.extend(coworker.step())
        mujoco.mj_step(world.model, world.data)
    return coworker, said


def tilt_deg(quat):
    """Angle between the body's z axis and the world's, degrees."""
    mat = np.empty(9)
    mujoco.mju_quat2Mat(mat, quat)
    return float(np.degrees(np.arccos(np.clip(mat[8], -1.0, 1.0))))


def particles_in_cup(world, container):
    m, d = world.model, world.data
    site = world.site_id("cup_inside")
    rot, centre = d.site_xmat[site].reshape(3, 3), d.site_xpos[site]
    radius, half = m.site_size[site][:2]
    local = (d.xpos[world.particle_ids(container)] - centre) @ rot
    inside = (np.hypot(local[:, 0], local[:, 1]) < radius) & (np.abs(local[:, 2]) < half)
    return int(inside.sum()), len(local)


def test_takes_the_bottle_and_puts_it_back():
    world = build_world(SCENE, seed=3, particles=False, arm=False, edit=with_coworker_hand)
    start, _ = world.body_pose("water")
    script = parse_script("hand take water\npause 1.0\nhand place water\nsay i add water\n", "t.scn")
    coworker = SimulatedCoworker(world.model, world.data, script, seed=3)
    said, highest, worst_tilt, held = [], 0.0, 0.0, set()
    while not coworker.done:
        said.extend(coworker.step())
        mujoco.mj_step(world.model, world.data)
        position, quat = world.body_pose("water")
        highest = max(highest, position[2] - start[2])
        worst_tilt = max(worst_tilt, tilt_deg(quat))
        held.add(coworker.holding)
    mujoco.mj_step(world.model, world.data, 250)
    back, quat = world.body_pose("water")
    assert held == {None, "water"} and coworker.holding is None
    assert highest > 0.12 and worst_tilt < 3.0
    assert np.linalg.norm(back - start) < 0.003
    assert tilt_deg(quat) < 1.0
    assert [u.text for u in said] == ["i add water"]


def test_uncap_removes_the_cap_and_sets_it_down():
    world = build_world(SCENE, seed=1, particles=False, arm=False, welds={"cap_on": True}, edit=with_coworker_hand)
    weld = mujoco.mj_name2id(world.model, mujoco.mjtObj.mjOBJ_EQUALITY, "cap_on")
    assert world.data.eq_active[weld] == 1
    run(world, "hand uncap water\n")
    mujoco.mj_step(world.model, world.data, 250)
    cap, _ = world.body_pose("cap")
    bottle, _ = world.body_pose("water")
    assert world.data.eq_active[weld] == 0
    assert np.linalg.norm(cap[:2] - bottle[:2]) > 0.2
    assert abs(cap[2] - 0.756) < 0.005  # resting on the table top (z = 0.75) on its 6 mm half height


@pytest.mark.parametrize("seed", [0, 4])
def test_pours_the_water_into_the_cup(seed):
    world = build_world(SCENE, seed=seed, arm=False, welds={"cap_on": True}, edit=with_coworker_hand)
    run(world, "hand uncap water\nhand take water\nhand pour water over cup\nhand place water\n", seed=seed)
    mujoco.mj_step(world.model, world.data, 500)
    inside, total = particles_in_cup(world, "water")
    assert inside / total >= 0.9


def test_pour_with_the_cap_on_spills_nothing():
    world = build_world(SCENE, seed=2, arm=False, welds={"cap_on": True}, edit=with_coworker_hand)
    run(world, "hand take water\nhand pour water over cup\nhand place water\n")
    assert particles_in_cup(world, "water")[0] == 0


def test_every_hand_action_has_a_default_duration():
    assert sorted(DEFAULT_DURATIONS) == sorted(HAND_ACTIONS)


def test_bad_steps_are_rejected_with_names():
    world = build_world(SCENE, seed=0, particles=False, arm=False, edit=with_coworker_hand)
    with pytest.raises(KtSemanticError, match="unknown object 'bottle'; the scene has: cap, coffee, cup"):
        SimulatedCoworker(world.model, world.data, parse_script("hand take bottle\n"), seed=0)
    with pytest.raises(KtSemanticError, match="the co-worker cannot carry out 'move' steps"):
        SimulatedCoworker(world.model, world.data, parse_script("move 1 to cup\n"), seed=0)
    with pytest.raises(RobotError, match="it holds nothing"):
        run(world, "hand place water\n")


def test_the_hand_is_a_ghost_mocap_body():
    world = build_world(SCENE, seed=0, particles=False, arm=False, edit=with_coworker_hand)
    hand = world.body_id(HAND_BODY)
    assert world.model.body_mocapid[hand] >= 0
    geoms = [g for g in range(world.model.ngeom) if world.model.geom_bodyid[g] == hand]
    assert all(world.model.geom_contype[g] == 0 and world.model.geom_conaffinity[g] == 0 for g in geoms)


@pytest.mark.slow
def test_the_cooperative_scenario_pours_the_water_and_hands_it_over():
    world = build_world(SCENE, seed=6, arm=False, edit=with_coworker_hand)
    start, _ = world.body_pose("water")
    script = load_script(ROOT / "scenarios" / "coop_water.scn")
    coworker = SimulatedCoworker(world.model, world.data, script, seed=6)
    said = []
    while not coworker.done:
        said.extend(coworker.step())
        mujoco.mj_step(world.model, world.data)
    mujoco.mj_step(world.model, world.data, 500)
    assert [u.text for u in said] == ["i add water", "i added water"]
    assert fraction_inside(world, "water") >= 0.9
    back, _ = world.body_pose("water")
    assert np.linalg.norm(back - start) < 0.005 and tilt(world, "water") < np.radians(2)
