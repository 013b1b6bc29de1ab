"""ktdsl: learn structured robot tasks from one kinesthetic demonstration.

Layers, with imports flowing one way: ``grammar`` (the task language) →
``runtime`` (the attentional executive, pure Python) → ``robot`` (MuJoCo
simulation, Pinocchio control model, segmentation and motion primitives) →
``cli`` (the ``kt`` command).
"""

import os

__version__ = "0.1.0"

# Pictures and video are rendered offscreen. mujoco picks its GL backend once, when it is first imported,
# and the robot, studio and bench modules all import it, so the headless default is set here, before any
# of them; a MUJOCO_GL of the user's wins.
os.environ.setdefault("MUJOCO_GL", "egl")
