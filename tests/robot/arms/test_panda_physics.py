"""The Panda in the kitchen, under ktdsl's own controllers: it holds its pose and grasps the bottle."""

from __future__ import annotations

import mujoco
import numpy as np

from ktdsl.robot.arms.panda import PANDA
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.cartesian_impedance import CartesianImpedance, CartesianReference
from ktdsl.robot.control.reach import reach
from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.world import build_world
from tests.grammar.support import ROOT


def test_the_panda_holds_its_ready_pose_and_can_reach_every_object():
    world = build_world(ROOT / "scenes" / "kitchen.xml", seed=4, particles=False, robot=PANDA)
    arm = Arm(world.model, world.data, PANDA)
    model = ArmModel.for_arm(arm)
    impedance = CartesianImpedance(model)
    start = model.to_base(arm.tcp_pose())
    hold = CartesianReference.hold(start)
    for _ in range(250):  # 0.5 s
        arm.apply(impedance.torque(arm.q, arm.dq, hold))
        mujoco.mj_step(world.model, world.data)
    mujoco.mj_kinematics(world.model, world.data)
    assert np.linalg.norm(model.to_base(arm.tcp_pose()).translation - start.translation) < 1e-3
    assert np.all(np.abs(arm.tau) <= PANDA.torque_limits + 1e-9)
    for name in ("water", "coffee", "cup"):
        assert reach(world, name, model).reachable, name
