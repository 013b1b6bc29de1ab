"""The primitive player's references drive the project's impedance controller on the simulated arm."""

import mujoco
import numpy as np
import pinocchio as pin
from dmp_demos import minimum_jerk

from ktdsl.grammar.model import Atom, Compound, Primitive
from ktdsl.grammar.params import Params
from ktdsl.robot.arms.lwr import LWR
from ktdsl.robot.control.arm_model import ArmModel
from ktdsl.robot.control.cartesian_impedance import CartesianImpedance, CartesianReference
from ktdsl.robot.geometry.frames import Frame, pose_to_se3, se3_to_pose
from ktdsl.robot.learning.pose_dmp import PoseDMP
from ktdsl.robot.learning.primitive_player import PrimitivePlayer
from tests.robot.arm_alone import arm_alone

HEAD = Compound(functor="noa", args=(Atom(name="cup"),))


def run_on_arm(arm, control, player, seconds):
    """Track the player's references; returns whether and when it was done, and the worst tracking error."""
    dt = arm.model.opt.timestep
    worst = 0.0
    for k in range(int(round(seconds / dt))):
        ref = player.step(dt)
        tau = control.torque(arm.q, arm.dq, CartesianReference.at(pose_to_se3(ref.pose), ref.twist, ref.accel))
        arm.apply(tau)
        mujoco.mj_step(arm.model, arm.data)
        tcp = se3_to_pose(arm.tcp_pose_base())
        worst = max(worst, float(np.linalg.norm(tcp[:3] - ref.pose[:3])))
        if player.done(tcp, control.model.jacobian(arm.q) @ arm.dq):
            return (k + 1) * dt, worst, tcp
    return None, worst, tcp


def test_foa_then_noa_on_the_arm_reach_a_moved_cup():
    arm = arm_alone(LWR.home_q)
    control = CartesianImpedance(ArmModel.for_arm(arm))
    params = Params()
    home = se3_to_pose(arm.tcp_pose_base())
    cup = np.concatenate([home[:3] + [-0.05, 0.12, -0.12], [np.cos(0.2), 0.0, 0.0, np.sin(0.2)]])
    frame = Frame.of_object(cup)
    # Learned in the cup's frame: reach its sphere (FOA), then a 10 cm hooked approach (NOA).
    entry = frame.pose_to_frame(home)
    entry[:3] = [-0.11, 0.0, 0.04]
    foa = Primitive(head=HEAD, motion="linear", frame="cup", duration=2.0, goal=tuple(entry))
    t = np.linspace(0.0, 1.5, 151)
    m = minimum_jerk(t / 1.5)[:, None]
    local = np.tile(entry, (len(t), 1))
    local[:, :3] = entry[:3] + m * ([0.11, 0.0, -0.02] - entry[:3]) + np.sin(np.pi * m) * [0.0, 0.03, 0.0]
    noa = PoseDMP.fit(t, local).to_primitive(HEAD, frame="cup")

    done_at, worst, tcp = run_on_arm(arm, control, PrimitivePlayer(foa, lambda: cup, home, params), 3.0)
    assert done_at is not None and worst < 0.01
    start = se3_to_pose(arm.tcp_pose_base())
    done_at, worst, tcp = run_on_arm(arm, control, PrimitivePlayer(noa, lambda: cup, start, params), 3.0)
    assert done_at is not None and done_at < 2.5 and worst < 0.01
    goal = frame.pose_to_world(np.array(noa.goal))
    assert np.linalg.norm(tcp[:3] - goal[:3]) < params.goal_tolerance
    assert np.linalg.norm(pin.log3(pose_to_se3(goal).rotation @ pose_to_se3(tcp).rotation.T)) < 0.05
