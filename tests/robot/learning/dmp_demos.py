"""Synthetic demonstrations for the robot tests: smooth seeded curves and a scripted pouring session."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ktdsl.grammar.params import Params
from ktdsl.robot.geometry.frames import Frame
from ktdsl.robot.geometry.rotations import matrix_to_quat


def minimum_jerk(u: np.ndarray) -> np.ndarray:
    """Phase 0→1 with zero velocity and acceleration at both ends, for u (n,) in [0, 1]."""
    return 10 * u**3 - 15 * u**4 + 6 * u**5


def curve(seed: int, duration: float = 2.0, rate: float = 500.0) -> tuple[np.ndarray, np.ndarray]:
    """A random smooth 3-D curve of 20-40 cm: times (n,), positions (n, 3)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, duration, int(round(duration * rate)) + 1)
    m = minimum_jerk(t / duration)[:, None]
    start = rng.uniform(-0.3, 0.3, 3)
    offset = rng.uniform(-0.3, 0.3, 3)
    bends = rng.uniform(-0.08, 0.08, (2, 3))
    p = start + offset * m + bends[0] * np.sin(np.pi * m) + bends[1] * np.sin(2 * np.pi * m)
    return t, p


def orientations(seed: int, t: np.ndarray) -> np.ndarray:
    """A random smooth rotation of up to ~100° with a wobble: quaternions (n, 4) (w, x, y, z)."""
    rng = np.random.default_rng(seed + 1000)
    m = minimum_jerk(t / t[-1])
    base = pin.exp3(rng.uniform(-1.0, 1.0, 3))
    turn, wobble = rng.uniform(-1.0, 1.0, 3), rng.uniform(-0.3, 0.3, 3)
    q, previous = [], None
    for mk in m:
        previous = matrix_to_quat(pin.exp3(turn * mk + wobble * np.sin(np.pi * mk)) @ base, near=previous)
        q.append(previous)
    return np.array(q)


def angle_between(qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
    """Rotation angle between quaternions (n, 4) and (n, 4), rad, shape (n,)."""
    return 2.0 * np.arccos(np.clip(np.abs(np.sum(qa * qb, axis=-1)), 0.0, 1.0))


def rms(x: np.ndarray) -> float:
    """Root mean square of the row norms of x (n, d), or of x (n,)."""
    x = np.asarray(x)
    return float(np.sqrt(np.mean(np.sum(x**2, axis=-1)))) if x.ndim > 1 else float(np.sqrt(np.mean(x**2)))


RATE = 50.0
RADIUS = Params().proximity_radius
BOTTLE = np.array([0.55, 0.25, 0.10])
CUP = np.array([0.55, -0.20, 0.05])
HOME = np.array([0.30, 0.00, 0.50])
PLACE = np.array([0.55, 0.45, 0.10])
DOWN = np.array([np.pi, 0.0, 0.0])  # gripper pointing down
POUR = np.array([np.pi, 0.0, 0.0]) + np.array([0.0, 2.1, 0.0])  # tilted by 120°


@dataclass
class Demo:
    """A scripted demonstration: samples (t, tcp pose, object poses, held) and gripper commands."""

    samples: list = field(default_factory=list)
    commands: list = field(default_factory=list)

    def feed(self, segmenter):
        segments, commands = [], list(self.commands)
        for t, tcp, objects, held in self.samples:
            while commands and commands[0][0] <= t:
                segments += segmenter.gripper(*commands.pop(0))
            segments += segmenter.observe(t, tcp, objects, held)
        segments += segmenter.finish(self.samples[-1][0])
        return segments


def pose(p, rotvec):
    return np.concatenate([p, matrix_to_quat(pin.exp3(rotvec))])


def pouring_demo(transform=None, held_delay=0, graze=False, noise=0.0) -> Demo:
    """Home → bottle, close, → cup, pour, → place, open, retreat, → home; all poses moved by ``transform``."""
    legs = [  # (to position, to rotation vector, seconds, event after the leg)
        (BOTTLE + [-0.15, 0.0, 0.02], DOWN, 2.0, None),
        (BOTTLE, DOWN, 1.5, None),
        (BOTTLE, DOWN, 0.5, "close"),
        (BOTTLE, DOWN, 0.5, None),
        (BOTTLE + [0.0, 0.0, 0.15], DOWN, 1.5, None),
        (CUP + [0.0, 0.10, 0.15], DOWN, 2.5, None),
        (CUP + [0.0, 0.05, 0.08], DOWN, 1.5, None),
        (CUP + [0.0, 0.05, 0.08], POUR, 2.0, None),
        (CUP + [0.0, 0.05, 0.08], DOWN, 2.0, None),
        (CUP + [0.0, 0.10, 0.15], DOWN, 1.0, None),
        (PLACE, DOWN, 3.0, None),
        (PLACE, DOWN, 0.5, "open"),
        (PLACE, DOWN, 0.5, None),
        (PLACE + [-0.2, 0.0, 0.1], DOWN, 2.0, None),
        (HOME, DOWN, 2.0, None),
    ]
    transform = transform or Frame.world()
    rng = np.random.default_rng(7)
    demo = Demo()
    p, r, t = HOME.copy(), DOWN.copy(), 0.0
    held, bottle, pending = None, BOTTLE.copy(), None
    yaw_q = matrix_to_quat(transform.rotation)
    for to_p, to_r, seconds, event in legs:
        n = int(round(seconds * RATE))
        for k in range(1, n + 1):
            m = minimum_jerk(np.array([k / n]))[0]
            tk = t + k / RATE
            tcp_local = pose(p + (to_p - p) * m, r + (to_r - r) * m)
            if pending is not None and k == held_delay + 1:
                held, pending = pending if pending != "release" else None, None
            if held == "water":
                bottle = tcp_local[:3].copy()
            if graze:
                # Wobble the path by 1 mm to the sphere's surface and back on the way in.
                tcp_local[:3] += 0.001 * np.sin(2 * np.pi * 7 * tk) * np.array([1.0, 0.0, 0.0])
            objects = {
                "water": transform.pose_to_world(np.concatenate([bottle, [1.0, 0.0, 0.0, 0.0]])),
                "cup": transform.pose_to_world(np.concatenate([CUP, [1.0, 0.0, 0.0, 0.0]])),
            }
            objects["water"][3:] = yaw_q
            objects["cup"][3:] = yaw_q
            if noise:
                objects["water"][:3] += rng.normal(0.0, noise, 3)
                objects["cup"][:3] += rng.normal(0.0, noise, 3)
            demo.samples.append((tk, transform.pose_to_world(tcp_local), objects, held))
        p, r, t = to_p.copy(), to_r.copy(), t + n / RATE
        if event is not None:
            demo.commands.append((t + 0.5 / RATE, event))
            pending = "water" if event == "close" else "release"
    return demo
