"""The kitchen scene and build_world: objects, particles, settling, determinism, bad input."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from ktdsl.errors import RobotError
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.judging import judges
from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.particles import ParticleSpec, particle_specs
from ktdsl.robot.sim.scene import load_scene_spec, scene_objects
from ktdsl.robot.sim.world import build_world

SCENE = Path(__file__).resolve().parents[3] / "scenes" / "kitchen.xml"
TABLE_TOP = 0.75


@pytest.fixture(scope="module")
def world():
    return build_world(SCENE, seed=0)


def test_objects_are_the_free_bodies_of_the_file(world):
    assert world.objects == ("cup", "water", "cap", "coffee", "spoon", "tea")
    assert scene_objects(load_scene_spec(SCENE)) == world.objects


def test_particles_follow_the_numerics(world):
    fills = particle_specs(load_scene_spec(SCENE))
    assert {name: (f.count, f.radius, f.mass) for name, f in fills.items()} == {
        "water": (20, 0.005, 0.003),
        "coffee": (40, 0.003, 0.0002),
    }
    for container, fill in fills.items():
        ids = world.particle_ids(container)
        assert len(ids) == fill.count
        assert np.allclose(world.model.body_mass[ids], fill.mass)


def test_bottle_with_water_weighs_about_0_3_kg(world):
    bottle = world.model.body_mass[world.body_id("water")]
    water = world.model.body_mass[world.particle_ids("water")].sum()
    assert bottle + water == pytest.approx(0.3, abs=0.01)


def test_settled_scene_is_upright_on_the_table_with_particles_inside(world):
    for name in ("cup", "water", "coffee", "spoon", "tea"):
        pos, _ = world.body_pose(name)
        assert judges.tilt(world, name) < np.deg2rad(2), name
        assert TABLE_TOP - 0.002 < pos[2] < TABLE_TOP + 0.03, name
    assert judges.dropped(world) == ()
    assert judges.knocked_over(world) == ()
    for container in ("water", "coffee"):
        pos, quat = world.body_pose(container)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, quat)
        local = (world.data.xpos[world.particle_ids(container)] - pos) @ rot.reshape(3, 3)
        radius = world.model.site_size[world.site_id(f"{container}_fill")][0]
        assert np.all(np.hypot(local[:, 0], local[:, 1]) < radius + 0.002)
        assert np.all(local[:, 2] > 0.008) and np.all(local[:, 2] < 0.06)


def test_the_bottle_starts_open_with_its_cap_on_the_table(world):
    assert not world.data.eq_active[world.model.equality("cap_on").id]
    cap, _ = world.body_pose("cap")
    assert cap[2] == pytest.approx(TABLE_TOP + 0.006, abs=2e-3)


def test_a_closed_bottle_has_its_cap_welded_on_and_it_stays():
    world = build_world(SCENE, seed=0, particles=False, welds={"cap_on": True})
    assert world.data.eq_active[world.model.equality("cap_on").id]
    cap, _ = world.body_pose("cap")
    bottle, _ = world.body_pose("water")
    assert cap[:2] == pytest.approx(bottle[:2], abs=1e-3)
    assert cap[2] - bottle[2] == pytest.approx(0.216, abs=2e-3)


def test_arm_stands_on_its_mount_at_the_ready_pose(world):
    arm = Arm(world.model, world.data)
    assert world.has_arm
    assert arm.q == pytest.approx(LWR.home_q, abs=1e-6)
    mount = world.data.site_xpos[world.site_id("robot_mount")]
    assert arm.base_pose().translation == pytest.approx(mount, abs=1e-9)
    assert arm.finger_q.sum() > 0.1  # open


def test_graspable_widths():
    # Outer diameter where the gripper closes: at most 8 cm, well inside the 110 mm stroke.
    model = build_world(SCENE, particles=False, arm=False, settle_steps=0).model
    for name in ("water", "coffee"):
        walls = [g for g in range(model.ngeom) if model.geom(g).name.startswith(f"{name}_wall")]
        outer = max(np.hypot(*model.geom_pos[g][:2]) + model.geom_size[g][0] for g in walls)
        assert 2 * outer <= 0.08, name


def test_same_seed_same_world_and_seeds_differ():
    a = build_world(SCENE, seed=3)
    b = build_world(SCENE, seed=3)
    c = build_world(SCENE, seed=4)
    assert a.data.qpos.tobytes() == b.data.qpos.tobytes()
    assert a.placement != c.placement


def test_without_particles():
    world = build_world(SCENE, particles=False, arm=False)
    assert world.particles == {}
    with pytest.raises(RobotError, match="holds no particles"):
        world.particle_ids("water")


def test_unknown_names_list_the_valid_ones(world):
    with pytest.raises(RobotError, match="objects: cup, water, cap, coffee, spoon, tea"):
        world.body_pose("kettle")
    with pytest.raises(RobotError, match="sites: .*cup_inside"):
        world.site_id("kettle_inside")


@pytest.mark.parametrize(
    ("authored", "edited", "message"),
    [
        ('"particles:water" data="20 ', '"particles:water" data="500 ', "holds .* particles .* 500 asked for"),
        ('name="robot_mount"', 'name="elsewhere"', "robot_mount"),
        ('"place:cup" data="0.58 0.70', '"place:cup" data="0.70 0.58', "minimum above its maximum"),
        ('"place:cup"', '"place:kettle"', "unknown body 'kettle'"),
        ('data="0.58 0.70 -0.10 0.10 0 360"', 'data="0.58 0.70 -0.10 0.10"', "needs 6 numbers: xmin xmax"),
        ('data="20 0.005 0.003"', 'data="20 0.005"', "needs 3 numbers: count radius mass"),
        ('data="20 0.005 0.003"', 'data="20 -0.005 0.003"', "needs count >= 0, radius and mass > 0"),
        ('"particles:water"', '"particles:juice"', "unknown body 'juice'"),
        ('site name="water_fill"', 'site name="water_top"', "needs a cylinder site 'water_fill'"),
    ],
)
def test_bad_scene_numerics_and_sites(tmp_path, authored, edited, message):
    assert authored in SCENE.read_text()
    bad = tmp_path / "bad.xml"
    bad.write_text(SCENE.read_text().replace(authored, edited))
    with pytest.raises(RobotError, match=message):
        build_world(bad)


def test_missing_and_broken_scene_files(tmp_path):
    with pytest.raises(RobotError, match="does not exist"):
        build_world(tmp_path / "missing.xml")
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><body></mujoco>")
    with pytest.raises(RobotError, match="not a valid MJCF"):
        build_world(broken)


def test_particle_fills_can_be_overridden_before_compiling():
    fills = {"water": ParticleSpec(30, 0.004, 0.002)}
    world = build_world(SCENE, arm=False, fills=fills, settle_steps=0)
    ids = world.particle_ids("water")
    assert len(ids) == 30 and np.allclose(world.model.body_mass[ids], 0.002)
    assert np.allclose(world.model.geom_size[world.model.body_geomadr[ids], 0], 0.004)
    assert len(world.particle_ids("coffee")) == 40
    with pytest.raises(RobotError, match="containers: water, coffee"):
        build_world(SCENE, arm=False, fills={"cup": ParticleSpec(5, 0.004, 0.002)})


def test_edit_hook_adds_bodies_that_are_not_objects():
    def add_marker(spec: mujoco.MjSpec) -> None:
        spec.worldbody.add_body(name="marker", mocap=True, pos=[0.2, 0.2, 1.0])

    world = build_world(SCENE, arm=False, particles=False, edit=add_marker)
    assert world.body_pose("marker")[0] == pytest.approx([0.2, 0.2, 1.0])
    assert "marker" not in world.objects


def test_a_rolled_spoon_comes_to_rest_instead_of_rocking():
    # Laid down with a roll about its handle (as a gripper opening on it may leave it), the spoon rocked
    # on its round knob and bowl without losing energy: at ±46° to the end of a run, so "knocked over"
    # (45°) came down to the phase. Rolling friction (condim 6) must damp it out.
    world = build_world(SCENE, seed=0, particles=False, arm=False)
    model, data = world.model, world.data
    joint = model.joint("spoon")
    data.qvel[joint.dofadr[0] + 3] = 40.0  # rad/s about the handle, the body's x axis
    tilts = []
    for step in range(round(4.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
        if step * model.opt.timestep >= 3.0:
            tilts.append(judges.tilt(world, "spoon"))
    assert max(tilts) < np.deg2rad(5.0), f"still rocking: up to {np.degrees(max(tilts)):.0f}° after 3 s"
