"""Applies fault lines to a running simulation: objects knocked or moved, perception blinded or noisy, slips, shoves.

The world misbehaves through the same channels it would for real: object poses in MuJoCo, the
samples perception takes, the contacts of the fingers, a wrench on the hand, the words heard. The
robot is told nothing; what it notices, it notices through perception and speech.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from ktdsl.errors import KtSemanticError, SourceLocation
from ktdsl.robot.people.fault_script import FaultLine, Mishear, MoveObject, Noise, Occlude, Push, Shove, Slip
from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.perception import Perception
from ktdsl.robot.sim.world import World
from ktdsl.runtime.interface import Speech

SLIP_TIME = 0.3
"""Sim s the fingers lose their hold in a slip: long enough for the object to fall clear of them."""
REPEAT_AFTER = 1.0
"""Sim s after the robot says it did not understand before the person says the misheard line again."""
CARRIED_RADIUS = 0.15
"""m: a container's particles within this of its origin when it is knocked travel with it (they are inside)."""
MISHEARD_WORDS = ("table", "window", "hello", "maybe", "yellow", "sorry", "later", "garden", "seven", "what")
"""What a misheard line becomes: words that mean nothing to the robot, so a mishearing never becomes another command."""


@dataclass(frozen=True)
class Injected:
    """One thing a fault did, at a sim time (for the run report)."""

    time: float
    text: str


class FaultInjector:
    """Applies ``faults`` as the run's sim clock passes their times; call :meth:`before_step` and :meth:`after_step`.

    replies : what the robot has said so far (``Announcement``-like, with ``time`` and ``text``): a
        person who was misheard says the line again when the robot answers that it did not understand.
    seed : fixes the noise bursts and the mishearings.
    """

    def __init__(self, world: World, perception: Perception, faults: Sequence[FaultLine], seed: int = 0,
                 replies: Sequence = ()) -> None:
        names = set(world.objects)
        self.world, self.perception = world, perception
        self.faults = [f.fault for f in faults]
        unknown = next((f for f in faults if f.obj is not None and f.obj not in names), None)
        if unknown is not None:
            # The object is the word after the verb, where the line's first word ends.
            verb_end = unknown.location.column - 1 + len(unknown.source_line.split()[0])
            column = unknown.source_line.index(unknown.obj, verb_end)
            raise KtSemanticError(f"unknown object {unknown.obj!r}; the scene has: {', '.join(sorted(names))}",
                                  SourceLocation(unknown.location.path, unknown.location.line, column + 1),
                                  unknown.source_line)
        self.log: list[Injected] = []
        self._arm = Arm(world.model, world.data, world.robot)
        # The shove pushes the body that carries the TCP, as the teacher's hand does.
        self._hand = int(world.model.site_bodyid[self._arm.tcp_site_id])
        self._fingers = [g for g in range(world.model.ngeom)
                         if world.model.geom_bodyid[g] in {world.body_id(f) for f in self._arm.finger_bodies}]
        self._finger_collision = world.model.geom_contype[self._fingers].copy(), \
            world.model.geom_conaffinity[self._fingers].copy()
        self._rng = np.random.default_rng([seed, 15])
        self._mishear = next((f.probability for f in self.faults if isinstance(f, Mishear)), 0.0)
        self._replies = replies
        self._answered = len(replies)
        self._misheard: Speech | None = None
        self._repeat: tuple[float, Speech] | None = None
        self._done: set[int] = set()
        self._active: set[int] = set()
        self._slip_until: float | None = None
        self._force = np.zeros(3)

    def before_step(self) -> list[Speech]:
        """Start and end what is due at the world's time; returns what a misheard person says again now."""
        now = float(self.world.data.time)
        for k, fault in enumerate(self.faults):
            if k in self._done:
                continue
            if isinstance(fault, Push | MoveObject | Slip) and now >= fault.at:
                self._done.add(k)
                self._once(fault, now)
            elif isinstance(fault, Occlude | Noise | Shove):
                if k not in self._active and now >= fault.start:
                    self._active.add(k)
                    self._begin(fault, now)
                elif k in self._active and now >= fault.start + fault.duration:
                    self._active.discard(k)
                    self._done.add(k)
                    self._end(fault, now)
        if self._slip_until is not None and now >= self._slip_until:
            self._slip_until = None
            contype, conaffinity = self._finger_collision
            self.world.model.geom_contype[self._fingers] = contype
            self.world.model.geom_conaffinity[self._fingers] = conaffinity
        if self._force.any():
            self.world.data.xfrc_applied[self._hand, :3] += self._force
        return self._person_repeats(now)

    @property
    def will_say_again(self) -> bool:
        """Whether a misheard line is still to be said again (the robot's answer awaited, or the pause after it)."""
        return self._misheard is not None or self._repeat is not None

    def after_step(self) -> None:
        """Take the shove's force off again: the teacher's hand writes the same wrench each step."""
        if self._force.any():
            self.world.data.xfrc_applied[self._hand, :3] -= self._force

    def hear(self, speech: Speech) -> Speech:
        """What the robot hears of ``speech``: with the mishear probability, a random word instead."""
        if self._mishear <= 0.0:
            return speech
        # A person who says something new has moved on: a misheard line not yet said again is dropped
        # (a `stop` said again after its `repeat` would stop the robot for good).
        self._misheard, self._repeat = None, None
        draw, pick = self._rng.random(), int(self._rng.integers(len(MISHEARD_WORDS)))
        if draw >= self._mishear:
            return speech
        word = MISHEARD_WORDS[pick]
        self._misheard = speech
        self.log.append(Injected(float(self.world.data.time), f"mishear {speech.text!r} as {word!r}"))
        return Speech(word, (word,))

    # Internals ----------------------------------------------------------------------------------------

    def _person_repeats(self, now: float) -> list[Speech]:
        if self._mishear <= 0.0:
            return []
        for reply in self._replies[self._answered:]:
            if reply.text.startswith("I did not understand") and self._misheard is not None:
                self._repeat = (reply.time + REPEAT_AFTER, self._misheard)
                self._misheard = None
        self._answered = len(self._replies)
        if self._repeat is not None and now >= self._repeat[0]:
            said, self._repeat = self._repeat[1], None
            return [said]
        return []

    def _once(self, fault: Push | MoveObject | Slip, now: float) -> None:
        if isinstance(fault, Slip):
            self._slip(now)
            return
        pos, _ = self.world.body_pose(fault.obj)
        if isinstance(fault, Push):
            shift = np.asarray(fault.by, dtype=float)
            what = f"push {fault.obj} by {' '.join(f'{v:g}' for v in fault.by)} m"
        else:
            shift = np.array([fault.to[0] - pos[0], fault.to[1] - pos[1], 0.0])
            what = f"move {fault.obj} to {fault.to[0]:g} {fault.to[1]:g}"
        self._shift(fault.obj, pos, shift)
        self.log.append(Injected(now, what))

    def _shift(self, obj: str, pos: np.ndarray, shift: np.ndarray) -> None:
        """Translate ``obj`` and the particles inside it by ``shift``, at rest, as a hand setting it down.

        Inside are its own particles still near it, and any poured into it: those within its ``NAME_inside``
        cylinder (coffee in the cup, when the cup is knocked after the coffee was poured).
        """
        model, data = self.world.model, self.world.data
        bodies = [self.world.body_id(obj)]
        site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{obj}_inside")
        for container in self.world.particles:
            ids = self.world.particle_ids(container)
            if container == obj:
                bodies += [b for b in ids if np.linalg.norm(data.xpos[b] - pos) < CARRIED_RADIUS]
            elif site >= 0:
                # The site's frame: z along the cylinder's axis (xmat is row-major world-from-site).
                local = (data.xpos[ids] - data.site_xpos[site]) @ data.site_xmat[site].reshape(3, 3)
                radius, half_height = model.site_size[site][:2]
                poured = (np.hypot(local[:, 0], local[:, 1]) <= radius) & (np.abs(local[:, 2]) <= half_height)
                bodies += ids[poured].tolist()
        for body in bodies:
            joint = model.body_jntadr[body]
            qadr, vadr = model.jnt_qposadr[joint], model.jnt_dofadr[joint]
            data.qpos[qadr:qadr + 3] += shift
            data.qvel[vadr:vadr + 6] = 0.0
        mujoco.mj_forward(model, data)

    def _slip(self, now: float) -> None:
        if self.perception.held is None:
            self.log.append(Injected(now, "slip: nothing held"))
            return
        # The fingers stop touching anything for a moment: the object falls from between them.
        self.world.model.geom_contype[self._fingers] = 0
        self.world.model.geom_conaffinity[self._fingers] = 0
        self._slip_until = now + SLIP_TIME
        self.log.append(Injected(now, f"slip: {self.perception.held} falls from the gripper"))

    def _begin(self, fault: Occlude | Noise | Shove, now: float) -> None:
        if isinstance(fault, Occlude):
            self.perception.hide(fault.obj, True)
            self.log.append(Injected(now, f"occlude {fault.obj} for {fault.duration:g} s"))
        elif isinstance(fault, Noise):
            self.perception.jitter(fault.obj, fault.sigma, self._rng)
            self.log.append(Injected(now, f"noise {fault.obj} σ {fault.sigma:g} m for {fault.duration:g} s"))
        else:
            self._force = fault.force * self._direction(fault)
            self.log.append(Injected(now, f"shove {fault.force:g} N for {fault.duration:g} s"))

    def _end(self, fault: Occlude | Noise | Shove, now: float) -> None:
        if isinstance(fault, Occlude):
            self.perception.hide(fault.obj, False)
        elif isinstance(fault, Noise):
            self.perception.jitter(fault.obj, 0.0, self._rng)
        else:
            self._force = np.zeros(3)
        self.log.append(Injected(now, f"end of {type(fault).__name__.lower()}"))

    def _direction(self, fault: Shove) -> np.ndarray:
        if fault.along is not None:
            along = np.asarray(fault.along, dtype=float)
            return along / np.linalg.norm(along)
        outward = self._arm.tcp_position() - self._arm.base_pose().translation
        outward[2] = 0.0
        length = float(np.linalg.norm(outward))
        return outward / length if length > 1e-6 else np.array([1.0, 0.0, 0.0])
