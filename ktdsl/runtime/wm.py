"""Working memory: the tree of allocated behaviours under ``alive``, and its vectorized update.

Each node's per-tick quantities (σ, λ, μ, e, releaser, post-condition, enabled) live in numpy
arrays indexed by the node's id, its allocation order. The tree itself (:class:`WMNode`) is
plain Python and changes only when ``alive`` allocates or deallocates, so a tick costs a few
dozen array operations whatever the number of behaviours.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from enum import Enum

import numpy as np

from ktdsl.grammar.model import And, Atom, Compound, Condition, Const, Primitive, StateVar, Term
from ktdsl.runtime.attention import Monitoring
from ktdsl.runtime.conditions import Compiled, compile_condition
from ktdsl.runtime.ltm import LTM, Expansion, NodeKind
from ktdsl.runtime.state import StateVariables
from ktdsl.runtime.terms import target, term_text, unify


class Status(Enum):
    """The state of a WM node, as the dump shows it."""

    DISABLED = "disabled"
    """Its releaser, or an ancestor's, does not hold (red oval in the paper's figures)."""
    ENABLED = "enabled"
    """Releasers hold up to the root and the post-condition does not: it may run or compete (green)."""
    RUNNING = "running"
    """A concrete behaviour holding a resource: dispatched to the robot, or an open task being taught."""
    ACCOMPLISHED = "accomplished"
    """Its post-condition has held once; accomplishment is kept even if the condition later fails (blue)."""
    WAITING_FOR_TEACHING = "waiting_for_teaching"
    """An open task won the arm at execution: the robot asked for a demonstration and waits."""
    ASSIGNED_TO_HUMAN = "assigned_to_human"
    """The person carries it out (a ``human`` task or an ``assign`` effect); the robot never runs inside it."""


class Resource(Enum):
    """Exclusive control variables that concrete behaviours compete for (Eq. 2)."""

    ARM = 0
    """Arm motion: FOA and NOA segments, and open tasks (which need the arm to be taught)."""
    GRIPPER = 1
    """Gripper commands. A gripper segment that wins the gripper also keeps the arm still."""


_NO_RESOURCE = -1


class WMNode:
    """One allocated behaviour b = (m_b, q_b, p_b, x_b, μ_b); μ_b and status live in the WM arrays."""

    __slots__ = ("id", "instance", "text", "kind", "releaser", "post", "releaser_model", "post_model", "parent",
                 "children", "target", "resource", "primitive", "taught", "effect")

    def __init__(self, id: int, expansion: Expansion, releaser: Condition, state: StateVariables,
                 parent: WMNode | None, resource: Resource | None) -> None:
        self.id = id
        self.releaser_model = releaser
        self.post_model = expansion.post
        self.instance: Term = expansion.instance
        self.text = term_text(expansion.instance)
        self.kind = expansion.kind
        self.releaser: Compiled = compile_condition(releaser, state)
        self.post: Compiled = compile_condition(expansion.post, state)
        self.parent = parent
        self.children: list[WMNode] = []
        self.target = target(expansion.instance)
        self.resource = resource
        self.primitive: Primitive | None = expansion.primitive
        self.taught = False
        """True once Algorithm 1 gave this open task a segment in this WM (it shows as running)."""
        effect = finishing_effect(expansion)
        self.effect: Compiled | None = None if effect is None else compile_condition(effect, state)
        """For a learned subtask whose post is ``effect & last.done``: its effect, after which it is finishing."""

    @property
    def concrete(self) -> bool:
        return self.kind is not NodeKind.ABSTRACT

    def __repr__(self) -> str:
        return f"WMNode({self.id}, {self.text})"


def finishing_effect(expansion: Expansion) -> Condition | None:
    """The effect part of a learned post ``effect & seg.done`` whose ``seg`` is the schema's last child.

    Teaching writes such a post when the hand kept moving after the subtask's effect held (withdrawing
    after a release): once the effect holds the subtask is *finishing*, it stays enabled though its
    releaser may no longer hold (the release cleared ``Obj.taken``), and its parent waits for it.
    """
    post = expansion.post
    if expansion.kind is not NodeKind.ABSTRACT or not isinstance(post, And) or not expansion.children:
        return None
    last = post.operands[-1]
    child = expansion.children[-1].behaviour
    if not (isinstance(last, StateVar) and last.attribute == "done" and isinstance(last.subject, Atom)
            and isinstance(child, Compound) and child.functor == last.subject.name):
        return None
    rest = post.operands[:-1]
    return rest[0] if len(rest) == 1 else And(operands=rest)


# Per-node arrays, shape (capacity,), indexed by node id; only the first len(nodes) entries are meaningful.
# obs_* are the releaser and post-condition as last read at the node's monitoring time.
_ARRAYS: dict[str, type] = {
    "parent": np.int64, "depth": np.int64, "target": np.int64, "rel_slot": np.int64, "rel_neg": bool,
    "post_slot": np.int64, "post_neg": bool, "alive": bool, "accomplished": bool, "assigned": bool,
    "concrete": bool, "resource": np.int64, "cued": float, "next_check": float, "obs_rel": bool,
    "obs_post": bool, "weight": float, "mu": float, "lam": float, "e": float, "enabled": bool,
}


def _holds(condition: Compiled | None, values: np.ndarray) -> bool:
    if condition is None:
        return False
    if condition.evaluate is not None:
        return bool(condition.evaluate(values))
    return bool(values[condition.slot] ^ condition.negated)


class WorkingMemory:
    """The rooted tree T = (r, B, E) with ``alive`` as r, plus the ``alive`` process that maintains it."""

    def __init__(self, ltm: LTM, state: StateVariables) -> None:
        self.ltm = ltm
        self.state = state
        self.monitoring = Monitoring.from_params(ltm.params)
        self.k = ltm.params.magnitude_increment
        self.cue_gain = ltm.params.cue_gain
        self.nodes: list[WMNode] = []
        self._n = 0
        self._capacity = 64
        for name, dtype in _ARRAYS.items():
            setattr(self, name, np.zeros(self._capacity, dtype=dtype))
        self._objects: dict[str, int] = {"world": 0}
        self._dist = np.zeros(1)
        self._complex: list[WMNode] = []
        self._finishing: list[WMNode] = []
        self.humans: list[WMNode] = []
        """Every ``human`` node ever allocated, in allocation order (check ``alive`` before use)."""
        self._levels: list[tuple[np.ndarray, np.ndarray]] = []
        """Alive node ids by depth from 1 down, each with their parents' ids."""
        self._levels_dirty = True
        self.winners: dict[Resource, WMNode | None] = {r: None for r in Resource}
        self.root = self._new_node(Expansion(NodeKind.ABSTRACT, Atom(name="alive"), (), Const(value=False)),
                                   Const(value=True), None)
        self.task = self.allocate(ltm.task, Const(value=True), self.root)

    def _grow(self) -> None:
        self._capacity *= 2
        for name in _ARRAYS:
            old = getattr(self, name)
            new = np.zeros(self._capacity, dtype=old.dtype)
            new[: self._n] = old[: self._n]
            setattr(self, name, new)

    def _object_slot(self, name: str) -> int:
        slot = self._objects.get(name)
        if slot is None:
            slot = self._objects[name] = len(self._objects)
            self._dist = np.zeros(len(self._objects))
        return slot

    def _new_node(self, expansion: Expansion, releaser: Condition, parent: WMNode | None,
                  weight: float = 1.0) -> WMNode:
        if self._n == self._capacity:
            self._grow()
        if expansion.kind is NodeKind.SEGMENT:
            gripper = expansion.primitive is not None and expansion.primitive.motion == "gripper"
            resource: Resource | None = Resource.GRIPPER if gripper else Resource.ARM
        elif expansion.kind is NodeKind.OPEN:
            resource = Resource.ARM
        else:
            resource = None
        node = WMNode(self._n, expansion, releaser, self.state, parent, resource)
        i = node.id
        self.nodes.append(node)
        self._n += 1
        self.parent[i] = parent.id if parent else 0
        self.depth[i] = self.depth[parent.id] + 1 if parent else 0
        self.target[i] = self._object_slot(node.target)
        self.rel_slot[i], self.rel_neg[i] = node.releaser.slot, node.releaser.negated
        self.post_slot[i], self.post_neg[i] = node.post.slot, node.post.negated
        self.alive[i] = True
        self.assigned[i] = bool(parent and self.assigned[parent.id]) or node.kind is NodeKind.HUMAN
        self.concrete[i] = node.concrete
        self.resource[i] = resource.value if resource else _NO_RESOURCE
        self.mu[i] = self.e[i] = 1.0
        self.weight[i] = weight
        self.lam[i] = self.monitoring.lambda_max
        if node.kind is NodeKind.HUMAN:
            self.humans.append(node)
        if node.releaser.evaluate or node.post.evaluate:
            self._complex.append(node)
        if node.effect is not None:
            self._finishing.append(node)
        if parent:
            parent.children.append(node)
        self._levels_dirty = True
        return node

    def allocate(self, behaviour: Term, releaser: Condition, parent: WMNode, weight: float = 1.0) -> WMNode:
        """``alive``: retrieve ``behaviour``'s schema from the LTM, allocate it, expand it recursively (Fig. 2)."""
        expansion = self.ltm.resolve(behaviour)
        node = self._new_node(expansion, releaser, parent, weight)
        for child in expansion.children:
            self.allocate(child.behaviour, child.releaser, node, child.weight)
        return node

    def add_segment(self, subtask: WMNode, segment: Term, releaser: Condition, primitive: Primitive) -> WMNode:
        """Algorithm 1, line 10: allocate ``segment`` as a new child of the open ``subtask``."""
        expansion = Expansion(NodeKind.SEGMENT, segment, (), self.ltm.resolve(segment).post, primitive)
        subtask.taught = True
        return self._new_node(expansion, releaser, subtask)

    def __iter__(self) -> Iterator[WMNode]:
        """Allocated nodes, depth first in allocation order, root first."""
        stack = [self.root]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(node.children))

    def __len__(self) -> int:
        return sum(1 for _ in self)

    def find(self, text: str) -> WMNode:
        """The allocated node whose instance reads ``text``, e.g. ``take(water)``."""
        for node in self:
            if node.text == text:
                return node
        raise KeyError(f"no WM node {text!r}; allocated: {', '.join(n.text for n in self)}")

    def _deallocate_children(self, node: WMNode) -> None:
        for child in node.children:
            self.alive[child.id] = False
            self._deallocate_children(child)
        node.children = []
        self._levels_dirty = True

    def prune(self) -> None:
        """Deallocate the subtrees of every accomplished node (after teaching)."""
        for node in list(self):
            if self.accomplished[node.id] and node.children:
                self._deallocate_children(node)

    def _rebuild_levels(self) -> None:
        n = self._n
        ids = np.flatnonzero(self.alive[:n])
        depths = self.depth[ids]
        levels = [ids[depths == d] for d in range(1, int(depths.max(initial=0)) + 1)]
        self._levels = [(level, self.parent[level]) for level in levels]
        self._levels_dirty = False

    def update(self, now: float, distances: Mapping[str, float], force: bool = False,
               deallocate: bool = True) -> list[WMNode]:
        """One tick: distances in; λ, μ, e, releasers, post-conditions, accomplishment; conflict winners.

        Concrete behaviours re-read their releaser and post-condition only when due, every 1/e
        seconds (their monitoring frequency); ``force`` makes every node due. Returns the nodes
        accomplished in this tick; their subtrees are deallocated unless ``deallocate`` is False
        (during teaching the tree is the record of the demonstration, as in Fig. 7; see :meth:`prune`).
        """
        n = self._n
        r_max = self.monitoring.r_max
        for name, slot in self._objects.items():
            self._dist[slot] = 0.0 if slot == 0 else distances.get(name, r_max)
        lam = self.lam[:n] = self.monitoring.periods(self._dist[self.target[:n]])
        values = self.state.values
        rel = values[self.rel_slot[:n]] ^ self.rel_neg[:n]
        post = values[self.post_slot[:n]] ^ self.post_neg[:n]
        for node in self._complex:
            if node.releaser.evaluate:
                rel[node.id] = node.releaser.evaluate(values)
            if node.post.evaluate:
                post[node.id] = node.post.evaluate(values)
        due = np.ones(n, dtype=bool) if force else (~self.concrete[:n]) | (self.next_check[:n] <= now)
        np.copyto(self.obs_rel[:n], rel, where=due)
        np.copyto(self.obs_post[:n], post, where=due)
        alive = self.alive[:n]
        finishing = np.zeros(n, dtype=bool)
        waiting = np.zeros(n, dtype=bool)
        for node in self._finishing:
            i = node.id
            if alive[i] and not self.accomplished[i] and not self.assigned[i] and _holds(node.effect, values):
                finishing[i] = True
                ancestor = node.parent
                while ancestor is not None:
                    waiting[ancestor.id] = True
                    ancestor = ancestor.parent
        newly = np.flatnonzero(alive & ~self.accomplished[:n] & self.obs_post[:n] & ~waiting)
        done: list[WMNode] = []
        if newly.size:
            self.accomplished[newly] = True
            self.cued[newly] = 0.0
            done = [self.nodes[i] for i in newly]
            if deallocate:
                for node in done:
                    self._deallocate_children(node)
        if self._levels_dirty:
            self._rebuild_levels()
        acc = self.accomplished[:n] & alive
        acc[0] = False
        boost = self.k * np.bincount(self.parent[:n][acc], minlength=n)
        gate = (self.obs_rel[:n] | finishing) & ~self.accomplished[:n]
        mu, enabled = self.mu, self.enabled
        mu[0], enabled[0] = 1.0, True
        # The whole-array parts are made above, so each level costs a few gathers. The weight scales
        # only the top-down part, so a cue adds the same to a heavy child as to a light one.
        weight = self.weight
        for level, p in self._levels:
            mu[level] = weight[level] * (mu[p] + boost[p]) + self.cued[level]
            enabled[level] = enabled[p] & gate[level]
        e = self.e[:n] = mu[:n] / lam
        self.next_check[:n] = np.where(due, now + 1.0 / e, self.next_check[:n])
        self._arbitrate(n)
        return done

    def _arbitrate(self, n: int) -> None:
        """Eq. 2 per resource; ``argmax`` returns the first maximum, so ties go to the earliest allocated."""
        free = self.enabled[:n] & self.alive[:n] & self.concrete[:n] & ~self.assigned[:n]
        for res in Resource:
            mask = free & (self.resource[:n] == res.value)
            if mask.any():
                self.winners[res] = self.nodes[int(np.where(mask, self.e[:n], -np.inf).argmax())]
            else:
                self.winners[res] = None
        if self.winners[Resource.GRIPPER] is not None:
            # A grasp or release needs the arm still; without this the arm could leave with an open hand.
            self.winners[Resource.ARM] = None

    def open_candidates(self) -> list[WMNode]:
        """Algorithm 1's O: enabled, unaccomplished open tasks not assigned to the person, by allocation order."""
        return [node for node in self if node.kind is NodeKind.OPEN and self.enabled[node.id]
                and not self.assigned[node.id]]

    def status(self, node: WMNode, running: frozenset[int] = frozenset(),
               waiting: frozenset[int] = frozenset()) -> Status:
        """The node's status; ``running`` and ``waiting`` are the ids the supervisor has dispatched or asked about."""
        i = node.id
        if self.accomplished[i]:
            return Status.ACCOMPLISHED
        if self.assigned[i]:
            return Status.ASSIGNED_TO_HUMAN
        if i in waiting:
            return Status.WAITING_FOR_TEACHING
        if self.enabled[i] and (i in running or node.taught):
            return Status.RUNNING
        return Status.ENABLED if self.enabled[i] else Status.DISABLED

    def magnitude(self, node: WMNode) -> float:
        return float(self.mu[node.id])

    def emphasis(self, node: WMNode) -> float:
        return float(self.e[node.id])

    def assign(self, behaviour: Term) -> list[WMNode]:
        """Hand every allocated node unifying with ``behaviour`` (and its subtree) to the person."""
        hits = [node for node in self if node is not self.root and unify(node.instance, behaviour) is not None]
        for node in hits:
            self._mark_assigned(node)
        return hits

    def _mark_assigned(self, node: WMNode) -> None:
        self.assigned[node.id] = True
        for child in node.children:
            self._mark_assigned(child)

    def cue(self, obj: str) -> list[WMNode]:
        """Object cueing: raise μ of the unaccomplished nodes targeting ``obj`` by ``cue_gain``."""
        hits = [node for node in self if node.target == obj and not self.accomplished[node.id]]
        for node in hits:
            self.cued[node.id] += self.cue_gain
        return hits

    def objects(self) -> list[str]:
        """Targets of allocated nodes, ``world`` excluded, in first-seen order."""
        return [name for name in self._objects if name != "world"]

    def restart(self, subtask: WMNode) -> list[WMNode]:
        """For ``repeat``: un-accomplish ``subtask``'s segments and clear their ``.done``; returns them."""
        segments = [c for c in subtask.children if c.kind is NodeKind.SEGMENT]
        for seg in segments:
            self.accomplished[seg.id] = False
            self.obs_post[seg.id] = False
            self.next_check[seg.id] = 0.0
            self.state.clear(seg.post.text)
        return segments

    def post_holds(self, node: WMNode) -> bool:
        """Whether ``node``'s post-condition holds on the state variables now (not as last monitored)."""
        return _holds(node.post, self.state.values)

    def effect_holds(self, node: WMNode) -> bool:
        """Whether a learned subtask's effect (its post without the last segment's ``.done``) holds now."""
        return _holds(node.effect, self.state.values)

    def reallocate(self, subtask: WMNode) -> None:
        """A subtask whose effect was undone (the object it took was dropped): expand it afresh from the LTM.

        Accomplishment is otherwise kept for good (Sect. 3.2); here the world took it back, so the subtask
        is un-accomplished, its segments allocated anew with their ``.done`` cleared, and it runs again.
        """
        self._deallocate_children(subtask)
        i = subtask.id
        self.accomplished[i] = False
        self.obs_post[i] = False
        self.next_check[i] = 0.0
        for child in self.ltm.resolve(subtask.instance).children:
            self.allocate(child.behaviour, child.releaser, subtask, child.weight)
        stack = list(subtask.children)
        while stack:
            node = stack.pop()
            if node.kind is NodeKind.SEGMENT:
                self.state.clear(node.post.text)
            stack.extend(node.children)

    def segment_completed(self, node: WMNode) -> None:
        """Re-read, at the next update, ``node`` and the behaviours chained to it by their releaser.

        Other changes wait for each behaviour's own monitoring period; a chain is one motion
        sequence, so its next segment should not idle for up to λ_max after the previous one ends.
        """
        n = self._n
        self.next_check[node.id] = -np.inf
        readers = self.rel_slot[:n] == node.post.slot
        readers |= np.isin(np.arange(n), [c.id for c in self._complex if c.releaser.evaluate])
        self.next_check[:n][readers] = -np.inf
