"""A franky-sim server for the tests: one FR3 on a free loopback address, and a teacher's hand on stdin.

Run as ``python -m tests.robot.franka.sim_server``; it prints ``ready <address>`` once franky can connect.
Lines on stdin move the hand that guides the arm (franky-sim cannot be pushed by a person):

- ``hand X Y Z``: grab the arm's hand and pull it towards (X, Y, Z) in the arm's base frame, m, with a
  spring and damper on the hand body (a person's grip on the arm: ``HAND_STIFFNESS``, ``HAND_DAMPING``);
- ``release``: let go.
"""

from __future__ import annotations

import sys
import threading

import mujoco
import numpy as np

HAND_STIFFNESS = 400.0
"""N/m of the teacher's grip."""
HAND_DAMPING = 40.0
"""N·s/m of the teacher's grip."""
MAX_PULL = 40.0
"""N, the most the teacher's hand pulls with."""


def main() -> None:
    import franky_sim
    from franky_sim.mujoco_simulator import MujocoSimulator

    target: list[np.ndarray | None] = [None]

    def pull(sim) -> None:
        data, model = sim.data, sim.model
        body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "robot0_hand")
        goal = target[0]
        if goal is None:
            data.xfrc_applied[body] = 0.0
            return
        velocity = np.zeros(6)
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, body, velocity, 0)
        force = HAND_STIFFNESS * (goal - data.xpos[body]) - HAND_DAMPING * velocity[3:]
        size = float(np.linalg.norm(force))
        data.xfrc_applied[body, :3] = force if size <= MAX_PULL else force * (MAX_PULL / size)
        data.xfrc_applied[body, 3:] = 0.0

    def listen() -> None:
        for line in sys.stdin:
            words = line.split()
            if words[:1] == ["hand"] and len(words) == 4:
                target[0] = np.array([float(w) for w in words[1:]])
            elif words == ["release"]:
                target[0] = None

    with MujocoSimulator(enable_visualization=False) as sim:
        robot = sim.add_robot()
        sim.register_pre_step_callback(pull)
        with franky_sim.SimulationServer(sim) as server:
            print(f"ready {robot.hostname}", flush=True)
            threading.Thread(target=listen, daemon=True).start()
            server.run_forever()


if __name__ == "__main__":
    main()
