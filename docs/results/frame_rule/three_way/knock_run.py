"""Run a task; stop at the first object tipped over 30 degrees and say when, during which motion, and where things were."""
import sys
from pathlib import Path
import numpy as np
from ktdsl.robot.manager.execution import run_task

task, seed = Path(sys.argv[1]), int(sys.argv[2])
NAMES = ("cup", "water", "coffee", "spoon", "tea")
class Tipped(Exception):
    pass
def tilt(quat):
    w, x, y, z = quat
    return np.degrees(np.arccos(np.clip(1 - 2 * (x * x + y * y), -1, 1)))
start = {}
def watch(session):
    r = session.robot
    for name in NAMES:
        pos, quat = session.world.body_pose(name)
        start.setdefault(name, tilt(quat))
        if name != r._held and abs(tilt(quat) - start[name]) > 30:
            print(f"{session.now:.2f} s: {name} tipped {tilt(quat):.0f} deg during {r._motion}, held {r._held}")
            for other in NAMES:
                p, q = session.world.body_pose(other)
                print("  ", other, np.round(p, 3), f"tilt {tilt(q):.0f}")
            print("   tcp", np.round(r.tcp_pose()[:3], 3))
            print("\n".join(session.supervisor.trace[-12:]))
            raise Tipped
try:
    rep = run_task(task, seed=seed, max_time=200.0, on_step=watch)
    print("no tip", rep.success, rep.sim_time_s)
except Tipped:
    pass
