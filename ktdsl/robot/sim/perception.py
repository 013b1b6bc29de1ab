"""Simulated object perception: poses at a fixed rate, with seeded noise and occlusion dropouts.

The robot's view of the world, as opposed to the simulator's truth (see judges.py). Each sample reads
every object's pose from the simulator, perturbs it, and may drop it as occluded, in which case the last
seen pose is kept and flagged stale. Poses are given in the world frame and in the robot base frame (the
frame of the scene's ``robot_mount`` site, where the arm's base sits).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np

from ktdsl.errors import RobotError
from ktdsl.robot.geometry.vectors import norm
from ktdsl.robot.sim.perception_kernel import perceived_poses
from ktdsl.robot.sim.scene import MOUNT_SITE
from ktdsl.robot.sim.world import World

PERCEPTION_RATE = 30.0
"""Hz, as the paper's tracker (Sect. 4)."""


@dataclass(frozen=True)
class ObjectPose:
    """What perception believes about one object."""

    name: str
    pos: np.ndarray
    """Position in the world frame, shape (3,), m."""
    quat: np.ndarray
    """Orientation in the world frame, shape (4,), wxyz."""
    pos_base: np.ndarray
    """Position in the robot base frame, shape (3,), m."""
    quat_base: np.ndarray
    """Orientation in the robot base frame, shape (4,), wxyz."""
    stamp: float
    """Simulation time, s, of the measurement this pose comes from."""
    stale: bool
    """The object was occluded at the latest sample; this is the last pose seen."""
    held: bool
    """The gripper holds this object."""


class Perception:
    """Samples object poses from a world at ``rate`` Hz of simulation time.

    pos_noise : standard deviation, m, of the Gaussian noise added to each position coordinate.
    rot_noise : standard deviation, rad, of each component of a random rotation vector applied to orientations.
    dropout : probability that an object is occluded at a sample (independently per object and sample).

    The first sample, taken at construction, is never occluded: the robot has looked at the table once.
    All random draws come from one generator seeded by ``seed``, in a fixed order, so runs repeat exactly.
    """

    def __init__(
        self,
        world: World,
        rate: float = PERCEPTION_RATE,
        pos_noise: float = 0.0,
        rot_noise: float = 0.0,
        dropout: float = 0.0,
        seed: int = 0,
        base_site: str = MOUNT_SITE,
    ):
        if rate <= 0:
            raise RobotError(f"perception rate must be positive, got {rate} Hz")
        if pos_noise < 0 or rot_noise < 0:
            raise RobotError("perception noise must be non-negative")
        if not 0.0 <= dropout < 1.0:
            raise RobotError(f"dropout must be a probability in [0, 1), got {dropout}")
        self._world = world
        self._period = 1.0 / rate
        self._pos_noise = pos_noise
        self._rot_noise = rot_noise
        self._dropout = dropout
        self._rng = np.random.default_rng(seed)
        self._base = world.site_id(base_site)
        self._bodies = {name: world.body_id(name) for name in world.objects}
        self._body_ids = np.array(list(self._bodies.values()), dtype=np.int64)
        self._poses: dict[str, ObjectPose] = {}
        self._held: str | None = None
        self._hidden: set[str] = set()
        self._jitter: dict[str, tuple[float, np.random.Generator]] = {}
        self._next = float(world.data.time)
        self._sample(occlusion=False)

    @property
    def poses(self) -> Mapping[str, ObjectPose]:
        """The latest belief per object, in the world's object order."""
        return self._poses

    @property
    def held(self) -> str | None:
        """The object the gripper holds, as last reported to :meth:`update`."""
        return self._held

    def update(self, held: str | None = None) -> bool:
        """Take a sample if one is due at the world's current time; returns whether one was taken.

        held : the object the gripper holds now (from the gripper state), or None.
        """
        if held is not None and held not in self._bodies:
            raise RobotError(f"held object {held!r} is not an object; objects: {', '.join(self._bodies)}")
        self._held = held
        if self._world.data.time + 1e-9 < self._next:
            return False
        self._sample(occlusion=True)
        return True

    def hide(self, name: str, hidden: bool) -> None:
        """An injected occlusion: while hidden, samples keep ``name``'s last pose, flagged stale."""
        self.pose(name)
        if hidden:
            self._hidden.add(name)
        else:
            self._hidden.discard(name)

    def jitter(self, name: str, sigma: float, rng: np.random.Generator) -> None:
        """An injected burst of noise: ``sigma`` m more on each coordinate of ``name``, from ``rng``; 0 ends it.

        Its own generator, so the burst leaves the seeded noise of every other sample as it was.
        """
        self.pose(name)
        if sigma > 0:
            self._jitter[name] = (sigma, rng)
        else:
            self._jitter.pop(name, None)

    def pose(self, name: str) -> ObjectPose:
        """The latest belief about ``name``."""
        if name not in self._poses:
            raise RobotError(f"no object {name!r} is perceived; objects: {', '.join(self._poses)}")
        return self._poses[name]

    def distances(self, point: np.ndarray) -> dict[str, float]:
        """Distance, m, from a world point, shape (3,) (the TCP), to each perceived object's origin."""
        point = np.asarray(point, dtype=float)
        return {name: norm(pose.pos - point) for name, pose in self._poses.items()}

    def _sample(self, occlusion: bool) -> None:
        data = self._world.data
        now = float(data.time)
        # Keep the schedule on the rate's grid, so the mean rate is exact whatever the step size.
        while self._next <= now + 1e-9:
            self._next += self._period
        base_pos = data.site_xpos[self._base]
        base_rot = data.site_xmat[self._base].reshape(3, 3)
        base_quat = np.zeros(4)
        mujoco.mju_mat2Quat(base_quat, data.site_xmat[self._base])
        base_inv = np.zeros(4)
        mujoco.mju_negQuat(base_inv, base_quat)
        # Draw every number for every object each sample, used or not, so a change in dropout does not
        # shift the noise sequence of the others.
        noise_pos = self._rng.normal(0.0, 1.0, (len(self._bodies), 3)) * self._pos_noise
        noise_rot = self._rng.normal(0.0, 1.0, (len(self._bodies), 3)) * self._rot_noise
        occluded = self._rng.random(len(self._bodies)) < self._dropout
        jitter = np.zeros((len(self._bodies), 3))
        skipped = []
        for k, name in enumerate(self._bodies):
            if (name in self._hidden or (occlusion and occluded[k])) and name in self._poses:
                skipped.append(k)
            elif name in self._jitter:
                sigma, rng = self._jitter[name]
                jitter[k] = rng.normal(0.0, sigma, 3)
        n = len(self._bodies)
        pos, quat, pos_base, quat_base = np.empty((n, 3)), np.empty((n, 4)), np.empty((n, 3)), np.empty((n, 4))
        perceived_poses(
            pos, quat, pos_base, quat_base, data.xpos, data.xquat, self._body_ids, noise_pos, jitter, noise_rot,
            base_pos, base_rot, base_inv,
        )  # fmt: skip
        for k, name in enumerate(self._bodies):
            held = name == self._held
            if skipped and k in skipped:
                self._poses[name] = _replace_flags(self._poses[name], stale=True, held=held)
            else:
                self._poses[name] = ObjectPose(name, pos[k], quat[k], pos_base[k], quat_base[k], now, False, held)

def _replace_flags(pose: ObjectPose, stale: bool, held: bool) -> ObjectPose:
    return ObjectPose(pose.name, pose.pos, pose.quat, pose.pos_base, pose.quat_base, pose.stamp, stale, held)


def grasped_object(world: World, left: str, right: str) -> str | None:
    """The object touching both finger bodies ``left`` and ``right`` (what the gripper holds), if any."""
    model, data = world.model, world.data
    # Whole contact arrays, not a loop over contacts: a pour has hundreds of particle contacts.
    b1 = model.geom_bodyid[data.contact.geom1]
    b2 = model.geom_bodyid[data.contact.geom2]
    touched = []
    for finger in (world.body_id(left), world.body_id(right)):
        touched.append({*b2[b1 == finger].tolist(), *b1[b2 == finger].tolist()})
    both = touched[0] & touched[1]
    return next((name for name in world.objects if world.body_id(name) in both), None)
