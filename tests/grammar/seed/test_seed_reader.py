"""The Prolog reader (ktdsl/grammar/seed/prolog.lark): terms, operators, clauses, located syntax errors."""

import pytest

from ktdsl.errors import KtSyntaxError
from ktdsl.grammar.seed.reader import (
    PlAtom,
    PlCompound,
    PlList,
    PlNumber,
    PlStateVar,
    PlString,
    PlVar,
    read_clauses,
)


def test_facts_rules_and_directives_with_their_lines():
    clauses = read_clauses(':- dynamic schema/2.\nschema(a, []).\nserve(X) :-\n    foo(X), !.\n')
    assert [(c.kind, c.line, c.end_line) for c in clauses] == [("directive", 1, 1), ("fact", 2, 2), ("rule", 3, 4)]
    assert clauses[1].head == PlCompound("schema", (PlAtom("a"), PlList(())))
    assert clauses[2].head == PlCompound("serve", (PlVar("X"),))


def test_seed_condition_forms():
    (clause,) = read_clauses('c(["TRUE", kukahand.free, -OBJ.taken, [obj|attr], [kukaExecute(a2, tea)|done]]).')
    assert clause.head.args[0] == PlList((
        PlString("TRUE"),
        PlStateVar("kukahand", "free"),
        PlCompound("-", (PlStateVar("OBJ", "taken"),)),
        PlList((PlAtom("obj"),), PlAtom("attr")),
        PlList((PlCompound("kukaExecute", (PlAtom("a2"), PlAtom("tea"))),), PlAtom("done")),
    ))


def test_operators_follow_iso_precedence():
    (clause,) = read_clauses("r :- a, b ; \\+ c, X is 1 + 2 * -3.")
    body = clause.text.split(":-")[1]
    assert body.strip().endswith("-3.")
    (fact,) = read_clauses("t(1 + 2 * 3, 'quoted atom', _15315, 0.5).")
    one_plus = PlCompound("+", (PlNumber(1), PlCompound("*", (PlNumber(2), PlNumber(3)))))
    assert fact.head.args == (one_plus, PlAtom("quoted atom"), PlVar("_15315"), PlNumber(0.5))


def test_comments_are_skipped():
    clauses = read_clauses("% line\n/* block\n  comment */ a. % trailing\nb.")
    assert [c.head for c in clauses] == [PlAtom("a"), PlAtom("b")]


@pytest.mark.parametrize(("text", "where", "expected"), [
    ("schema(a, [b).\n", (1, 13), "unexpected ')'"),
    ("schema(a, [])\nschema(b, []).\n", (2, 1), "expected '.'"),
    ("schema(a, [])", (1, 14), "unexpected end of file"),
])
def test_syntax_errors_are_located(text, where, expected):
    with pytest.raises(KtSyntaxError) as caught:
        read_clauses(text, "ltm.prolog")
    assert (caught.value.location.line, caught.value.location.column) == where
    assert expected in caught.value.message
    assert caught.value.render().startswith(f"ltm.prolog:{where[0]}:{where[1]}: Prolog syntax error")


def test_leaves_of_different_kinds_never_compare_equal():
    assert PlAtom("a") == PlAtom("a")
    assert PlAtom("a") != PlVar("a") and PlAtom("TRUE") != PlString("TRUE")
    assert repr(PlVar("Obj")) == "PlVar(name='Obj')"
