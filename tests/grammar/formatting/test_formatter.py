"""The formatter: round trips over real files, golden output, idempotence, fixed-precision floats."""

from __future__ import annotations

from pathlib import Path

import pytest

from ktdsl.grammar.formatter import format_condition, format_file, format_float, format_statement
from ktdsl.grammar.model import And, Atom, Not, Or, StateVar
from ktdsl.grammar.parser import parse_file, parse_text
from ktdsl.grammar.program import PRELUDE
from tests.grammar.support import FIXTURES, GOLDEN, ROOT, check_golden

TASKS = sorted((ROOT / "tasks").rglob("*.kt"))
CORPUS = [*TASKS, PRELUDE, *sorted(FIXTURES.glob("*.kt"))]


def _id(path: Path) -> str:
    return str(path.relative_to(ROOT))


@pytest.mark.parametrize("path", CORPUS, ids=_id)
def test_round_trip(path):
    parsed = parse_file(path)
    formatted = format_file(parsed)
    reparsed = parse_text(formatted, str(path))
    assert format_file(reparsed) == formatted
    # Floats in primitives are rounded to 4 decimals; everything else must survive exactly.
    assert reparsed == parse_text(format_file(reparsed), str(path))
    if path.parent.name != "fixtures":
        assert reparsed == parsed


@pytest.mark.parametrize("path", [*TASKS, PRELUDE], ids=_id)
def test_shipped_files_are_formatted(path):
    assert format_file(parse_file(path)) == path.read_text(encoding="utf-8")


@pytest.mark.parametrize("path", sorted(FIXTURES.glob("*.kt")), ids=_id)
def test_golden_format(path, update_golden):
    check_golden(GOLDEN / "format" / f"{path.stem}.expected", format_file(parse_file(path)), update_golden)


def test_comments_survive_formatting():
    text = "% a\ntask x.   % b\n\n\n% c\nopen x -> y.z.% d\n% e"
    formatted = format_file(parse_text(text))
    assert formatted == "% a\ntask x.  % b\n\n% c\nopen x -> y.z.  % d\n% e\n"


def test_trailing_comment_inside_a_schema_stays_on_its_child():
    text = "schema(a, [(b, true), % first\n (c, true)], true).\nopen b -> x.y.\nopen c -> x.y.\n"
    formatted = format_file(parse_text(text))
    assert formatted.splitlines()[0] == "schema(a, [(b, true),  % first"
    assert format_file(parse_text(formatted)) == formatted


def test_long_schema_wraps_one_child_per_line():
    children = ", ".join(f"(step{i}(water), step{i - 1}.done)" for i in range(1, 6))
    formatted = format_file(parse_text(f"schema(long(water), [{children}], water.used)."))
    lines = formatted.splitlines()
    assert len(lines) == 5
    assert all(line.startswith(" " * len("schema(long(water), [")) for line in lines[1:])


def test_conditions_keep_only_needed_parentheses():
    x, y, z = (StateVar(subject=Atom(name=n), attribute="s") for n in "xyz")
    assert format_condition(Or(operands=(And(operands=(x, y)), z))) == "x.s & y.s | z.s"
    assert format_condition(And(operands=(Or(operands=(x, y)), z))) == "(x.s | y.s) & z.s"
    assert format_condition(And(operands=(x, And(operands=(y, z))))) == "x.s & (y.s & z.s)"
    assert format_condition(Not(operand=Or(operands=(x, y)))) == "~(x.s | y.s)"


def test_floats_have_fixed_precision_and_no_negative_zero():
    assert format_float(-0.00001) == "0.0000"
    assert format_float(-0.00005) == "-0.0001"
    assert format_float(2.4) == "2.4000"
    (primitive,) = parse_text("primitive a(b) = linear(frame: b, duration: 1, goal: [-0.0, 1e-5, 3]).").statements
    assert format_statement(primitive) == (
        "primitive a(b) = linear(frame: b, duration: 1.0000, goal: [0.0000, 0.0000, 3.0000])."
    )
