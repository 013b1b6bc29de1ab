"""Text to model: the Lark LALR parser, its transformer into :mod:`ktdsl.grammar.model`, syntax errors."""

from __future__ import annotations

import gc
import re
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from functools import partial
from operator import itemgetter
from pathlib import Path

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken
from lark.parse_tree_builder import ChildFilterLALR_NoPlaceholders, ExpandSingleChild
from lark.parsers.lalr_analysis import Shift
from pydantic import BaseModel

from ktdsl.errors import KtSemanticError, KtSyntaxError, SourceLocation
from ktdsl.grammar import model
from ktdsl.grammar.lexer import KtLexer, line_tokens
from ktdsl.grammar.model import Span, TaskFile
from ktdsl.grammar.syntax_errors import describe_syntax_error

GRAMMAR = Path(__file__).with_name("grammar.lark")

# ``Span(path, line, column, end_line)`` without a Python call frame: one per node (model.Span).
_new_span = partial(tuple.__new__, Span)

PRIMITIVE_KINDS = ("dmp", "linear", "gripper")
PRIMITIVE_FIELDS = ("frame", "duration", "start", "goal", "weights", "command")


class _Context:
    """Per-parse state shared by the lexer callback and the transformer (the Lark instance is shared)."""

    def __init__(self) -> None:
        self.path = "<string>"
        self.text = ""
        self.comments: list[model.Comment] = []

    def reset(self, path: str, text: str) -> None:
        self.path = path
        self.text = text
        self.comments = []

    def token_span(self, token: Token) -> Span:
        return _new_span((self.path, token.line, token.column, token.line))

    def located(self, message: str, span: Span) -> KtSemanticError:
        return KtSemanticError(
            message, SourceLocation(span.path, span.line, span.column), source_line(self.text, span.line)
        )

    def on_comment(self, token: Token) -> None:
        line_start = self.text.rfind("\n", 0, token.start_pos) + 1
        trailing = self.text[line_start : token.start_pos].strip() != ""
        self.comments.append(
            _comment({"span": self.token_span(token), "text": str(token)[1:], "trailing": trailing})
        )


def source_line(text: str, line: int) -> str | None:
    """The 1-based ``line`` of ``text``, or None past the end."""
    lines = text.splitlines()
    return lines[line - 1] if 0 < line <= len(lines) else None


_ESCAPE = re.compile(r"\\(.)")


def _unquote(token: str) -> str:
    """The string between the quotes; a backslash escapes the next character (``\\"``, ``\\\\``)."""
    return _ESCAPE.sub(lambda match: match.group(1), token[1:-1])


def _number(token: str) -> float | int:
    return float(token) if any(c in token for c in ".eE") else int(token)


_new_node = object.__new__
_set_dict, _set_fields_set, _set_extra, _set_private = (
    BaseModel.__dict__[slot].__set__
    for slot in ("__dict__", "__pydantic_fields_set__", "__pydantic_extra__", "__pydantic_private__")
)


def _builder(node_class: type[BaseModel], leaves_out: bool = False) -> Callable[[dict[str, object]], BaseModel]:
    """``node_class.model_validate`` for fields that are valid by construction: the node pydantic
    would build, without validating it again (which would double the cost of the node).

    The callbacks convert the grammar's tokens to the fields' types and nest nodes built here, so
    validating only costs time. As pydantic stores a validated node, the fields come in the model's
    field order (span first), and every field is given and set; with ``leaves_out``, the source may
    leave fields out, which take their defaults and are not set. ``builder.model`` is the class:
    tests/grammar/parsing/test_built_models.py swaps every builder for its ``model_validate`` and
    checks that each bundled and corpus file gives the same nodes.
    """
    names = tuple(node_class.model_fields)
    every_field = set(names)
    defaults = {
        name: field.get_default(call_default_factory=True) for name, field in node_class.model_fields.items()
    }

    def build(fields: dict[str, object]) -> BaseModel:
        node = _new_node(node_class)
        _set_dict(node, fields)
        _set_fields_set(node, every_field.copy())
        _set_extra(node, None)
        _set_private(node, None)
        return node

    def build_with_defaults(given: dict[str, object]) -> BaseModel:
        node = build({name: given[name] if name in given else defaults[name] for name in names})
        _set_fields_set(node, set(given))
        return node

    builder = build_with_defaults if leaves_out else build
    builder.model = node_class  # type: ignore[attr-defined]
    return builder


_atom, _var, _compound, _const, _state_var, _not, _and, _or = map(
    _builder, (model.Atom, model.Var, model.Compound, model.Const, model.StateVar, model.Not, model.And, model.Or)
)
_include, _scene, _robot, _param, _task, _child, _schema, _open_task, _human_task, _expect, _rule = map(
    _builder,
    (model.Include, model.Scene, model.Robot, model.Param, model.TaskDecl, model.Child, model.Schema, model.OpenTask,
     model.HumanTask, model.Expect, model.Rule),
)
_comment, _task_file = _builder(model.Comment), _builder(TaskFile)
_effect, _primitive = _builder(model.Effect, leaves_out=True), _builder(model.Primitive, leaves_out=True)


class _ToModel(Transformer):
    """Builds the model bottom-up while the LALR parser reduces (inlined into Lark for speed).

    Each callback gives a builder (:func:`_builder`) a node's fields, already valid. Positions come
    from the tokens the grammar keeps on purpose: a statement's keyword and final ``.``, a child's
    ``(``, a negation's ``~``. Every token lies on one line, so a token's span ends on its own line.
    """

    def __init__(self, context: _Context):
        super().__init__()
        self.ctx = context

    def _statement_span(self, keyword: Token, dot: Token) -> Span:
        return _new_span((self.ctx.path, keyword.line, keyword.column, dot.line))

    def start(self, items):
        return items

    # Terms.
    # The hottest callbacks build their span inline (one Python call less per node).
    def atom(self, items):
        token = items[0]
        line = token.line
        span = _new_span((self.ctx.path, line, token.column, line))
        return _atom({"span": span, "kind": "atom", "name": token.value})

    def var(self, items):
        token = items[0]
        line = token.line
        span = _new_span((self.ctx.path, line, token.column, line))
        return _var({"span": span, "kind": "var", "name": token.value})

    def compound(self, items):
        functor = items[0]
        name = functor.value[:-1] if functor.type == "FUNCTOR" else functor.value
        line = functor.line
        span = _new_span((self.ctx.path, line, functor.column, line))
        return _compound({"span": span, "kind": "compound", "functor": name, "args": tuple(items[1:])})

    # Conditions.
    def true(self, items):
        return _const({"span": self.ctx.token_span(items[0]), "kind": "const", "value": True})

    def false(self, items):
        return _const({"span": self.ctx.token_span(items[0]), "kind": "const", "value": False})

    def state_var(self, items):
        first = items[0]
        line = first.line
        span = _new_span((self.ctx.path, line, first.column, line))
        if len(items) == 1:
            name, attribute = first.value.split(".")
        else:
            name, attribute = first.value, items[1].value
        # A variable starts with a capital or `_`, both before `a` (the grammar's names are ASCII).
        if name < "a":
            subject = _var({"span": span, "kind": "var", "name": name})
        else:
            subject = _atom({"span": span, "kind": "atom", "name": name})
        return _state_var({"span": span, "kind": "statevar", "subject": subject, "attribute": attribute})

    def not_(self, items):
        return _not({"span": self.ctx.token_span(items[0]), "kind": "not", "operand": items[1]})

    def and_(self, items):
        return _and({"span": items[0].span, "kind": "and", "operands": tuple(items)})

    def or_(self, items):
        return _or({"span": items[0].span, "kind": "or", "operands": tuple(items)})

    # Statements.
    def include(self, items):
        return _include({"span": self._statement_span(items[0], items[-1]), "kind": "include",
                         "path": _unquote(items[1])})

    def scene(self, items):
        return _scene({"span": self._statement_span(items[0], items[-1]), "kind": "scene",
                       "path": _unquote(items[1])})

    def robot(self, items):
        return _robot({"span": self._statement_span(items[0], items[-1]), "kind": "robot",
                       "name": _unquote(items[1])})

    def number(self, items):
        return _number(items[0])

    def string(self, items):
        return _unquote(items[0])

    def param_true(self, items):
        return True

    def param_false(self, items):
        return False

    def param(self, items):
        return _param({"span": self._statement_span(items[0], items[-1]), "kind": "param",
                       "name": str(items[1]), "value": items[2]})

    def task(self, items):
        return _task({"span": self._statement_span(items[0], items[-1]), "kind": "task", "root": items[1]})

    def child(self, items):
        weight = float(items[3]) if len(items) == 4 else 1.0
        return _child({"span": self.ctx.token_span(items[0]), "behavior": items[1], "releaser": items[2],
                       "weight": weight})

    def schema(self, items):
        return _schema({"span": self._statement_span(items[0], items[-1]), "kind": "schema",
                        "head": items[1], "children": tuple(items[2:-2]), "post": items[-2]})

    def open_task(self, items):
        return _open_task({"span": self._statement_span(items[0], items[-1]), "kind": "open",
                           "head": items[1], "post": items[2]})

    def human_task(self, items):
        return _human_task({"span": self._statement_span(items[0], items[-1]), "kind": "human",
                            "head": items[1], "post": items[2]})

    def expect(self, items):
        at_least = float(items[2]) if len(items) == 4 else None
        return _expect({"span": self._statement_span(items[0], items[-1]), "kind": "expect",
                        "judge": items[1], "at_least": at_least})

    def set_effect(self, items):
        return _effect({"span": items[0].span, "action": "set", "var": items[0]})

    def clear_effect(self, items):
        return _effect({"span": self.ctx.token_span(items[0]), "action": "clear", "var": items[1]})

    def assign_effect(self, items):
        return _effect({"span": self.ctx.token_span(items[0]), "action": "assign", "behavior": items[1]})

    def rule(self, items):
        body = items[1:-1]
        # Effects follow the event and the guards.
        terms = tuple(item for item in body if item.__class__ is not model.Effect)
        effects = tuple(item for item in body if item.__class__ is model.Effect)
        return _rule({"span": self._statement_span(items[0], items[-1]), "kind": "rule", "event": terms[0],
                      "guards": terms[1:], "effects": effects})

    # Primitives: a field is (name token, value) until the primitive checks it.
    def field_atom(self, items):
        return items[0]

    def field_list(self, items):
        return list(items[1:])

    def field(self, items):
        return items[0], items[1]

    def primitive(self, items):
        head, kind, fields = items[1], items[2], items[3:-1]
        if kind not in PRIMITIVE_KINDS:
            raise self.ctx.located(
                f"unknown primitive kind '{kind}'; expected one of: {', '.join(PRIMITIVE_KINDS)}",
                self.ctx.token_span(kind),
            )
        values: dict[str, object] = {"span": self._statement_span(items[0], items[-1]), "kind": "primitive",
                                     "head": head, "motion": str(kind)}
        for name, value in fields:
            field_span = self.ctx.token_span(name)
            if name not in PRIMITIVE_FIELDS:
                raise self.ctx.located(
                    f"unknown primitive field '{name}'; expected one of: {', '.join(PRIMITIVE_FIELDS)}", field_span
                )
            if name in values:
                raise self.ctx.located(f"primitive field '{name}' is given twice", field_span)
            values[str(name)] = _field_value(self.ctx, str(name), value, field_span)
        return _primitive(values)


def _field_value(ctx: _Context, name: str, value: object, span: Span) -> object:
    """Checks the shape of one primitive field and converts it to the model's type."""

    def is_number(v: object) -> bool:
        return isinstance(v, int | float) and not isinstance(v, bool)

    def numbers(v: object) -> bool:
        return isinstance(v, list) and all(is_number(x) for x in v)

    if name in ("frame", "command"):
        if not isinstance(value, Token):
            raise ctx.located(f"primitive field '{name}' takes an atom such as 'water'", span)
        if name == "command" and value not in ("open", "close"):
            raise ctx.located(f"gripper command '{value}' is unknown; expected one of: open, close", span)
        return str(value)
    if name == "duration":
        if not is_number(value):
            raise ctx.located("primitive field 'duration' takes a number of seconds", span)
        return float(value)
    if name in ("start", "goal"):
        if not numbers(value):
            raise ctx.located(f"primitive field '{name}' takes a pose [x, y, z, qw, qx, qy, qz]", span)
        return tuple(float(x) for x in value)
    if not (isinstance(value, list) and all(numbers(row) for row in value)):
        raise ctx.located("primitive field 'weights' takes a list of rows of numbers: [[...], ...]", span)
    return tuple(tuple(float(x) for x in row) for row in value)


_CONTEXT = _Context()
_LOCK = threading.Lock()
_PARSER = Lark(
    GRAMMAR.read_text(),
    parser="lalr",
    lexer=KtLexer,
    maybe_placeholders=False,
    transformer=_ToModel(_CONTEXT),
    lexer_callbacks={"COMMENT": _CONTEXT.on_comment},
    # The grammar's LALR analysis, kept in the temp directory by Lark: 30 ms less at every `kt` start.
    # (Lark rebuilds it when the file is missing or unreadable, e.g. half-written by a racing process.)
    cache=True,
)


class _NotParsed(Exception):
    """The fast loop met input it does not parse; Lark's own loop parses it again and says why."""


class _FastLALR:
    """Lark's LALR(1) table and callbacks, driven by a loop of its own for input without errors.

    Lark's ``feed_token`` costs a method call per token, hashes grammar ``Rule`` objects in Python to
    find each callback, and calls a wrapper to pass a single child up through ``?rule`` levels. Here
    the table is flattened once into ``{terminal: next state}`` for shifts, ``{rule name:
    {lookahead: next state}}`` for gotos and ``{terminal: (depth, rule name, callback, pick)}`` for
    reductions (see :func:`_reduction`; the depth counts states and values). A single-child
    ``?rule`` reduction, ``{terminal: rule name}``, only changes state, and where the lookahead
    triggers it right after a goto, the goto already leads to its state. Callbacks, lexer and order
    of reductions are Lark's, so the result is the same; on a syntax error the input goes through
    Lark's own loop, whose error carries the parser state that the messages of
    :mod:`ktdsl.grammar.syntax_errors` are matched on.
    """

    def __init__(self, lark: Lark) -> None:
        parser = lark.parser.parser.parser
        self.start_state = parser.parse_table.start_states["start"]
        self.end_state = parser.parse_table.end_states["start"]
        self.on_comment = lark.parser.lexer_conf.callbacks.get("COMMENT")
        # Terminals that every rule drops (',', ')', ...): their tokens need no position.
        occurrences: dict[str, set[bool]] = {}
        for rule in parser.callbacks:
            for symbol in getattr(rule, "expansion", ()):
                if symbol.is_term:
                    occurrences.setdefault(str(symbol.name), set()).add(bool(symbol.filter_out))
        self.unread = {name: Token(name, "") for name, dropped in occurrences.items() if dropped == {True}}
        self.state_stack: list[int] = []
        self.table: dict[int, dict[str, object]] = {}
        # Lark's symbol names are Tokens, whose ``__eq__`` runs in Python on every lookup: plain str here.
        for state, actions in parser.parse_table.states.items():
            flat: dict[str, object] = {}
            for symbol, (action, arg) in actions.items():
                if action is Shift:
                    flat[str(symbol)] = arg
                else:
                    callback, pick = _reduction(parser.callbacks[arg], arg)
                    origin = str(arg.origin.name)
                    depth = 2 * len(arg.expansion)
                    flat[str(symbol)] = origin if callback is None else (depth, origin, callback, pick)
            self.table[state] = flat
        self._fold_single_child_reductions({str(rule.origin.name) for rule in parser.callbacks})

    def _fold_single_child_reductions(self, rules: set[str]) -> None:
        """Turns each goto into ``{lookahead: state}``, the state reached once the lookahead has
        reduced every ``?rule`` that passes its single child up (``cond: conj``, ``conj: neg``,
        ``statement: schema``): those reductions change only the state, which is known here."""
        table = {state: dict(flat) for state, flat in self.table.items()}

        def settled(state: int, symbol: str, lookahead: str) -> int:
            target = table[state][symbol]
            action = table[target].get(lookahead)
            while action.__class__ is str:
                target = table[state][action]
                action = table[target].get(lookahead)
            return target

        for state, flat in self.table.items():
            for symbol, target in table[state].items():
                if symbol in rules:
                    lookaheads = table[target] if target != self.end_state else {"$END": None}
                    flat[symbol] = {lookahead: settled(state, symbol, lookahead) for lookahead in lookaheads}

    def parse(self, text: str) -> object:
        """The value of the start rule; :class:`_NotParsed` where Lark's loop would raise an error.

        One stack holds the states and, between them, the values: ``[state, value, state, ...]``,
        so that a reduction drops its children and their states at once.
        """
        table, end_state = self.table, self.end_state
        # ``state`` is the top of the stack, which the tokenizer also reads.
        state = self.start_state
        self.state_stack = stack = [state]
        push = stack.append
        try:
            for token in line_tokens(text, table, self, self.on_comment, self.unread, _END):
                kind = token.type
                while True:
                    action = table[state][kind]
                    if action.__class__ is int:
                        push(token)
                        push(action)
                        state = action
                        break
                    if action.__class__ is str:
                        # A ``?rule`` passing its single child up: only the state changes.
                        state = stack[-1] = table[stack[-3]][action][kind]
                        continue
                    depth, origin, callback, pick = action
                    if depth:
                        value = callback(pick(stack) if pick else stack[-depth::2])
                        del stack[-depth:]
                    else:
                        value = callback([])
                    state = table[stack[-1]][origin][kind]
                    # Only the end of the input reduces to the start rule, whose goto is the end state.
                    if state == end_state:
                        return value
                    push(value)
                    push(state)
        except (KeyError, UnexpectedCharacters):
            pass
        raise _NotParsed


_END = Token("$END", "")


def _reduction(callback, rule) -> tuple[object, object]:
    """``(callback, pick)`` for one rule: ``callback(pick(stack))`` is what Lark's callback returns
    for the rule's children, the values at the top of the parser's stack (``pick`` None: all of them).

    A ``?rule`` that passes its single child up is ``(None, None)``. Lark's child filter, which drops
    the tokens no callback reads (``','``, ``')'``), is an ``itemgetter`` of the stack when it inlines
    no ``_rule`` (a slice for one child, so that the callback still gets a list). A ``_rule``'s value
    (Lark's repetitions, ``child ("," child)*``) is the list of its children rather than Lark's tree.
    """
    if isinstance(callback, ExpandSingleChild) and len(rule.expansion) == 1:
        return None, None
    inlined = rule.origin.name.startswith("_")
    if not isinstance(callback, ChildFilterLALR_NoPlaceholders):
        return (_same if inlined else callback), None
    builder = _same if inlined else callback.node_builder
    # Where the rule's children are on the parser's stack, counted from its top state.
    to_include = tuple((2 * (index - len(rule.expansion)), expand) for index, expand in callback.to_include)
    first, first_expands = to_include[0]
    if len(to_include) == 2 and first_expands and first == -2 * len(rule.expansion) and not to_include[1][1]:
        # A left-recursive repetition, `items: items "," item`.
        return builder, partial(_appended, first, to_include[1][0])
    if any(expand for _, expand in to_include):
        return builder, partial(_kept_children, to_include)
    kept = [index for index, _ in to_include]
    return builder, itemgetter(slice(first, first + 1 or None)) if len(kept) == 1 else itemgetter(*kept)


def _same(children: list) -> list:
    return children


def _appended(first: int, index: int, stack: list) -> list:
    """``_kept_children`` for a left-recursive repetition: its list, with the child at ``index``."""
    kept = stack[first]
    kept.append(stack[index])
    return kept


def _kept_children(to_include: tuple[tuple[int, bool], ...], stack: list) -> list:
    """Lark's child filter for a rule that inlines ``_rule``s, whose values are lists here.

    As in Lark, a left-recursive repetition extends its first child's list in place (LALR never
    shares a value between two nodes), so a long repetition costs no copies.
    """
    kept: list = []
    for index, expand in to_include:
        if not expand:
            kept.append(stack[index])
        elif kept:
            kept += stack[index]
        else:
            kept = stack[index]
    return kept


_FAST = _FastLALR(_PARSER)


def parse_text(text: str, path: str = "<string>") -> TaskFile:
    """Parses one task file's text. Raises :class:`KtSyntaxError` (or a located :class:`KtSemanticError`
    for a malformed primitive) with the path, line, column, source line and what was expected."""
    with _LOCK, _no_cyclic_gc():
        try:
            return _model(_FAST.parse, text, path)
        except _NotParsed:
            try:
                return _model(_PARSER.parse, text, path)
            except (UnexpectedToken, UnexpectedCharacters, UnexpectedEOF) as error:
                raise _syntax_error(error, text, path) from None


def _model(lalr_loop: Callable[[str], object], text: str, path: str) -> TaskFile:
    """The model of ``text`` parsed by ``lalr_loop``: :class:`_FastLALR`'s or Lark's own (same result)."""
    _CONTEXT.reset(path, text)
    statements = lalr_loop(text)
    return _task_file({"span": Span(path=path), "path": path, "statements": tuple(statements),
                       "comments": tuple(_CONTEXT.comments)})


@contextmanager
def _no_cyclic_gc() -> Iterator[None]:
    """A parse allocates a few hundred thousand small objects that all survive; left on, the cyclic
    collector rescans the growing heap again and again and doubles the parse time.

    Turned back on, its first young-generation pass would still walk every new node once (a fifth of
    a large parse) and promote them to the middle generation, to be walked again there. The nodes are
    long-lived by construction, so they go straight to the oldest generation (freeze, then unfreeze),
    which the collector scans only as it does for any long-lived data.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        gc.freeze()
        gc.unfreeze()
        if enabled:
            gc.enable()


def parse_file(path: str | Path) -> TaskFile:
    """Reads and parses a task file; the path is kept as given so messages name it as the user did."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise KtSyntaxError("no such task file", SourceLocation(str(path), 1, 1)) from None
    except UnicodeDecodeError as error:
        raise KtSyntaxError(f"a task file is UTF-8 text: {error.reason}", SourceLocation(str(path), 1, 1)) from None
    except OSError as error:
        raise KtSyntaxError(f"cannot read task file: {error.strerror}", SourceLocation(str(path), 1, 1)) from None
    return parse_text(text, str(path))


def _parse_example(text: str) -> object:
    """For ``match_examples``: the same parser (its LALR states must match), semantic errors ignored."""
    try:
        return _PARSER.parse(text)
    except KtSemanticError:
        return None


def _syntax_error(error: UnexpectedInput, text: str, path: str) -> KtSyntaxError:
    message, line, column = describe_syntax_error(error, text, _parse_example)
    return KtSyntaxError(message, SourceLocation(path, line, column), source_line(text, line))
