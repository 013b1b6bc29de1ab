"""Seeded placements: every layout for seeds 0-99 is collision-free after settling and reachable by the arm."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from ktdsl.errors import RobotError
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.reach import reach
from ktdsl.robot.judging import judges
from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.contacts import penetrations
from ktdsl.robot.sim.placement import (
    MIN_GAP,
    REACH,
    PlacementRange,
    footprint_radii,
    read_ranges,
    sample_placement,
    table_footprints,
)
from ktdsl.robot.sim.scene import load_scene_spec
from ktdsl.robot.sim.world import build_world

SCENE = Path(__file__).resolve().parents[3] / "scenes" / "kitchen.xml"


def test_seeds_0_to_99_are_collision_free_spaced_and_reachable():
    model: ArmModel | None = None
    for seed in range(100):
        world = build_world(SCENE, seed=seed, particles=False, settle_steps=200)
        assert penetrations(world) == (), seed
        assert judges.knocked_over(world) == () and judges.dropped(world) == (), seed
        radii = footprint_radii(world.model, tuple(world.placement))
        names = sorted(world.placement)
        for i, a in enumerate(names):
            pa = world.placement[a]
            # The loose cap is the person's to handle, so it lies in their corner, out of the arm's reach.
            assert a == "cap" or REACH[0] <= np.hypot(pa.x, pa.y) <= REACH[1], (seed, a)
            for b in names[i + 1 :]:
                pb = world.placement[b]
                assert np.hypot(pa.x - pb.x, pa.y - pb.y) >= radii[a] + radii[b] + MIN_GAP - 1e-12, (seed, a, b)
        if model is None:
            model = ArmModel.for_arm(Arm(world.model, world.data))
        # Objects the robot grasps declare a NAME_grasp site (the cap is the person's to handle).
        site = mujoco.mjtObj.mjOBJ_SITE
        graspable = [n for n in world.objects if mujoco.mj_name2id(world.model, site, f"{n}_grasp") >= 0]
        assert len(graspable) >= 5
        for name in graspable:
            result = reach(world, name, model)
            assert result.reachable, (seed, name, result.position_error, result.rotation_error, result.collisions)


@pytest.mark.parametrize("seed", [0, 17, 58])
def test_with_particles_nothing_intersects(seed):
    world = build_world(SCENE, seed=seed)
    assert penetrations(world) == ()
    assert judges.knocked_over(world) == () and judges.dropped(world) == ()


def test_sampler_is_deterministic_and_respects_ranges():
    ranges = read_ranges(load_scene_spec(SCENE))
    radii = {name: 0.05 for name in ranges}
    loose = frozenset({"cap"})
    a = sample_placement(ranges, radii, seed=11, mount_xy=np.zeros(2), unreached=loose)
    assert a == sample_placement(ranges, radii, seed=11, mount_xy=np.zeros(2), unreached=loose)
    assert a != sample_placement(ranges, radii, seed=12, mount_xy=np.zeros(2), unreached=loose)
    for name, pose in a.items():
        box = ranges[name]
        assert box.x[0] <= pose.x <= box.x[1] and box.y[0] <= pose.y <= box.y[1]
        assert box.yaw[0] <= pose.yaw <= box.yaw[1]


def test_objects_the_robot_never_handles_may_lie_out_of_its_reach():
    far = {"cap": PlacementRange((0.95, 0.95), (0.5, 0.5), (0.0, 0.0))}
    with pytest.raises(RobotError, match="no collision-free placement"):
        sample_placement(far, {"cap": 0.02}, seed=0, mount_xy=np.zeros(2))
    placed = sample_placement(far, {"cap": 0.02}, seed=0, mount_xy=np.zeros(2), unreached=frozenset({"cap"}))
    assert placed["cap"].x == 0.95


def test_impossible_ranges_are_an_error():
    same_spot = PlacementRange((0.6, 0.6), (0.0, 0.0), (0.0, 0.0))
    tight = {"a": same_spot, "b": same_spot}
    with pytest.raises(RobotError, match="no collision-free placement"):
        sample_placement(tight, {"a": 0.05, "b": 0.05}, seed=0, mount_xy=np.zeros(2))


def test_table_footprints_are_round_for_bottles_and_cups_and_leave_drawn_geoms_out():
    model = load_scene_spec(SCENE).compile()
    footprints = table_footprints(model, ("water", "cup", "tea", "spoon"))
    # Walls 4 mm thick around a 30 mm bottle, 40 mm cup: their outer corners.
    assert footprints["water"].round_radius == pytest.approx(0.035, abs=0.001)
    assert footprints["cup"].round_radius == pytest.approx(0.045, abs=0.001)
    # The tea bag is its 5 x 4 cm pillow (the string is only drawn); the spoon its handle, knob and bowl.
    assert footprints["tea"].round_radius is None
    np.testing.assert_allclose(footprints["tea"].shapes, [[0.0, 0.0, 0.025, 0.02, 0.0]], atol=1e-9)
    assert footprints["spoon"].round_radius is None and len(footprints["spoon"].shapes) == 3
