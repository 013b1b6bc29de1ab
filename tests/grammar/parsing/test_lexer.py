"""The tokenizer: positions, keywords by parser state, comments handed to the callback."""

from __future__ import annotations

import pytest

from ktdsl.errors import KtSyntaxError
from ktdsl.grammar.lexer import _TOKEN, KEYWORDS, PUNCTUATION
from ktdsl.grammar.parser import parse_text


def test_every_lexical_class_is_matched_whole():
    cases = {
        "% a comment": "COMMENT",
        "hand_free2": "NAME",
        "-3.25e-2": "NUMBER",
        '"a \\" b"': "STRING",
        "->": "ARROW",
    }
    for text, group in cases.items():
        match = _TOKEN.match(text)
        assert (match.lastgroup, match.group()) == (group, text)


def test_punctuation_and_keywords_name_the_grammar_terminals():
    from ktdsl.grammar.parser import _PARSER

    terminals = {t.name for t in _PARSER.terminals}
    assert set(PUNCTUATION.values()) <= terminals
    assert set(KEYWORDS.values()) <= terminals


def test_positions_count_lines_and_columns():
    parsed = parse_text("\n\n   task\tfoo(\n  Bar).\n")
    (task,) = parsed.statements
    assert (task.span.line, task.span.column, task.span.end_line) == (3, 4, 4)
    assert (task.root.args[0].span.line, task.root.args[0].span.column) == (4, 3)


def test_keyword_is_an_atom_where_only_an_atom_fits():
    (rule,) = parse_text("on schema(task), near(on): true.false.").statements
    assert rule.event.args[0].name == "task"
    assert rule.guards[0].args[0].name == "on"
    assert (rule.effects[0].var.subject.name, rule.effects[0].var.attribute) == ("true", "false")


def test_unknown_character_is_located():
    with pytest.raises(KtSyntaxError) as raised:
        parse_text("task a.\nopen b -> c.d @ e.f.\n")
    assert (raised.value.location.line, raised.value.location.column) == (2, 15)
    assert "unexpected character '@'" in raised.value.message


def test_spaced_functor_and_state_variable_mean_the_same():
    compact = parse_text("open take(Obj, cup) -> Obj.taken & hand.free.")
    spaced = parse_text("open take (Obj , cup) -> Obj . taken & hand .free.")
    assert spaced == compact
    open_task = compact.statements[0]
    assert open_task.post.operands[1].subject.span.column == 36


@pytest.mark.parametrize(
    ("text", "line", "column"),
    [("task a.\n\n   @ b.", 3, 4), ("task a.   \n\t!x", 2, 2), ("\n\n\n   'x'", 4, 4), ('task a. % c\n  "abc', 2, 3)],
)
def test_bad_character_after_blank_lines_and_indentation_is_located(text, line, column):
    # The tokenizer matches the whitespace before a token with it; the error points past it.
    with pytest.raises(KtSyntaxError) as raised:
        parse_text(text)
    assert (raised.value.location.line, raised.value.location.column) == (line, column)
