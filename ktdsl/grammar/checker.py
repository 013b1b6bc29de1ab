"""Semantic checks of a loaded program (``kt check``), each reported with a location."""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from enum import Enum
from functools import lru_cache
from pathlib import Path

from pydantic import ValidationError

from ktdsl.errors import KtSemanticError, LocatedError, SourceLocation
from ktdsl.grammar.formatter import format_condition, format_term
from ktdsl.grammar.model import (
    Atom,
    Child,
    Compound,
    Condition,
    Expect,
    HumanTask,
    Node,
    OpenTask,
    Param,
    Primitive,
    Robot,
    Rule,
    Scene,
    Schema,
    StateVar,
    TaskDecl,
    Term,
    Var,
)
from ktdsl.grammar.params import ORDERED, Params
from ktdsl.grammar.program import Program, load_program, resolve
from ktdsl.grammar.unify import condition_vars, is_variant, rename, signature, state_vars, term_vars, unify


class Severity(Enum):
    """How bad a diagnostic is."""

    ERROR = "error"
    """The program cannot run as written; ``kt check`` exits 1."""
    WARNING = "warning"
    """Probably a mistake, but the program can run; ``kt check`` still exits 0."""


@dataclass(frozen=True)
class Diagnostic:
    """One finding of the checker, rendered like a :class:`~ktdsl.errors.LocatedError`."""

    severity: Severity
    message: str
    location: SourceLocation
    source_line: str | None = None

    def render(self) -> str:
        """``path:line:col: error: message``, then the source line and a caret under the column."""
        error = LocatedError(f"{self.severity.value}: {self.message}", self.location, self.source_line)
        return error.render()

    @classmethod
    def from_error(cls, error: LocatedError) -> Diagnostic:
        return cls(Severity.ERROR, error.message, error.location, error.source_line)


Definition = Schema | OpenTask | HumanTask | Primitive
_KIND_NAMES = {Schema: "schema", OpenTask: "open task", HumanTask: "human task", Primitive: "primitive"}
QUATERNION_TOLERANCE = 1e-3
"""Poses are written with 4 decimals, so a unit quaternion may be off by a few 1e-4."""


def check_file(path: str | Path) -> list[Diagnostic]:
    """Loads and checks ``path``; syntax and include errors become diagnostics too."""
    try:
        program = load_program(path)
    except LocatedError as error:
        return [Diagnostic.from_error(error)]
    return check_program(program)


def load_valid_program(path: str | Path) -> Program:
    """Loads ``path`` and raises a located :class:`KtSemanticError` for its first checker error."""
    program = load_program(path)
    for diagnostic in check_program(program):
        if diagnostic.severity is Severity.ERROR:
            raise KtSemanticError(diagnostic.message, diagnostic.location, diagnostic.source_line)
    return program


def check_program(program: Program) -> list[Diagnostic]:
    """Every error and warning of ``program``, sorted by file (load order), line and column."""
    checker = _Checker(program)
    checker.run()
    order = {file.path: index for index, file in enumerate(program.files)}
    return sorted(
        checker.found,
        key=lambda d: (order.get(d.location.path, len(order)), d.location.line, d.location.column, d.message),
    )


@lru_cache(maxsize=64)
def _file_lines(path: str) -> tuple[str, ...]:
    try:
        return tuple(Path(path).read_text(encoding="utf-8").splitlines())
    except (OSError, UnicodeDecodeError):
        return ()


def _where(node: Node) -> str:
    return f"{node.span.path}:{node.span.line}:{node.span.column}"


class _Checker:
    def __init__(self, program: Program):
        self.program = program
        self.found: list[Diagnostic] = []
        self.definitions: list[Definition] = [
            *program.schemas,
            *program.open_tasks,
            *program.human_tasks,
            *program.primitives,
        ]

    def report(self, node: Node, message: str, severity: Severity = Severity.ERROR) -> None:
        span = node.span
        lines = _file_lines(span.path)
        line = lines[span.line - 1] if 0 < span.line <= len(lines) else None
        self.found.append(Diagnostic(severity, message, SourceLocation(span.path, span.line, span.column), line))

    def run(self) -> None:
        self.check_root()
        self.check_params()
        self.check_duplicates()
        for schema in self.program.schemas:
            self.check_schema(schema)
        for task in (*self.program.open_tasks, *self.program.human_tasks):
            self.check_bound(task.head, [], task.post)
        for primitive in self.program.primitives:
            self.check_primitive(primitive)
        for rule in self.program.rules:
            self.check_rule(rule)
        for expect in (s for s in self.program.root.statements if isinstance(s, Expect)):
            self.check_expect(expect)
        self.check_cycles()
        self.check_releasers()

    # The root file: task, scene; included files declare neither.
    def check_root(self) -> None:
        root = self.program.root
        tasks = [s for s in root.statements if isinstance(s, TaskDecl)]
        scenes = [s for s in root.statements if isinstance(s, Scene)]
        for extra in tasks[1:]:
            self.report(extra, f"a program has exactly one task; the first is declared at {_where(tasks[0])}")
        for extra in scenes[1:]:
            self.report(extra, f"a program has one scene; the first is declared at {_where(scenes[0])}")
        robots = [s for s in root.statements if isinstance(s, Robot)]
        for extra in robots[1:]:
            self.report(extra, f"a program runs on one robot; the first is declared at {_where(robots[0])}")
        if not tasks and scenes:
            self.report(
                scenes[0],
                "missing task: this file names a scene, so it is run and needs `task root.`"
                " (a library file that is only included declares neither task nor scene)",
            )
        if scenes:
            path = resolve(root.path, scenes[0].path)
            if not path.is_file():
                self.report(scenes[0], f"scene file '{scenes[0].path}' does not exist (looked for {path})")
        if tasks:
            self.check_task(tasks[0])
        for file in self.program.files[1:-1]:
            for statement in file.statements:
                if isinstance(statement, TaskDecl | Scene | Robot | Expect):
                    word = {TaskDecl: "task", Scene: "scene", Robot: "robot", Expect: "expectations"}[type(statement)]
                    self.report(
                        statement, f"only the root file declares the {word}; this file is included by another"
                    )

    def check_task(self, task: TaskDecl) -> None:
        variables = list(term_vars(task.root))
        if variables:
            self.report(variables[0], f"the task must be ground, but '{variables[0].name}' is a variable")
            return
        self.check_defined(task.root)

    # Params: known names, right types, consistent ranges.
    def check_params(self) -> None:
        names = Params.names()
        for param in (s for file in self.program.files for s in file.statements if isinstance(s, Param)):
            if param.name not in names:
                close = difflib.get_close_matches(param.name, names, n=1)
                hint = f"did you mean '{close[0]}'? " if close else ""
                self.report(param, f"unknown param '{param.name}'; {hint}valid names: {', '.join(names)}")
                continue
            try:
                Params.model_validate({param.name: param.value}, strict=True)
            except ValidationError as error:
                reason = error.errors()[0]["msg"]
                reason = reason[0].lower() + reason[1:]
                self.report(param, f"param '{param.name}' = {param.value!r}: {reason}")
        params = self.program.params
        for low, high in ORDERED:
            if getattr(params, low) >= getattr(params, high):
                where = self._last_param(low) or self._last_param(high)
                if where is not None:
                    self.report(where, f"param {low} ({getattr(params, low)}) must be below {high}"
                                f" ({getattr(params, high)})")

    def _last_param(self, name: str) -> Param | None:
        params = [s for file in self.program.files for s in file.statements if isinstance(s, Param)]
        return next((p for p in reversed(params) if p.name == name), None)

    # Definitions.
    def check_duplicates(self) -> None:
        for kind in (Schema, OpenTask, HumanTask, Primitive):
            seen: list[Definition] = []
            for definition in (d for d in self.definitions if type(d) is kind):
                first = next((s for s in seen if is_variant(s.head, definition.head)), None)
                if first is not None:
                    self.report(
                        definition,
                        f"duplicate {_KIND_NAMES[kind]} for {format_term(definition.head)};"
                        f" the first is at {_where(first)}",
                    )
                else:
                    seen.append(definition)

    def matching(self, behaviour: Term) -> list[Definition]:
        """The definitions whose head unifies with ``behaviour`` (renamed apart)."""
        return [d for d in self.definitions if unify(behaviour, rename(d.head, "'")) is not None]

    def check_defined(self, behaviour: Term) -> bool:
        if isinstance(behaviour, Var):
            self.report(behaviour, f"a behaviour is an atom or a compound term, not the variable '{behaviour.name}'")
            return False
        if self.matching(behaviour):
            return True
        functor, arity = signature(behaviour)
        same_name = [d for d in self.definitions if signature(d.head)[0] == functor]
        if same_name:
            other = same_name[0]
            count = signature(other.head)[1]
            self.report(
                behaviour,
                f"wrong arity: {format_term(behaviour)} has {arity} argument{'s' * (arity != 1)}, but"
                f" {format_term(other.head)} at {_where(other)} has {count}",
            )
            return False
        known = sorted({signature(d.head)[0] for d in self.definitions})
        close = difflib.get_close_matches(functor, known, n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        self.report(
            behaviour,
            f"undefined behaviour {format_term(behaviour)}: no schema, open, human or primitive declares"
            f" {functor}/{arity}{hint}",
        )
        return False

    def check_schema(self, schema: Schema) -> None:
        self.check_bound(schema.head, schema.children, schema.post)
        for child in schema.children:
            self.check_defined(child.behavior)
            if not (child.weight > 0 and math.isfinite(child.weight)):
                self.report(child, f"the weight of {format_term(child.behavior)} is {child.weight:g}; "
                                   "an importance weight is a finite number > 0 (1 when left out)")

    def check_bound(self, head: Term, children: Sequence[Child], post: Condition) -> None:
        """Every variable of the children and the post-condition must occur in the head."""
        bound = {v.name for v in term_vars(head)}
        used: list[Var] = []
        for child in children:
            used += [*term_vars(child.behavior), *condition_vars(child.releaser)]
        used += list(condition_vars(post))
        reported: set[str] = set()
        head_atoms = {a.name for a in _atoms(head)}
        for var in used:
            if var.name in bound or var.name in reported:
                continue
            reported.add(var.name)
            message = f"variable '{var.name}' is not bound by the head {format_term(head)}"
            lower = var.name[0].lower() + var.name[1:]
            if lower in head_atoms:
                message += f"; '{lower}' in the head is an atom (lower-case): write '{var.name}' to bind it"
            self.report(var, message)

    def check_primitive(self, primitive: Primitive) -> None:
        if primitive.motion == "gripper":
            if primitive.command is None:
                self.report(primitive, "a gripper primitive needs `command: open` or `command: close`")
            for name in ("start", "goal", "weights"):
                if getattr(primitive, name) is not None:
                    self.report(primitive, f"a gripper primitive has no '{name}'")
            return
        if primitive.command is not None:
            self.report(primitive, f"a {primitive.motion} primitive has no 'command' (only gripper ones do)")
        if not primitive.duration > 0:
            self.report(primitive, f"a {primitive.motion} primitive needs a duration > 0 s")
        if primitive.goal is None:
            self.report(primitive, f"a {primitive.motion} primitive needs a goal pose [x, y, z, qw, qx, qy, qz]")
        for name in ("start", "goal"):
            pose = getattr(primitive, name)
            if pose is None:
                continue
            if len(pose) != 7:
                self.report(primitive, f"'{name}' is a pose [x, y, z, qw, qx, qy, qz] of 7 numbers, got {len(pose)}")
            elif abs(math.sqrt(sum(q * q for q in pose[3:])) - 1) > QUATERNION_TOLERANCE:
                norm = math.sqrt(sum(q * q for q in pose[3:]))
                self.report(primitive, f"'{name}' has a quaternion of norm {norm:.4f}; it must be a unit quaternion")
        if primitive.motion == "dmp":
            if primitive.weights is None:
                self.report(primitive, "a dmp primitive needs weights: 6 rows (x, y, z, then 3 orientation)")
            elif len(primitive.weights) != 6:
                self.report(primitive, f"dmp weights have one row per dimension: 6 rows expected, got"
                            f" {len(primitive.weights)}")
            elif len({len(row) for row in primitive.weights}) != 1:
                self.report(primitive, "dmp weight rows must all have the same number of basis functions")
        elif primitive.weights is not None:
            self.report(primitive, "a linear primitive has no weights (only dmp ones do)")

    def check_expect(self, expect: Expect) -> None:
        variables = list(term_vars(expect.judge))
        if variables:
            self.report(variables[0], f"an expectation names objects, but '{variables[0].name}' is a variable")
        if expect.at_least is not None and expect.at_least < 0:
            self.report(expect, f"the threshold of {format_term(expect.judge)} must be >= 0, got {expect.at_least}")

    def check_rule(self, rule: Rule) -> None:
        bound = {v.name for t in (rule.event, *rule.guards) for v in term_vars(t)}
        for effect in rule.effects:
            variables = term_vars(effect.behavior) if effect.behavior is not None else condition_vars(effect.var)
            for var in variables:
                if var.name not in bound:
                    self.report(var, f"variable '{var.name}' is not bound by the rule's event or guards")

    # Cycles: a schema is grounded when each child has a grounded definition; the rest never end.
    def check_cycles(self) -> None:
        grounded: set[int] = {id(d) for d in self.definitions if not isinstance(d, Schema)}
        children = {id(s): [self.matching(c.behavior) for c in s.children] for s in self.program.schemas}
        changed = True
        while changed:
            changed = False
            for schema in self.program.schemas:
                if id(schema) in grounded:
                    continue
                if all(any(id(d) in grounded for d in options) for options in children[id(schema)]):
                    grounded.add(id(schema))
                    changed = True
        reported: set[int] = set()
        for schema in self.program.schemas:
            if id(schema) in grounded or id(schema) in reported:
                continue
            if not all(children[id(schema)]) or any(isinstance(c.behavior, Var) for c in schema.children):
                continue  # an undefined or variable child is reported already
            cycle = self._cycle(schema, children, grounded)
            if cycle is None:
                continue
            reported.update(id(s) for s in cycle)
            chain = " -> ".join(format_term(s.head) for s in (*cycle, cycle[0]))
            self.report(schema, f"recursive expansion with no base: {chain} never reaches a concrete behaviour")

    def _cycle(
        self, start: Schema, children: dict[int, list[list[Definition]]], grounded: set[int]
    ) -> list[Schema] | None:
        """A chain of ungrounded schemas from ``start`` back to one already on the chain."""
        path: list[Schema] = []

        def visit(schema: Schema) -> list[Schema] | None:
            if any(s is schema for s in path):
                return path[[id(s) for s in path].index(id(schema)) :]
            path.append(schema)
            for options in children[id(schema)]:
                if any(id(d) in grounded for d in options):
                    continue
                for option in options:
                    if isinstance(option, Schema):
                        found = visit(option)
                        if found:
                            return found
            path.pop()
            return None

        found = visit(start)
        return list(found) if found else None

    # Releasers over state variables that nothing sets (a warning: the child would never start).
    def check_releasers(self) -> None:
        settable = list(self._settable())
        for schema in self.program.schemas:
            for child in schema.children:
                for var in state_vars(child.releaser):
                    if not any(_may_match(var, other) for other in settable):
                        self.report(
                            var,
                            f"releaser {format_condition(var)} of {format_term(child.behavior)} is never set by a"
                            " world rule, a post-condition or a segment, so it stays false",
                            Severity.WARNING,
                        )

    def _settable(self) -> Iterator[StateVar]:
        for rule in self.program.rules:
            yield from (e.var for e in rule.effects if e.action == "set" and e.var is not None)
        for task in (*self.program.schemas, *self.program.open_tasks, *self.program.human_tasks):
            yield from state_vars(task.post)
        for primitive in self.program.primitives:
            functor = signature(primitive.head)[0]
            yield StateVar(subject=Atom(name=functor), attribute="done")


def _atoms(term: Term) -> Iterable[Atom]:
    if isinstance(term, Atom):
        yield term
    elif isinstance(term, Compound):
        for arg in term.args:
            yield from _atoms(arg)


def _may_match(a: StateVar, b: StateVar) -> bool:
    if a.attribute != b.attribute:
        return False
    return isinstance(a.subject, Var) or isinstance(b.subject, Var) or a.subject.name == b.subject.name

