"""The canonical text of the model: terms, conditions, statements and whole files, comments kept.

Canonical means: one statement per line (a schema wraps one child per line and a primitive one
field per line when the line would pass ``WIDTH`` columns), single spaces after commas, two
spaces before a trailing comment, runs of blank lines collapsed to one, primitive floats with
four decimals. ``format_file(parse_text(format_file(f))) == format_file(f)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ktdsl.grammar import model

WIDTH = 100
FLOAT_DECIMALS = 4

_OR, _AND, _NOT, _ATOMIC = 1, 2, 3, 4


def format_term(term: model.Term) -> str:
    """``add(water)``, ``Obj``, ``preparecoffee``."""
    if isinstance(term, model.Compound):
        return f"{term.functor}({', '.join(format_term(arg) for arg in term.args)})"
    assert isinstance(term, model.Atom | model.Var)
    return term.name


def format_condition(condition: model.Condition) -> str:
    """``water.used & ~hand.free | (a.b & c.d)``: parentheses only where the tree needs them."""
    return _condition(condition, _OR)


def _condition(condition: model.Condition, min_precedence: int) -> str:
    if isinstance(condition, model.Const):
        text, precedence = ("true" if condition.value else "false"), _ATOMIC
    elif isinstance(condition, model.StateVar):
        text, precedence = f"{condition.subject.name}.{condition.attribute}", _ATOMIC
    elif isinstance(condition, model.Not):
        text, precedence = "~" + _condition(condition.operand, _NOT), _NOT
    elif isinstance(condition, model.And):
        text, precedence = " & ".join(_condition(c, _NOT) for c in condition.operands), _AND
    else:
        assert isinstance(condition, model.Or)
        text, precedence = " | ".join(_condition(c, _AND) for c in condition.operands), _OR
    # A nested conjunction keeps its parentheses so the tree survives a round trip.
    return f"({text})" if precedence < min_precedence else text


def format_float(value: float) -> str:
    """Fixed precision, so the same learned data always gives the same text; no negative zero."""
    text = f"{value:.{FLOAT_DECIMALS}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def _string(value: str) -> str:
    return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _param_value(value: float | int | bool | str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return _string(value)
    return repr(value)


def _floats(values: tuple[float, ...]) -> str:
    return "[" + ", ".join(format_float(v) for v in values) + "]"


def _effect(effect: model.Effect) -> str:
    if effect.action == "assign":
        assert effect.behavior is not None
        return f"assign({format_term(effect.behavior)})"
    assert effect.var is not None
    return ("~" if effect.action == "clear" else "") + format_condition(effect.var)


def format_statement(statement: model.Statement, wrap: bool = False) -> str:
    """One statement in canonical form, ending with ``.``; several lines when it is too long or ``wrap``."""
    if isinstance(statement, model.Include):
        return f"include {_string(statement.path)}."
    if isinstance(statement, model.Scene):
        return f"scene {_string(statement.path)}."
    if isinstance(statement, model.Robot):
        return f"robot {_string(statement.name)}."
    if isinstance(statement, model.Param):
        return f"param {statement.name} = {_param_value(statement.value)}."
    if isinstance(statement, model.TaskDecl):
        return f"task {format_term(statement.root)}."
    if isinstance(statement, model.Schema):
        return "\n".join(_schema_lines(statement, wrap))
    if isinstance(statement, model.OpenTask):
        return f"open {format_term(statement.head)} -> {format_condition(statement.post)}."
    if isinstance(statement, model.HumanTask):
        return f"human {format_term(statement.head)} -> {format_condition(statement.post)}."
    if isinstance(statement, model.Primitive):
        return _primitive(statement)
    if isinstance(statement, model.Expect):
        threshold = "" if statement.at_least is None else f" >= {statement.at_least!r}"
        return f"expect {format_term(statement.judge)}{threshold}."
    assert isinstance(statement, model.Rule)
    lhs = ", ".join(format_term(t) for t in (statement.event, *statement.guards))
    return f"on {lhs}: {', '.join(_effect(e) for e in statement.effects)}."


def format_weight(weight: float) -> str:
    """``2``, ``0.5``, ``1e-05``: the shortest text that reads back as the same float."""
    text = repr(float(weight))
    return text[:-2] if text.endswith(".0") else text


def format_child(child: model.Child) -> str:
    """``(take(Obj), hand.free)``, with ``, weight`` only when it is not the default 1."""
    weight = "" if child.weight == 1.0 else f", {format_weight(child.weight)}"
    return f"({format_term(child.behavior)}, {format_condition(child.releaser)}{weight})"


def _schema_lines(schema: model.Schema, wrap: bool) -> list[str]:
    lead = f"schema({format_term(schema.head)}, ["
    children = [format_child(c) for c in schema.children]
    tail = f"], {format_condition(schema.post)})."
    one_line = lead + ", ".join(children) + tail
    if len(children) < 2 or not wrap and len(one_line) <= WIDTH:
        return [one_line]
    pad = " " * len(lead)
    lines = [lead + children[0] + ","]
    lines += [pad + child + "," for child in children[1:-1]]
    lines.append(pad + children[-1] + tail)
    return lines


def _primitive(primitive: model.Primitive) -> str:
    fields: list[str] = []
    if primitive.motion != "gripper" or primitive.frame != "world":
        fields.append(f"frame: {primitive.frame}")
    if primitive.motion != "gripper" or primitive.duration != 0.0:
        fields.append(f"duration: {format_float(primitive.duration)}")
    if primitive.start is not None:
        fields.append(f"start: {_floats(primitive.start)}")
    if primitive.goal is not None:
        fields.append(f"goal: {_floats(primitive.goal)}")
    if primitive.command is not None:
        fields.append(f"command: {primitive.command}")
    rows = None if primitive.weights is None else [_floats(row) for row in primitive.weights]
    if rows is not None:
        fields.append(f"weights: [{', '.join(rows)}]")
    lead = f"primitive {format_term(primitive.head)} = {primitive.motion}("
    one_line = lead + ", ".join(fields) + ")."
    if len(one_line) <= WIDTH:
        return one_line
    # Long primitives: the short fields on the first line, then one pose or weight row per line.
    short = [f for f in fields if not f.startswith(("start:", "goal:", "weights:"))]
    items = ["    " + f for f in fields if f.startswith(("start:", "goal:"))]
    if rows is not None:
        pad = "\n" + " " * len("    weights: [")
        items.append("    weights: [" + ("," + pad).join(rows) + "]")
    text = lead + ", ".join(short)
    if items:
        text += ("," if short else "") + "\n" + ",\n".join(items)
    return text + ")."


@dataclass
class _Placed:
    """The comments that belong to one statement once the file is laid out again."""

    leading: list[model.Comment] = field(default_factory=list)
    trailing: model.Comment | None = None
    child_trailing: dict[int, model.Comment] = field(default_factory=dict)


def _comment(comment: model.Comment) -> str:
    return "%" + comment.text.rstrip()


def _place(statements: tuple[model.Statement, ...], comments: tuple[model.Comment, ...]):
    """Splits comments into top-level ones and those placed on a statement, by source line."""
    placed = [_Placed() for _ in statements]
    top: list[model.Comment] = []
    for comment in comments:
        line = comment.span.line
        owner = next(
            (
                i
                for i, s in enumerate(statements)
                if s.span.end_line is not None and s.span.line <= line <= s.span.end_line
            ),
            None,
        )
        if owner is None:
            top.append(comment)
            continue
        statement, slot = statements[owner], placed[owner]
        if comment.trailing and line == statement.span.end_line and slot.trailing is None:
            slot.trailing = comment
        elif comment.trailing and isinstance(statement, model.Schema) and len(statement.children) > 1:
            index = max((i for i, c in enumerate(statement.children) if c.span.line <= line), default=0)
            if index == len(statement.children) - 1 or index in slot.child_trailing:
                slot.leading.append(comment)
            else:
                slot.child_trailing[index] = comment
        else:
            # An own-line comment inside a statement cannot stay there: it moves above it.
            slot.leading.append(comment)
    return top, placed


def format_file(task_file: model.TaskFile) -> str:
    """The whole file in canonical form, comments kept, ending with one newline ("" if empty)."""
    statements = task_file.statements
    top, placed = _place(statements, task_file.comments)
    out: list[str] = []
    previous_end: int | None = None

    def emit(text: str, start: int, end: int) -> None:
        nonlocal previous_end
        if previous_end is not None and start > previous_end + 1:
            out.append("")
        out.append(text)
        previous_end = end

    pending = list(top)
    for statement, slot in zip(statements, placed, strict=True):
        start = statement.span.line
        while pending and pending[0].span.line < start:
            comment = pending.pop(0)
            emit(_comment(comment), comment.span.line, comment.span.line)
        lines = []
        for comment in slot.leading:
            lines.append(_comment(comment))
        body = format_statement(statement, wrap=bool(slot.child_trailing)).split("\n")
        for index, comment in slot.child_trailing.items():
            body[index] += "  " + _comment(comment)
        if slot.trailing is not None:
            body[-1] += "  " + _comment(slot.trailing)
        lines += body
        emit("\n".join(lines), start, statement.span.end_line or start)
    for comment in pending:
        emit(_comment(comment), comment.span.line, comment.span.line)
    return "\n".join(out) + "\n" if out else ""
