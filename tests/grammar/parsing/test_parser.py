"""The parser: model built from text, positions, comments, keywords as atoms, syntax errors."""

from __future__ import annotations

import pytest

from ktdsl.errors import KtSemanticError, KtSyntaxError
from ktdsl.grammar import model
from ktdsl.grammar.parser import parse_file, parse_text


def test_schema_builds_the_model_with_positions():
    text = "% add\nschema(add(Obj), [(take(Obj), hand.free),\n    (pour(Obj), Obj.taken)], Obj.used).\n"
    (schema,) = parse_text(text, "a.kt").statements
    assert isinstance(schema, model.Schema)
    assert schema.head == model.Compound(functor="add", args=(model.Var(name="Obj"),))
    assert [c.behavior for c in schema.children] == [
        model.Compound(functor="take", args=(model.Var(name="Obj"),)),
        model.Compound(functor="pour", args=(model.Var(name="Obj"),)),
    ]
    assert schema.children[1].releaser == model.StateVar(subject=model.Var(name="Obj"), attribute="taken")
    assert schema.post == model.StateVar(subject=model.Var(name="Obj"), attribute="used")
    assert (schema.span.path, schema.span.line, schema.span.column, schema.span.end_line) == ("a.kt", 2, 1, 3)
    assert (schema.children[1].span.line, schema.children[1].span.column) == (3, 5)
    assert (schema.post.span.line, schema.post.span.column) == (3, 30)


def test_condition_precedence_not_over_and_over_or():
    (schema,) = parse_text("schema(a, [(b, ~x.y & z.w | q.r)], true).").statements
    releaser = schema.children[0].releaser
    x, z, q = (model.StateVar(subject=model.Atom(name=n), attribute=a) for n, a in (("x", "y"), ("z", "w"), ("q", "r")))
    assert releaser == model.Or(operands=(model.And(operands=(model.Not(operand=x), z)), q))
    assert schema.post == model.Const(value=True)


def test_statements_of_every_kind():
    text = """include "lib/a.kt".
param proximity_radius = 0.1.
param perception_rate = 30.
task add(water).
open take(Obj) -> Obj.taken.
primitive grip3(close) = gripper(command: close).
primitive foa1(water) = linear(frame: water, duration: 2, goal: [0, 0, 0.1, 1, 0, 0, 0]).
on gripper(close), near(Obj): Obj.taken, ~hand.free.
on say(i, add, Obj): assign(add(Obj)).
"""
    statements = parse_text(text).statements
    assert statements[0] == model.Include(path="lib/a.kt")
    assert statements[1] == model.Param(name="proximity_radius", value=0.1)
    assert isinstance(statements[2].value, int)
    assert statements[3] == model.TaskDecl(root=model.Compound(functor="add", args=(model.Atom(name="water"),)))
    assert isinstance(statements[4], model.OpenTask)
    assert statements[5] == model.Primitive(head=statements[5].head, motion="gripper", command="close")
    linear = statements[6]
    assert linear.frame == "water" and linear.duration == 2.0
    assert linear.goal == (0.0, 0.0, 0.1, 1.0, 0.0, 0.0, 0.0)
    rule = statements[7]
    assert isinstance(rule, model.Rule)
    assert rule.event == model.Compound(functor="gripper", args=(model.Atom(name="close"),))
    assert [e.action for e in rule.effects] == ["set", "clear"]
    assert statements[8].effects[0].behavior == model.Compound(functor="add", args=(model.Var(name="Obj"),))


def test_keywords_are_atoms_where_no_keyword_can_stand():
    (task, rule) = parse_text("task a(open, task, true). on gripper(open): x.y.").statements
    assert task.root.args == (model.Atom(name="open"), model.Atom(name="task"), model.Atom(name="true"))
    assert rule.event.args == (model.Atom(name="open"),)


def test_comments_are_collected_own_line_and_trailing():
    parsed = parse_text("% head\ntask a.  % root\n  % indented own-line\n")
    assert [(c.text, c.trailing, c.span.line) for c in parsed.comments] == [
        (" head", False, 1),
        (" root", True, 2),
        (" indented own-line", False, 3),
    ]


def test_strings_unescape():
    (include,) = parse_text(r'include "a \"b\" \\ c.kt".').statements
    assert include.path == 'a "b" \\ c.kt'


@pytest.mark.parametrize(
    ("text", "line", "column", "fragment"),
    [
        ("task a\ntask b.", 1, 7, "missing '.'"),
        ("schema(a, [(b)], true).", 1, 14, "missing releaser"),
        ("schema(a, [(b, x.y)], true)).", 1, 28, "unbalanced ')'"),
        ("open a -> x.Y.", 1, 13, "write 'y'"),
        ("task a.\n  #", 2, 3, "unexpected character '#'"),
    ],
)
def test_syntax_errors_are_located(text, line, column, fragment):
    with pytest.raises(KtSyntaxError) as raised:
        parse_text(text, "f.kt")
    error = raised.value
    assert (error.location.path, error.location.line, error.location.column) == ("f.kt", line, column)
    assert fragment in error.message
    rendered = error.render().splitlines()
    assert rendered[0].startswith(f"f.kt:{line}:{column}: ")
    assert rendered[2].index("^") == len("    ") + column - 1


def test_malformed_primitive_is_a_located_semantic_error():
    with pytest.raises(KtSemanticError) as raised:
        parse_text("primitive a(b) = dmp(frame: water, weights: [1, 2]).")
    assert raised.value.location.column == 36
    assert "weights" in raised.value.message


def test_parse_file_keeps_the_path_as_given(tmp_path):
    path = tmp_path / "t.kt"
    path.write_text("task a.\n")
    assert parse_file(path).statements[0].span.path == str(path)
    with pytest.raises(KtSyntaxError, match="no such task file"):
        parse_file(tmp_path / "missing.kt")


def test_span_is_immutable_equal_to_any_span_and_survives_pickle_and_copy():
    import copy
    import pickle

    span = parse_text("\n  task foo.\n", "t.kt").statements[0].span
    assert (span.path, span.line, span.column, span.end_line) == ("t.kt", 2, 3, 2)
    assert span == model.Span() and hash(span) == hash(model.Span("other.kt", 9, 9))
    with pytest.raises(AttributeError):
        span.line = 3  # type: ignore[misc]
    for clone in (pickle.loads(pickle.dumps(span)), copy.deepcopy(span)):
        assert (clone.path, clone.line, clone.column, clone.end_line) == ("t.kt", 2, 3, 2)


def test_a_parse_leaves_the_garbage_collector_as_it_found_it():
    import gc

    assert gc.isenabled()
    parse_text("task foo.")
    assert gc.isenabled() and gc.get_freeze_count() == 0
    gc.disable()
    try:
        parse_text("task foo.")
        assert not gc.isenabled()
    finally:
        gc.enable()
