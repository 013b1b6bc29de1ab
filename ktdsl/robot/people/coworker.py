"""The simulated co-worker: a person's hand (a mocap body) that takes, pours, places and uncaps objects.

The hand is added to the scene's MjSpec before compiling (:func:`add_coworker_hand`): a mocap body
that collides with nothing, and one inactive weld per object it may hold. Grasping switches the
object's weld on at the current relative pose, so nothing jumps; releasing switches it off. The
hand follows minimum-jerk paths; the supervisor sees what it does only through perception.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from types import MappingProxyType

import mujoco
import numpy as np

from ktdsl.errors import RobotError
from ktdsl.robot.people.demo_script import WORLD, DemoScript, Hand, Pause, Say
from ktdsl.robot.people.min_jerk import MinJerkSegment, quat_conj, quat_exp, quat_mul, rotate
from ktdsl.robot.people.person import PoseLookup, Utterance, body_pose_lookup
from ktdsl.robot.sim.scene import scene_objects, weld_riders

HAND_BODY = "coworker_hand"
GRASP_PREFIX = "coworker_grasp:"
"""Weld ``coworker_grasp:<body>`` holds ``<body>`` in the hand."""
REST = (1.05, 0.45, 1.05)
"""Where the person's hand waits: across the table from the arm, to its left (world, m)."""


def add_coworker_hand(spec: mujoco.MjSpec, holdable: Sequence[str], rest: Sequence[float] = REST) -> None:
    """Add the co-worker's mocap hand and one inactive grasp weld per body in ``holdable`` to ``spec``."""
    hand = spec.worldbody.add_body(name=HAND_BODY, pos=list(rest), mocap=True)
    # A ghost hand: it moves objects through welds only, so it never knocks anything over by accident.
    hand.add_geom(
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        size=[0.025, 0.045, 0],
        pos=[0, 0, 0.075],
        rgba=[0.93, 0.76, 0.62, 0.8],
        contype=0,
        conaffinity=0,
    )
    for name in holdable:
        if spec.body(name) is None:
            raise RobotError(f"the co-worker cannot hold {name!r}: the scene has no such body")
        spec.add_equality(
            type=mujoco.mjtEq.mjEQ_WELD,
            name=GRASP_PREFIX + name,
            name1=HAND_BODY,
            name2=name,
            objtype=mujoco.mjtObj.mjOBJ_BODY,
            active=False,
        )


def with_coworker_hand(spec: mujoco.MjSpec) -> None:
    """Add the co-worker's hand, able to hold every object and its cap (as ``build_world(edit=...)``)."""
    objects = scene_objects(spec)
    add_coworker_hand(spec, (*objects, *weld_riders(spec, objects)))


DEFAULT_DURATIONS: Mapping[str, float] = MappingProxyType(
    {"take": 3.0, "move": 2.0, "pour": 9.0, "place": 3.5, "uncap": 4.5}
)
"""Sim s of each hand action (``HAND_ACTIONS``) whose step gives none, before the seeded ±10 % variability."""


# How the person pours: the mouth pivots over the target, as the SPEC's verified pour does.
POUR_TILT_DEG = 130.0
"""At least 115° empties a bottle; 130° is safe."""
POUR_MOUTH_ABOVE_RIM = 0.07
"""m: 5–10 cm keeps the stream inside the cup."""
POUR_MOUTH_BACK = 0.03
"""m the mouth stays on the pourer's side of the cup's axis: particles leave it sliding forward."""
POUR_HOLD = 2.5
"""s at full tilt."""


class _Leg:
    """One piece of a hand action: a minimum-jerk path of a point held at ``offset`` from the hand, or an event."""

    def __init__(
        self,
        duration: float,
        segment: MinJerkSegment | None = None,
        offset: np.ndarray | None = None,
        event: Callable[[], None] | None = None,
    ):
        self.duration, self.segment, self.event = duration, segment, event
        self.offset = np.zeros(3) if offset is None else offset


class SimulatedCoworker:
    """Plays the ``hand``, ``say`` and ``pause`` steps of a scenario; call :meth:`step` before each ``mj_step``.

    Without a ``script`` the hand only does what :meth:`perform` asks (the teacher's ``hand`` steps).
    The hand may hold what :func:`add_coworker_hand` gave it a weld for (the scene's objects and
    their caps); a ``hand`` step on anything else is rejected with the valid names. ``cap_drop`` is
    where a removed cap is put down (world, m; on the table near the person).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        script: DemoScript | None = None,
        *,
        seed: int,
        pose_of: PoseLookup | None = None,
        durations: Mapping[str, float] = DEFAULT_DURATIONS,
        cap_drop: Sequence[float] = (0.95, 0.5, 0.765),
    ):
        script = script if script is not None else DemoScript("<none>", ())
        self.model, self.data, self.script = model, data, script
        hand = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, HAND_BODY)
        if hand < 0 or model.body_mocapid[hand] < 0:
            raise RobotError(f"the scene has no co-worker hand; build it with add_coworker_hand (body {HAND_BODY!r})")
        self.hand_body, self.mocap = hand, int(model.body_mocapid[hand])
        self.welds = {
            model.equality(i).name[len(GRASP_PREFIX) :]: i
            for i in range(model.neq)
            if model.equality(i).name.startswith(GRASP_PREFIX)
        }
        script.check_kinds((Hand, Say, Pause), "co-worker")
        script.check_objects(set(self.welds) | {WORLD})
        self.pose_of = pose_of if pose_of is not None else body_pose_lookup(model, data)
        self.durations = durations
        self.cap_drop = np.asarray(cap_drop, dtype=float)
        self.rng = np.random.default_rng(seed)
        self.rest = data.mocap_pos[self.mocap].copy(), data.mocap_quat[self.mocap].copy()
        self.holding: str | None = None
        self.taken_from: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self.utterances: list[Utterance] = []
        self._t0: float | None = None
        self._next = 0
        self._legs: list[_Leg] = []
        self._leg_start = 0.0
        self._busy_until = 0.0

    @property
    def done(self) -> bool:
        """Every step has been carried out."""
        return self._t0 is not None and self._next >= len(self.script.steps) and not self._legs

    @property
    def busy(self) -> bool:
        """The hand is in the middle of an action."""
        return bool(self._legs)

    def perform(self, action: Hand) -> None:
        """Start ``action`` now, outside the script (the teacher hands over a demo's ``hand`` steps)."""
        if self._legs:
            raise RobotError("the co-worker's hand is busy; wait until it is not")
        if self._t0 is None:
            self._t0 = self.data.time
        for name in (action.obj, action.target):
            if name is not None and name != WORLD and name not in self.welds:
                raise RobotError(f"the co-worker cannot reach {name!r}; it can hold: {', '.join(sorted(self.welds))}")
        self._leg_start = self.data.time
        self._legs = self._plan(action)

    def step(self) -> list[Utterance]:
        """Move the hand for this control step; return what the person said since the last call."""
        d = self.data
        if self._t0 is None:
            self._t0 = d.time
            self._leg_start = d.time
        said: list[Utterance] = []
        while True:
            self._advance_legs()
            if self._legs or self._next >= len(self.script.steps):
                break
            step = self.script.steps[self._next]
            start = max(self._busy_until, self._t0 + step.at if step.at is not None else -np.inf)
            if d.time < start - 1e-12:
                break
            self._next += 1
            a = step.action
            if isinstance(a, Say):
                said.append(Utterance(start, a.text))
                self._busy_until = start  # the steps after an `at` say start from it, not from before it
            elif isinstance(a, Pause):
                self._busy_until = start + a.duration * self._scale()
            else:
                assert isinstance(a, Hand)
                self._leg_start = start
                self._legs = self._plan(a)
        self._drive()
        self.utterances.extend(said)
        return said

    def _advance_legs(self) -> None:
        t = self.data.time
        while self._legs and t >= self._leg_start + self._legs[0].duration - 1e-12:
            leg = self._legs.pop(0)
            if leg.segment is not None:
                self._set_hand(leg.segment, leg.offset, leg.duration)
            if leg.event is not None:
                leg.event()
            self._leg_start += leg.duration
            self._busy_until = self._leg_start

    def _drive(self) -> None:
        if self._legs and self._legs[0].segment is not None:
            leg = self._legs[0]
            self._set_hand(leg.segment, leg.offset, self.data.time - self._leg_start)

    def _set_hand(self, segment: MinJerkSegment, offset: np.ndarray, t: float) -> None:
        s = segment.sample(t)
        self.data.mocap_pos[self.mocap] = s.position + rotate(s.quat, offset)
        self.data.mocap_quat[self.mocap] = s.quat

    def _scale(self) -> float:
        return 1.0 + self.rng.uniform(-0.1, 0.1)

    def _hand_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self.data.mocap_pos[self.mocap].copy(), self.data.mocap_quat[self.mocap].copy()

    def _moves(self, waypoints: list[tuple[np.ndarray, np.ndarray, float]]) -> list[_Leg]:
        """Straight minimum-jerk legs through hand poses ``(position (3,), quat (4,), duration s)``."""
        legs, (p, q) = [], self._hand_pose()
        for p1, q1, duration in waypoints:
            legs.append(_Leg(duration, MinJerkSegment(p, q, p1, q1, duration)))
            p, q = p1, q1
        return legs

    def _plan(self, a: Hand) -> list[_Leg]:
        """Resolve a hand action into legs, from the poses perceived now."""
        total = (a.duration if a.duration is not None else self.durations[a.action]) * self._scale()
        if a.action == "move":
            base = np.zeros(3) if a.target == WORLD else self.pose_of(a.target)[0]
            return self._moves([(base + np.asarray(a.offset), self._hand_pose()[1], total)])
        assert a.obj is not None
        if a.action == "take":
            return self._take(a.obj, total)
        if a.action == "place":
            return self._place(a.obj, total)
        if a.action == "pour":
            assert a.target is not None
            return self._pour(a.obj, a.target, total)
        return self._uncap(a.obj, total)

    def _grip_point(self, name: str) -> np.ndarray:
        """Where the hand closes on ``name``: its ``NAME_grasp`` site if it has one, else its origin."""
        site = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, f"{name}_grasp")
        if site >= 0:
            return self.data.site_xpos[site].copy()
        return self.pose_of(name)[0]

    def _take(self, obj: str, total: float) -> list[_Leg]:
        self._require_free(obj)
        grip = self._grip_point(obj)
        upright = self.rest[1]
        toward_person = _horizontal_unit(self.rest[0] - grip)
        above = grip + np.array([0.0, 0.0, 0.12])
        lifted = grip + np.array([0.0, 0.0, 0.15]) + 0.12 * toward_person
        legs = self._moves([(above, upright, 0.45 * total), (grip, upright, 0.2 * total)])
        legs.append(_Leg(0.0, event=lambda: self._grasp(obj)))
        legs.append(_Leg(0.35 * total, MinJerkSegment(grip, upright, lifted, upright, 0.35 * total)))
        return legs

    def _place(self, obj: str, total: float) -> list[_Leg]:
        if self.holding != obj:
            raise RobotError(f"the co-worker cannot place {obj!r}: it holds {self.holding or 'nothing'}")
        hand_at_take = self.taken_from[obj]
        above = hand_at_take[0] + np.array([0.0, 0.0, 0.06])
        legs = self._moves([(above, hand_at_take[1], 0.5 * total), (hand_at_take[0], hand_at_take[1], 0.2 * total)])
        legs.append(_Leg(0.0, event=lambda: self._release(obj)))
        legs.extend(self._retreat(above, hand_at_take[1], 0.3 * total))
        return legs

    def _retreat(self, start: np.ndarray, quat: np.ndarray, duration: float) -> list[_Leg]:
        rest_p, rest_q = self.rest
        return [_Leg(duration, MinJerkSegment(start, quat, rest_p, rest_q, duration))]

    def _pour(self, obj: str, target: str, total: float) -> list[_Leg]:
        if self.holding != obj:
            raise RobotError(f"the co-worker cannot pour {obj!r}: it holds {self.holding or 'nothing'}")
        hand_p, hand_q = self._hand_pose()
        mouth = self._mouth(obj)
        # The hand holds the mouth at a fixed offset: the mouth is the point these legs steer.
        mouth_to_hand = rotate(quat_conj(hand_q), hand_p - mouth)
        rim = self._rim(target)
        toward_person = _horizontal_unit(self.rest[0] - rim)
        pre = rim + np.array([0.0, 0.0, 0.16]) + 0.10 * toward_person
        over = rim + np.array([0.0, 0.0, POUR_MOUTH_ABOVE_RIM]) + POUR_MOUTH_BACK * toward_person
        axis = np.cross([0.0, 0.0, 1.0], -toward_person)
        tilted = quat_mul(quat_exp(np.radians(POUR_TILT_DEG) * axis), hand_q)
        hold = min(POUR_HOLD, 0.4 * total)
        approach, tilt = 0.3 * (total - hold), 0.4 * (total - hold)
        back = total - hold - approach - tilt
        return [
            _Leg(approach, MinJerkSegment(mouth, hand_q, pre, hand_q, approach), mouth_to_hand),
            _Leg(tilt, MinJerkSegment(pre, hand_q, over, tilted, tilt), mouth_to_hand),
            _Leg(hold, MinJerkSegment(over, tilted, over, tilted, hold), mouth_to_hand),
            _Leg(back, MinJerkSegment(over, tilted, pre, hand_q, back), mouth_to_hand),
        ]

    def _uncap(self, obj: str, total: float) -> list[_Leg]:
        self._require_free(obj)
        caps = [
            (i, self.model.body(int(self.model.eq_obj2id[i])).name)
            for i in range(self.model.neq)
            if self.model.eq_type[i] == mujoco.mjtEq.mjEQ_WELD
            and int(self.model.eq_obj1id[i]) == self.model.body(obj).id
            and self.data.eq_active[i]
            and not self.model.equality(i).name.startswith(GRASP_PREFIX)
        ]
        if not caps:
            raise RobotError(f"{obj!r} has no cap on (no active weld from {obj!r} to another body)")
        weld, cap = caps[0]
        if cap not in self.welds:
            raise RobotError(f"the co-worker cannot hold the cap {cap!r}; it can hold: {', '.join(sorted(self.welds))}")
        grip = self._grip_point(cap)
        upright = self.rest[1]
        above = grip + np.array([0.0, 0.0, 0.10])
        drop = self.cap_drop
        legs = self._moves([(above, upright, 0.25 * total), (grip, upright, 0.1 * total)])

        def twist_off() -> None:
            self._grasp(cap)
            self.data.eq_active[weld] = 0

        legs.append(_Leg(0.0, event=twist_off))
        legs.append(_Leg(0.15 * total, MinJerkSegment(grip, upright, above, upright, 0.15 * total)))
        over_drop = drop + np.array([0.0, 0.0, 0.08])
        legs.append(_Leg(0.25 * total, MinJerkSegment(above, upright, over_drop, upright, 0.25 * total)))
        legs.append(_Leg(0.1 * total, MinJerkSegment(over_drop, upright, drop, upright, 0.1 * total)))
        legs.append(_Leg(0.0, event=lambda: self._release(cap)))
        legs.extend(self._retreat(drop, upright, 0.15 * total))
        return legs

    def _mouth(self, obj: str) -> np.ndarray:
        """The opening of ``obj``: its ``NAME_mouth`` site, else the top of its geoms."""
        site = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, f"{obj}_mouth")
        if site >= 0:
            return self.data.site_xpos[site].copy()
        return self._top(obj)

    def _rim(self, target: str) -> np.ndarray:
        """The centre of ``target``'s opening: the top of its ``NAME_inside`` site, else of its geoms."""
        site = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, f"{target}_inside")
        if site >= 0:
            return self.data.site_xpos[site] + np.array([0.0, 0.0, float(self.model.site_size[site][1])])
        return self._top(target)

    def _top(self, name: str) -> np.ndarray:
        """The point above ``name``'s origin level with the top of its geoms (taken upright)."""
        body = self.model.body(name).id
        position = self.pose_of(name)[0]
        tops = [
            self.data.geom_xpos[g][2] + _half_height(self.model, g)
            for g in range(self.model.ngeom)
            if self.model.geom_bodyid[g] == body
        ]
        return np.array([position[0], position[1], max(tops, default=position[2])])

    def _require_free(self, obj: str) -> None:
        if self.holding is not None:
            raise RobotError(f"the co-worker's hand holds {self.holding!r}; place it before taking {obj!r}")

    def _grasp(self, name: str) -> None:
        """Weld ``name`` to the hand where it is now, so it does not jump."""
        m, d = self.model, self.data
        eq = self.welds[name]
        body = m.body(name).id
        hand_p, hand_q = d.xpos[self.hand_body], d.xquat[self.hand_body]
        inv = quat_conj(hand_q)
        # MuJoCo's weld: anchor on body2 (data[0:3]), body2's origin in body1's frame (data[3:6]), q1⁻¹q2 (data[6:10]).
        m.eq_data[eq, 0:3] = 0.0
        m.eq_data[eq, 3:6] = rotate(inv, d.xpos[body] - hand_p)
        m.eq_data[eq, 6:10] = quat_mul(inv, d.xquat[body])
        m.eq_data[eq, 10] = 1.0
        d.eq_active[eq] = 1
        self.holding = name
        self.taken_from[name] = (d.mocap_pos[self.mocap].copy(), d.mocap_quat[self.mocap].copy())

    def _release(self, name: str) -> None:
        self.data.eq_active[self.welds[name]] = 0
        self.holding = None


def _half_height(model: mujoco.MjModel, geom: int) -> float:
    """Half the vertical extent of an upright primitive geom (cylinders and boxes: size[1] / size[2])."""
    kind, size = model.geom_type[geom], model.geom_size[geom]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return float(size[2])
    if kind in (mujoco.mjtGeom.mjGEOM_CYLINDER, mujoco.mjtGeom.mjGEOM_CAPSULE):
        return float(size[1])
    return float(size[0])


def _horizontal_unit(v: np.ndarray) -> np.ndarray:
    h = np.array([v[0], v[1], 0.0])
    n = float(np.linalg.norm(h))
    return h / n if n > 1e-9 else np.array([1.0, 0.0, 0.0])
