"""The supervisor: runs ``alive``, the world rules and the modes (teach, execute, wait, stop) each tick."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from ktdsl.grammar.model import And, Condition, Const, Term
from ktdsl.runtime.dump import dump_json_text, dump_text
from ktdsl.runtime.interface import (
    ControlMode,
    Event,
    GripperEvent,
    Percept,
    RobotPort,
    Segment,
    SegmentEnded,
    SegmentKind,
    Speech,
)
from ktdsl.runtime.ltm import LTM, NodeKind, segment_done_var, segment_head
from ktdsl.runtime.rules import START, WorldRules, occurrence, speech_words
from ktdsl.runtime.state import StateVariables
from ktdsl.runtime.terms import condition_text
from ktdsl.runtime.wm import Resource, WMNode, WorkingMemory

GRIPPER_WORDS = frozenset({"open", "close"})
"""Spoken gripper commands: the Robot Manager acts on them and reports a :class:`GripperEvent`."""

_PREFIX = {SegmentKind.FOA: "foa", SegmentKind.NOA: "noa", SegmentKind.GRIPPER: "grip"}


class Mode(Enum):
    """What the supervisor is doing."""

    EXECUTE = "execute"
    """The robot runs the winners of the conflicts (Eq. 2) among enabled learned segments."""
    TEACH = "teach"
    """The person guides the arm; each new segment is attached to a subtask by Algorithm 1."""
    WAITING_FOR_TEACHING = "waiting_for_teaching"
    """An open task won the arm: the robot asked for a demonstration and holds until ``teach``."""
    STOPPED = "stopped"
    """``stop`` was said: the arm holds and nothing is dispatched until ``repeat`` or ``teach``."""
    DONE = "done"
    """The root task is accomplished."""


@dataclass(frozen=True)
class Diagnostic:
    """Something the supervisor could not act on (unknown speech, an unplaceable segment); never an exception."""

    time: float
    message: str


class Supervisor:
    """The attentional executive over one WM; the robot loop calls :meth:`tick` at its own rate."""

    def __init__(self, ltm: LTM, port: RobotPort, mode: Mode = Mode.EXECUTE) -> None:
        self.ltm = ltm
        self.port = port
        self.mode = mode
        self.state = StateVariables()
        self.wm = WorkingMemory(ltm, self.state)
        self.rules = WorldRules(ltm.rules, self.state, self._assign_to_person)
        self.running: dict[Resource, WMNode] = {}
        self.diagnostics: list[Diagnostic] = []
        self.trace: list[str] = []
        """What happened, one line each with the time: dispatches, completions, allocations, effects."""
        self._started = False
        self._handed_over = False
        self._control: ControlMode | None = None
        self._previous_segment: WMNode | None = None
        self._interrupted: WMNode | None = None
        self._waiting: WMNode | None = None
        self._announced: set[int] = set()
        self.unseen: set[str] = set()
        """Objects perception has lost (an occlusion): behaviours aimed at them wait until they are seen again."""
        self.fallen: set[str] = set()
        """Dropped objects lying fallen over: the grasp taught on them upright waits until someone stands them up."""
        self._waiting_for: set[str] = set()
        """Unseen or fallen objects the robot has said it waits for."""
        self._effects: dict[int, Condition] = {}
        """The declared post-condition of each subtask taught in this session, before its segments' ``.done``."""

    def tick(self) -> None:
        """Completions, events in, WM update, then the mode's action; all times from ``port.now()``."""
        now = self.port.now()
        if not self._started:
            self._started = True
            self._set_control(ControlMode.TEACH if self.mode is Mode.TEACH else ControlMode.HOLD)
            self._log(now, self.rules.fire(START))
        # Completions first: the robot may report a completion's consequences (a GripperEvent) in this poll.
        self._collect_completions(now)
        for event in self.port.poll():
            self._handle(event, now)
        # A hand-over changes who does what, so every behaviour is re-read at once, not when next due.
        handed_over, self._handed_over = self._handed_over, False
        for accomplished in self.wm.update(now, self.port.distances(), force=handed_over,
                                           deallocate=self.mode is not Mode.TEACH):
            if accomplished.kind is NodeKind.ABSTRACT:
                self._settle_segments(accomplished.instance)
        self._announce_human_turns(now)
        if self.mode is Mode.WAITING_FOR_TEACHING and self._waiting is not None:
            i = self._waiting.id
            if self.wm.accomplished[i] or self.wm.assigned[i]:
                self._waiting = None
                self.mode = Mode.EXECUTE
        if self.mode not in (Mode.TEACH, Mode.DONE) and self.wm.accomplished[self.wm.task.id]:
            self.mode = Mode.DONE
            self.running.clear()
            self._set_control(ControlMode.HOLD)
            self._say(now, f"Task {self.wm.task.text} accomplished")
        if self.mode is Mode.EXECUTE:
            self._execute(now)

    def _announce_human_turns(self, now: float) -> None:
        """Tell the person once when a ``human`` task of theirs becomes enabled."""
        for node in self.wm.humans:
            if node.id not in self._announced and self.wm.alive[node.id] and self.wm.enabled[node.id]:
                self._announced.add(node.id)
                self._say(now, f"Your turn: {node.text}")

    def _log(self, now: float, lines: list[str]) -> None:
        self.trace.extend(f"{now:.3f} {line}" for line in lines)

    def _say(self, now: float, text: str) -> None:
        self.port.announce(text)
        self._log(now, [f"announce {text!r}"])

    def _diagnose(self, now: float, message: str) -> None:
        self.diagnostics.append(Diagnostic(now, message))
        self._say(now, message)

    def _set_control(self, mode: ControlMode) -> None:
        if mode is not self._control:
            self._control = mode
            self.port.set_mode(mode)

    def _handle(self, event: Event, now: float) -> None:
        if isinstance(event, SegmentEnded):
            if self.mode is Mode.TEACH:
                self._allocate_segment(event.segment, now)
            else:
                self._diagnose(now, f"segment {event.segment.kind.value} ignored: not teaching")
        elif isinstance(event, Speech):
            self._speech(event, now)
        elif isinstance(event, Percept):
            self._percept(event, now)
        elif isinstance(event, GripperEvent):
            occ = occurrence(event)
            if occ is not None:
                self._log(now, self.rules.fire(occ))

    def _percept(self, percept: Percept, now: float) -> None:
        """What perception noticed: the world rules read it; a drop or an occlusion also changes what runs."""
        waits = {"occluded": self.unseen, "fallen": self.fallen}
        ends = {"visible": (self.unseen, "I see {} again"), "upright": (self.fallen, "{} stands again")}
        if percept.predicate in waits:
            waits[percept.predicate].add(percept.subject)
        elif percept.predicate in ends:
            waited_for, answer = ends[percept.predicate]
            waited_for.discard(percept.subject)
            if percept.subject in self._waiting_for:
                self._waiting_for.discard(percept.subject)
                self._say(now, answer.format(percept.subject))
        dropped = percept.predicate == "dropped"
        held = [node for node in self.wm if dropped and node.parent is not None and node is not self.wm.task
                and node.kind is not NodeKind.SEGMENT and self.wm.alive[node.id]
                and self.wm.accomplished[node.id] and self.wm.post_holds(node)]
        occ = occurrence(percept)
        if occ is not None:
            self._log(now, self.rules.fire(occ))
        if not dropped:
            return
        # The world undid what these subtasks did (the bottle they took fell): they run again, and the
        # subtasks after them start over, since what they did with the object is lost with it.
        undone = [node for node in held if not self.wm.post_holds(node) and node.parent is not None
                  and not self.wm.accomplished[node.parent.id]]
        for node in undone:
            self.wm.reallocate(node)
            assert node.parent is not None
            for sibling in node.parent.children:
                if sibling is not node and not self.wm.accomplished[sibling.id]:
                    self.wm.restart(sibling)
        self.running.clear()
        self._handed_over = True  # who does what changed: every behaviour is re-read at once
        again = f": {', '.join(n.text for n in undone)} again" if undone else ""
        self._log(now, [f"dropped {percept.subject}; reallocate " + ", ".join(n.text for n in undone)])
        self._say(now, f"I lost {percept.subject}{again}")

    def _blocked_by(self, node: WMNode) -> str | None:
        """The unseen or fallen object ``node`` aims at, if any: it waits rather than move towards a stale
        pose, or grasp a bottle lying on its side as if it stood."""
        frame = node.primitive.frame if node.primitive is not None and node.primitive.motion != "gripper" else None
        for name in (frame, node.target):
            if name in self.unseen or name in self.fallen:
                return name
        return None

    def _allocate_segment(self, segment: Segment, now: float) -> None:
        """Algorithm 1: the most emphasized enabled open subtask takes ``segment``; WM and LTM updated at once."""
        self.wm.update(now, self.port.distances(), force=True, deallocate=False)
        trailing = self._trailing_subtask(segment)
        candidates = self.wm.open_candidates()
        if trailing is None and not candidates:
            self._diagnose(now, f"no enabled open subtask can take the {segment.kind.value} segment")
            return
        # max() keeps the first of equal keys, so ties go to the earliest allocated subtask.
        winner = trailing if trailing is not None else max(candidates, key=self.wm.emphasis)
        own = [c for c in winner.children if c.kind is NodeKind.SEGMENT]
        releaser: Condition
        if own:
            releaser = own[-1].post_model
        elif segment.kind is SegmentKind.FOA or self._previous_segment is None:
            releaser = Const(value=True)
        else:
            releaser = self._previous_segment.post_model
        argument = segment.primitive.command if segment.kind is SegmentKind.GRIPPER else segment.target
        head = segment_head(self.ltm.next_segment_name(_PREFIX[segment.kind]), str(argument))
        # A taught subtask is done when its effect holds and the motion shown for it is complete, so the
        # robot never leaves a demonstrated motion half done (a lift after a grasp, a withdrawal after a
        # release) and segments chained to its last one can start.
        effect = self._effects.setdefault(winner.id, winner.post_model)
        post = And(operands=(effect, segment_done_var(head)))
        self.ltm.learn_segment(winner.instance, post, head, releaser, segment.primitive)
        node = self.wm.add_segment(winner, head, releaser, self.ltm.resolve(head).primitive)
        self._previous_segment = node
        self._log(now, [f"segment {node.text} -> {winner.text} (e={self.wm.emphasis(winner):.3f})"])
        # The person performed the motion, so the segment is done as soon as it is allocated.
        self.state.set(node.post.text)

    def _assign_to_person(self, behaviour: Term) -> None:
        """A hand-over (``i add water``): the person does ``behaviour``, so the robot's chain skips its segments."""
        self._handed_over = True
        for node in self.wm.assign(behaviour):
            if node.kind is NodeKind.ABSTRACT:
                self._settle_segments(node.instance)

    def _settle_segments(self, subtask: Term) -> None:
        """Count every segment taught for ``subtask`` (accomplished, or handed to the person) as done.

        A subtask that starts near an object is chained to the segment shown before it, often the
        last one of another subtask (the paper's Sect. 4.2). When the person does that other subtask
        (``i add water``), or its effect already holds, its segments never run, and without this the
        chained subtask would wait for them forever.
        """
        for child in self.ltm.resolve(subtask).children:
            expansion = self.ltm.resolve(child.behaviour)
            if expansion.kind is NodeKind.SEGMENT:
                self.state.set(condition_text(expansion.post))
            elif expansion.kind is NodeKind.ABSTRACT:
                self._settle_segments(child.behaviour)

    def _trailing_subtask(self, segment: Segment) -> WMNode | None:
        """The subtask a segment continues after that subtask's post-condition was met, if it does.

        After the gripper lets go of an object the hand still withdraws: near-object segments at the
        object just released (however many the spheres cut the withdrawal into), or any segment when
        no open subtask is enabled, belong to the subtask that took the previous segment, not to
        whichever subtask is enabled next.
        """
        previous = self._previous_segment
        if previous is None or previous.parent is None or segment.kind is SegmentKind.GRIPPER:
            return None
        subtask = previous.parent
        if not self.wm.accomplished[subtask.id]:
            return None
        if segment.kind is SegmentKind.NOA and segment.target == subtask.target and _withdrawing(subtask):
            return subtask
        return subtask if not self.wm.open_candidates() else None

    def _collect_completions(self, now: float) -> None:
        for res, node in list(self.running.items()):
            if self.port.segment_done(node.text):
                del self.running[res]
                self.state.set(node.post.text)
                self.wm.segment_completed(node)
                self._previous_segment = node
                self._log(now, [f"done {node.text}"])

    def _execute(self, now: float) -> None:
        for res in Resource:
            winner = self.wm.winners[res]
            current = self.running.get(res)
            if winner is None:
                if current is not None:
                    del self.running[res]
                    self._log(now, [f"release {current.text}"])
                continue
            if winner.kind is NodeKind.OPEN:
                self.running.clear()
                self.mode = Mode.WAITING_FOR_TEACHING
                self._waiting = winner
                self._set_control(ControlMode.HOLD)
                self._say(now, f"I need help: teach me {winner.text}")
                return
            unseen = self._blocked_by(winner) if self.unseen or self.fallen else None
            if unseen is not None:
                fallen = unseen in self.fallen
                if current is not None:
                    del self.running[res]
                    self._log(now, [f"release {current.text}: {unseen} {'fallen' if fallen else 'unseen'}"])
                if unseen not in self._waiting_for:
                    self._waiting_for.add(unseen)
                    why = "it has fallen over; please stand it up" if fallen else "I cannot see it"
                    self._say(now, f"waiting for {unseen}: {why}")
                continue
            if winner is current:
                continue
            self._set_control(ControlMode.EXECUTE)
            assert winner.primitive is not None
            self.port.dispatch(winner.text, winner.primitive)
            self.running[res] = winner
            self._interrupted = winner.parent
            self._log(now, [f"dispatch {winner.text}" + (f" (pre-empts {current.text})" if current else "")])
        if not self.running:
            self._set_control(ControlMode.HOLD)

    def _speech(self, speech: Speech, now: float) -> None:
        words = speech_words(speech)
        command = words[0] if len(words) == 1 else None
        self._log(now, [f"heard {' '.join(words)!r}"])
        if command == "teach":
            self._enter_teaching(now)
            return
        if command == "done" and self.mode is Mode.TEACH:
            self.mode = Mode.EXECUTE
            self.wm.prune()
            self._set_control(ControlMode.EXECUTE)
            self._say(now, "teaching done")
            return
        if command == "stop":
            self.mode = Mode.STOPPED
            self.running.clear()
            self._say(now, "stopping: holding the arm")
            self._set_control(ControlMode.HOLD)
            return
        if command == "repeat":
            self._repeat(now)
            return
        effects = self.rules.fire(occurrence(speech)) if words else []
        self._log(now, effects)
        if command in GRIPPER_WORDS:
            # The Robot Manager moves the fingers itself on hearing the word; this is the robot's answer.
            self._say(now, f"{'closing' if command == 'close' else 'opening'} the gripper")
            return
        if effects:
            self._say(now, "understood: " + "; ".join(_effect_text(effect) for effect in effects))
            return
        if command is not None and command in {*self.wm.objects(), *self.port.distances()}:
            hits = self.wm.cue(command)
            self._log(now, [f"cue {command}: " + ", ".join(n.text for n in hits)])
            self._say(now, f"attending to {command}")
            return
        if command == "done":
            self._diagnose(now, "'done' ignored: not teaching")
            return
        self._diagnose(now, f"I did not understand {speech.text!r}")

    def _enter_teaching(self, now: float) -> None:
        self.mode = Mode.TEACH
        self.running.clear()
        self._waiting = None
        self._set_control(ControlMode.TEACH)
        self._say(now, "teaching: guide my arm")

    def _repeat(self, now: float) -> None:
        if self._interrupted is None:
            self._diagnose(now, "nothing to repeat")
            return
        subtask = self._interrupted
        if self.wm.effect_holds(subtask):
            # What the subtask is for happened before or during the stop (the fingers closed on the bottle
            # while the arm held): its first segments would reach for the object now in the hand, a goal
            # that moves with the hand. It goes on from its unfinished segments, from where the arm is.
            segments = [c for c in subtask.children
                        if c.kind is NodeKind.SEGMENT and not self.wm.accomplished[c.id]]
        else:
            segments = self.wm.restart(subtask)
        self.running.clear()
        self.mode = Mode.EXECUTE
        self._log(now, [f"repeat {self._interrupted.text}: " + ", ".join(s.text for s in segments)])
        first = f" from {_spoken_name(segments[0])}" if segments else ""
        self._say(now, f"repeating: {self._interrupted.text}{first}")

    def dump_text(self) -> str:
        """The WM like Fig. 5 and 7 (see :func:`ktdsl.runtime.dump.dump_text`)."""
        return dump_text(self.wm, self.running_ids(), self.waiting_ids())

    def dump_json(self) -> str:
        return dump_json_text(self.wm, self.running_ids(), self.waiting_ids())

    def running_ids(self) -> frozenset[int]:
        return frozenset(n.id for n in self.running.values())

    def waiting_ids(self) -> frozenset[int]:
        return frozenset({self._waiting.id}) if self._waiting else frozenset()


def _spoken_name(segment: WMNode) -> str:
    """A segment's name without its argument (``noa5`` for ``noa5(cup)``), as the robot says it."""
    return segment.text.split("(", 1)[0]


def _effect_text(effect: str) -> str:
    """A world rule's effect (``assign add(water)``, ``set water.taken``) as the robot says it."""
    action, _, what = effect.partition(" ")
    if action == "assign":
        return f"you do {what}"
    if action == "set":
        return f"{what} now holds"
    if action == "clear":
        return f"{what} no longer holds"
    return effect


def _withdrawing(subtask: WMNode) -> bool:
    """Whether ``subtask``'s segments end with a release followed only by motions near its object."""
    for child in reversed([c for c in subtask.children if c.kind is NodeKind.SEGMENT]):
        primitive = child.primitive
        if primitive is None:
            return False
        if primitive.command == "open":
            return True
        if primitive.motion != "dmp" or primitive.frame != subtask.target:
            return False
    return False
