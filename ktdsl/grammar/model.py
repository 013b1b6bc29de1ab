"""The validated model of a task file: terms, conditions, statements, and their JSON form.

Positions (``span``) are carried for error messages but never take part in
equality, so ``parse(fmt(parse(s))) == parse(s)`` holds although formatting
moves text around.
"""

from __future__ import annotations

from operator import itemgetter
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field


class Span(tuple):
    """Where a node starts in its file (1-based line and column). Always equal to any other span.

    A tuple rather than a pydantic model or a slotted class: a large file has one per node, and
    validating them was a fifth of the parse time; a tuple is immutable as it is, and the parser builds
    it in C with ``tuple.__new__(Span, (path, line, column, end_line))``. Pydantic only checks the type.
    """

    __slots__ = ()

    def __new__(cls, path: str = "<string>", line: int = 1, column: int = 1, end_line: int | None = None):
        return tuple.__new__(cls, (path, line, column, end_line))

    path: str = property(itemgetter(0))  # type: ignore[assignment]
    line: int = property(itemgetter(1))  # type: ignore[assignment]
    column: int = property(itemgetter(2))  # type: ignore[assignment]
    end_line: int | None = property(itemgetter(3))  # type: ignore[assignment]
    """The line the node ends on, when it came from source (the formatter keeps blank lines with it)."""

    def __getnewargs__(self) -> tuple:
        return tuple(self)

    def __eq__(self, other: object) -> bool:
        return True

    def __ne__(self, other: object) -> bool:
        return False

    def __hash__(self) -> int:
        return 0

    def __repr__(self) -> str:
        return f"Span(path={self.path!r}, line={self.line}, column={self.column}, end_line={self.end_line})"


class Node(BaseModel):
    """Base of every model node: immutable, positions excluded from equality and JSON."""

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)

    span: Span = Field(default_factory=Span, exclude=True, repr=False)


# Terms ---------------------------------------------------------------------------------------------


class Atom(Node):
    """A constant such as ``water``, ``close`` or ``world``."""

    kind: Literal["atom"] = "atom"
    name: str


class Var(Node):
    """A Prolog-style variable such as ``Obj``: it starts with an upper-case letter."""

    kind: Literal["var"] = "var"
    name: str


class Compound(Node):
    """A functor applied to arguments, such as ``add(water)`` or ``take(Obj)``."""

    kind: Literal["compound"] = "compound"
    functor: str
    args: tuple[Term, ...]


Term = Annotated[Atom | Var | Compound, Field(discriminator="kind")]


# Conditions (releasers and post-conditions) -----------------------------------------------------------


class Const(Node):
    """``true`` or ``false``."""

    kind: Literal["const"] = "const"
    value: bool


class StateVar(Node):
    """A boolean state variable ``subject.attribute``: ``hand.free``, ``Obj.taken``, ``foa1.done``."""

    kind: Literal["statevar"] = "statevar"
    subject: Annotated[Atom | Var, Field(discriminator="kind")]
    attribute: str


class Not(Node):
    """``~c``."""

    kind: Literal["not"] = "not"
    operand: Condition


class And(Node):
    """``a & b & ...``."""

    kind: Literal["and"] = "and"
    operands: tuple[Condition, ...]


class Or(Node):
    """``a | b | ...``."""

    kind: Literal["or"] = "or"
    operands: tuple[Condition, ...]


Condition = Annotated[Const | StateVar | Not | And | Or, Field(discriminator="kind")]


# Statements ------------------------------------------------------------------------------------------


class Include(Node):
    """``include "lib/water.kt".``: another file's statements join this file's LTM."""

    kind: Literal["include"] = "include"
    path: str


class Scene(Node):
    """``scene "scenes/kitchen.xml".``: the MJCF world, relative to this file; body names are objects."""

    kind: Literal["scene"] = "scene"
    path: str


class Robot(Node):
    """``robot "panda".``: the arm the task runs on (``kt robots`` lists them); ``--robot`` overrides it."""

    kind: Literal["robot"] = "robot"
    name: str


class Param(Node):
    """``param proximity_radius = 0.12.``: overrides a default of :mod:`ktdsl.grammar.params`."""

    kind: Literal["param"] = "param"
    name: str
    value: float | int | bool | str


class TaskDecl(Node):
    """``task preparecoffee.``: the root behaviour that ``alive`` allocates."""

    kind: Literal["task"] = "task"
    root: Term


class Child(Node):
    """One ``(behaviour, releaser)`` or ``(behaviour, releaser, weight)`` entry of a schema's list."""

    behavior: Term
    releaser: Condition
    weight: float = 1.0
    """Importance: it scales the child's top-down magnitude (docs/language.md, "Importance weights")."""


class Schema(Node):
    """``schema(Head, [(Child, Releaser), ...], Post).``: an abstract behaviour and its decomposition."""

    kind: Literal["schema"] = "schema"
    head: Term
    children: tuple[Child, ...]
    post: Condition


class OpenTask(Node):
    """``open take(Obj) -> Obj.taken.``: a concrete subtask the robot must still be taught.

    Its attention target is its first argument, or ``world`` when it has none.
    """

    kind: Literal["open"] = "open"
    head: Term
    post: Condition


class HumanTask(Node):
    """``human uncap(Obj) -> Obj.open.``: a concrete subtask that the person carries out."""

    kind: Literal["human"] = "human"
    head: Term
    post: Condition


class Primitive(Node):
    """A learned motion primitive bound to a segment behaviour, written by ``kt teach``.

    ``primitive noa2(water) = dmp(frame: water, duration: 2.40, start: [...], goal: [...], weights: [[...]]).``

    Poses are ``[x, y, z, qw, qx, qy, qz]`` in the frame of ``frame`` (an object's body, or ``world``).
    ``weights`` has one row per DMP dimension (3 position, 3 orientation) and one column per basis function.
    A gripper primitive has ``command`` (``open`` or ``close``) and no poses.
    """

    kind: Literal["primitive"] = "primitive"
    head: Term
    motion: Literal["dmp", "linear", "gripper"]
    frame: str = "world"
    duration: float = 0.0
    start: tuple[float, ...] | None = None
    goal: tuple[float, ...] | None = None
    weights: tuple[tuple[float, ...], ...] | None = None
    command: Literal["open", "close"] | None = None


class Effect(Node):
    """What a world rule does: set or clear a state variable, or hand a behaviour to the person."""

    action: Literal["set", "clear", "assign"]
    var: StateVar | None = None
    behavior: Term | None = None


class Rule(Node):
    """A world rule: ``on gripper(close), near(Obj): Obj.taken, ~hand.free.``

    ``event`` is unified with each event the robot reports (``start``, ``gripper(close)``,
    ``say(i, add, water)``, ...). ``guards`` are facts that must also unify (``near(Obj)``,
    ``holding(Obj)``). The effects then apply with the bindings found.
    """

    kind: Literal["rule"] = "rule"
    event: Term
    guards: tuple[Term, ...] = ()
    effects: tuple[Effect, ...]


class Expect(Node):
    """``expect poured(water, cup) >= 0.8.``: a success criterion that ``kt run`` judges physically.

    ``judge`` names a judge of the robot layer and the objects it looks at (``poured(water, cup)``,
    ``inside(tea, cup)``, ``stirred(spoon, cup)``); ``at_least`` is the threshold of a judge that
    measures a quantity (the fraction of particles poured), None for the judge's default.
    """

    kind: Literal["expect"] = "expect"
    judge: Term
    at_least: float | None = None


class Comment(Node):
    """A ``%`` comment, kept so the formatter can put it back. ``text`` excludes the ``%``."""

    text: str
    trailing: bool = False
    """True when the comment follows code on the same line."""


Statement = Annotated[
    Include | Scene | Robot | Param | TaskDecl | Schema | OpenTask | HumanTask | Primitive | Rule | Expect,
    Field(discriminator="kind"),
]


class TaskFile(Node):
    """One parsed ``.kt`` file, in source order, with its comments."""

    path: str = "<string>"
    statements: tuple[Statement, ...] = ()
    comments: tuple[Comment, ...] = Field(default=(), exclude=True)


# Forward references (Term and Condition are recursive).
for _model in (Compound, Not, And, Or, Child, Schema, OpenTask, HumanTask, Primitive, Effect, Rule,
               StateVar, TaskDecl, Expect, TaskFile):
    _model.model_rebuild()
