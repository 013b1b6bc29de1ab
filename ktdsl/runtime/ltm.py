"""Long-term memory: the behaviour repertoire, queried by unification, updated by teaching."""

from __future__ import annotations

import re
from collections.abc import Iterable
from enum import Enum
from typing import NamedTuple

from ktdsl.errors import KtError
from ktdsl.grammar.model import (
    Atom,
    Child,
    Compound,
    Condition,
    HumanTask,
    OpenTask,
    Primitive,
    Rule,
    Schema,
    Statement,
    StateVar,
    Term,
)
from ktdsl.grammar.params import Params
from ktdsl.grammar.program import Program
from ktdsl.grammar.unify import signature
from ktdsl.runtime.terms import (
    functor,
    is_ground,
    specificity,
    substitute,
    substitute_condition,
    term_text,
    unify,
)

SEGMENT_NAME = re.compile(r"^(foa|noa|grip)(\d+)$")
"""How Algorithm 1 names segments: kind, then a global counter."""


class NodeKind(Enum):
    """What the LTM knows about a behaviour, which decides how a WM node behaves."""

    ABSTRACT = "abstract"
    """Decomposed by a schema into children; never executed itself."""
    OPEN = "open"
    """Concrete but not taught: executing it needs a demonstration."""
    HUMAN = "human"
    """Concrete and carried out by the person; the robot waits for its post-condition."""
    SEGMENT = "segment"
    """Concrete and bound to a learned primitive that the Robot Manager can run."""


class UnknownBehaviourError(KtError):
    """A behaviour is neither a schema, an open or human task, nor a learned segment."""


class ExpandedChild(NamedTuple):
    """One child of an instantiated schema."""

    behaviour: Term
    """The child behaviour with the parent's bindings applied."""
    releaser: Condition
    """Its releaser, with the same bindings."""
    weight: float
    """Its importance weight (1 when the schema gives none)."""


class Expansion(NamedTuple):
    """A behaviour instantiated from the LTM: what ``alive`` needs to allocate its WM node."""

    kind: NodeKind
    """How its WM node behaves: decomposed, taught, done by the person, or executed."""
    instance: Term
    """The behaviour with the bindings of the declaration it resolved to applied."""
    children: tuple[ExpandedChild, ...]
    """The children of an abstract node, in schema order; empty otherwise."""
    post: Condition
    """The post-condition; ``<functor>.done`` for a segment."""
    primitive: Primitive | None = None
    """A segment's learned motion primitive; None for every other kind."""


def segment_done_var(segment: Term) -> StateVar:
    """The post-condition of a segment behaviour: ``foa1.done`` for ``foa1(water)``."""
    return StateVar(subject=Atom(name=functor(segment)), attribute="done")


class LTM:
    """The schemas, open and human tasks, primitives and world rules of a program.

    ``resolve`` picks, among the declarations whose head unifies with a behaviour, the most
    specific: a ground head beats one with variables, then a schema beats an ``open`` or
    ``human`` declaration, then more fixed atoms beat fewer, then the first declared wins.
    """

    def __init__(self, params: Params, task: Term) -> None:
        self.params = params
        self.task = task
        self._decls: list[Schema | OpenTask | HumanTask] = []
        # Declarations by (functor, arity), in declaration order, so a query scans only its candidates.
        self._by_key: dict[tuple[str, int], list[Schema | OpenTask | HumanTask]] = {}
        self._primitives: dict[str, Primitive] = {}
        self.rules: list[Rule] = []
        self._learned_schemas: dict[str, Schema] = {}
        self._learned_primitives: dict[str, Primitive] = {}
        self._counter = 0

    @classmethod
    def from_statements(cls, statements: Iterable[Statement], params: Params, task: Term,
                        learned: Iterable[Schema | Primitive] = ()) -> LTM:
        """The core constructor: keeps schemas, open/human tasks, primitives and rules; ignores the rest.

        ``learned`` are statements already in the file's learned part (also in ``statements``):
        :meth:`learned_statements` returns them too, since write-back replaces the whole part.
        """
        ltm = cls(params, task)
        for st in learned:
            if isinstance(st, Schema):
                ltm._learned_schemas[term_text(st.head)] = st
            else:
                ltm._learned_primitives[term_text(st.head)] = st
        for st in statements:
            if isinstance(st, Schema | OpenTask | HumanTask):
                ltm._declare(st)
            elif isinstance(st, Primitive):
                ltm._primitives[term_text(st.head)] = st
            elif isinstance(st, Rule):
                ltm.rules.append(st)
        ltm._counter = ltm._largest_segment_number()
        return ltm

    @classmethod
    def from_program(cls, program: Program) -> LTM:
        """From a loaded program (prelude rules included); the root file's learned part is kept for write-back."""
        if program.task is None:
            raise KtError(f"{program.root.path}: no 'task' statement, so there is nothing to run or teach "
                          "(a file without one is a library to include)")
        statements = [*program.schemas, *program.open_tasks, *program.human_tasks, *program.primitives,
                      *program.rules]
        learned = [st for st in program.root.statements if isinstance(st, Primitive) or is_learned_schema(st)]
        return cls.from_statements(statements, program.params, program.task, learned)

    def _declare(self, decl: Schema | OpenTask | HumanTask) -> None:
        self._decls.append(decl)
        self._by_key.setdefault(signature(decl.head), []).append(decl)

    def _largest_segment_number(self) -> int:
        names = [functor(p.head) for p in self._primitives.values()]
        for decl in self._decls:
            if isinstance(decl, Schema):
                names.extend(functor(c.behavior) for c in decl.children)
        numbers = [int(m.group(2)) for n in names if (m := SEGMENT_NAME.match(n))]
        return max(numbers, default=0)

    def resolve(self, behaviour: Term) -> Expansion:
        """Instantiate ``behaviour`` from its most specific declaration (see the class docstring)."""
        prim = self._primitives.get(term_text(behaviour))
        if prim is not None:
            return Expansion(NodeKind.SEGMENT, behaviour, (), segment_done_var(behaviour), prim)
        best: tuple[tuple[bool, int, int], Schema | OpenTask | HumanTask, dict[str, Term]] | None = None
        for decl in self._by_key.get(signature(behaviour), ()):
            bindings = unify(decl.head, behaviour)
            if bindings is None:
                continue
            rank = 1 if isinstance(decl, Schema) else 0
            key = (is_ground(decl.head), rank, specificity(decl.head))
            if best is None or key > best[0]:
                best = (key, decl, bindings)
        if best is None:
            raise UnknownBehaviourError(
                f"no schema, open task, human task or primitive for {term_text(behaviour)!r}; "
                f"known heads: {', '.join(sorted({term_text(d.head) for d in self._decls}))}"
            )
        _, decl, bindings = best
        instance = substitute(behaviour, bindings)
        post = substitute_condition(decl.post, bindings)
        if isinstance(decl, Schema):
            children = tuple(
                ExpandedChild(substitute(c.behavior, bindings), substitute_condition(c.releaser, bindings), c.weight)
                for c in decl.children
            )
            return Expansion(NodeKind.ABSTRACT, instance, children, post)
        kind = NodeKind.OPEN if isinstance(decl, OpenTask) else NodeKind.HUMAN
        return Expansion(kind, instance, (), post)

    def next_segment_name(self, prefix: str) -> str:
        """``foa<n>``, ``noa<n>`` or ``grip<n>`` with the next free global number."""
        self._counter += 1
        return f"{prefix}{self._counter}"

    def learn_segment(self, subtask: Term, post: Condition, segment: Term, releaser: Condition,
                      primitive: Primitive) -> None:
        """Algorithm 1, lines 11–12: bind ``segment`` to ``primitive`` and append it to ``subtask``'s schema.

        ``subtask`` is ground, so its learned schema is ground too and beats the ``open`` declaration.
        """
        bound = primitive.model_copy(update={"head": segment})
        self._primitives[term_text(segment)] = bound
        self._learned_primitives[term_text(segment)] = bound
        key = term_text(subtask)
        old = self._learned_schemas.get(key)
        children = (*(old.children if old else ()), Child(behavior=segment, releaser=releaser))
        schema = Schema(head=subtask, children=children, post=post)
        if old is None:
            self._declare(schema)
        else:
            self._decls[self._decls.index(old)] = schema
            same = self._by_key[signature(subtask)]
            same[same.index(old)] = schema
        self._learned_schemas[key] = schema

    def learned_statements(self) -> list[Schema | Primitive]:
        """What this session learned, to write back: schemas in learning order, then primitives by number."""
        def number(p: Primitive) -> int:
            match = SEGMENT_NAME.match(functor(p.head))
            return int(match.group(2)) if match else 0

        return [*self._learned_schemas.values(), *sorted(self._learned_primitives.values(), key=number)]


def is_learned_schema(statement: Statement) -> bool:
    """A ground schema whose children are all segments: what Algorithm 1 writes."""
    return (isinstance(statement, Schema) and is_ground(statement.head) and bool(statement.children)
            and all(SEGMENT_NAME.match(functor(c.behavior)) for c in statement.children))


def segment_head(name: str, argument: str) -> Compound:
    """``foa1(water)`` from ``foa1`` and ``water``."""
    return Compound(functor=name, args=(Atom(name=argument),))
