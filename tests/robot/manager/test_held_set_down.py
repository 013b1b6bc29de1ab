"""A held bottle whose motion would set it down against another object is set down clear of it."""

from pathlib import Path

import numpy as np

from ktdsl.grammar.model import Atom, Primitive
from ktdsl.grammar.params import Params
from ktdsl.robot.learning.set_down import SET_DOWN_GAP
from ktdsl.robot.manager.robot_manager import SimRobotManager
from ktdsl.robot.sim.placement import table_footprints
from ktdsl.robot.sim.world import build_world
from ktdsl.runtime.interface import ControlMode

SCENE = Path(__file__).resolve().parents[3] / "scenes/kitchen.xml"
TEA_HALF = np.array([0.025, 0.02])
"""Half-extents of the tea bag's box, m (scenes/kitchen.xml)."""


def holding_the_bottle() -> SimRobotManager:
    """The robot with the bottle between its closed fingers (made weightless: only the wiring is tested)."""
    world = build_world(SCENE, seed=0, particles=False)
    robot = SimRobotManager(world, Params())
    grasp = world.model.site_pos[world.site_id("water_grasp")]
    world.set_body_pose("water", robot.tcp_pose()[:3] - grasp, np.array([1.0, 0, 0, 0]))
    world.set_body_pose("cap", world.body_pose("water")[0] + np.array([0, 0, 0.216]))
    world.model.body_gravcomp[[world.body_id("water"), world.body_id("cap")]] = 1.0
    robot.set_mode(ControlMode.HOLD)
    robot.dispatch("grip", Primitive(head=Atom(name="grip"), motion="gripper", command="close"))
    for _ in range(500):
        robot.step()
    assert robot.held == "water"
    return robot


def set_down_goal(robot: SimRobotManager, spot: np.ndarray) -> np.ndarray:
    """Where a world-frame motion sets the bottle down at ``spot`` (2,) on the table, as the hand holds it now."""
    tcp = robot.tcp_pose()
    bottle = robot.world.body_pose("water")[0]
    goal = tcp.copy()
    goal[:2] = spot + (tcp[:2] - bottle[:2])
    goal[2] = 0.75 + (tcp[2] - bottle[2])
    robot.dispatch("down", Primitive(head=Atom(name="down"), motion="linear", frame="world", goal=tuple(goal)))
    robot.step()
    return robot.motion_goal()[1] - goal


def test_a_set_down_against_the_tea_box_moves_clear_and_a_free_one_stays() -> None:
    robot = holding_the_bottle()
    world = robot.world
    tea = np.array([0.62, 0.20])
    world.set_body_pose("tea", np.array([*tea, 0.762]), np.array([1.0, 0, 0, 0]))
    for _ in range(40):  # a perception sample (30 Hz) sees the tea box there
        robot.step()
    bottle = table_footprints(world.model, ("water",))["water"].round_radius
    spot = tea + np.array([0.0, 0.05])  # 3 cm between the box and the bottle's centre: against it
    shift = set_down_goal(robot, spot)
    assert np.linalg.norm(shift[:2]) > 0.01 and shift[2] == 0.0
    landed = spot + shift[:2]
    gap = np.linalg.norm(np.maximum(np.abs(landed - tea) - TEA_HALF, 0.0))
    assert gap >= bottle + SET_DOWN_GAP - 1e-9
    far = tea + np.array([0.0, 0.15])
    # A clear place stays (the goal's quaternion to rounding: the frame change normalises it).
    assert np.abs(set_down_goal(robot, far)).max() < 1e-12
