"""Importance weights in the language: parsed, kept by the formatter (but the default 1), checked > 0."""

import pytest

from ktdsl.grammar.checker import Severity, check_file
from ktdsl.grammar.formatter import format_file
from ktdsl.grammar.parser import parse_text

WEIGHTED = "schema(job, [(a(x), true, 2), (b(x), a.ok, 0.5), (c(x), true, 1)], false).\n"


def test_weights_are_parsed_and_default_to_one():
    schema = parse_text(WEIGHTED).statements[0]
    assert [c.weight for c in schema.children] == [2.0, 0.5, 1.0]
    assert parse_text("schema(job, [(c(x), true)], false).").statements[0].children[0].weight == 1.0


def test_fmt_keeps_weights_and_drops_the_default():
    formatted = format_file(parse_text(WEIGHTED))
    assert formatted == "schema(job, [(a(x), true, 2), (b(x), a.ok, 0.5), (c(x), true)], false).\n"
    assert parse_text(formatted).statements == parse_text(WEIGHTED).statements
    assert format_file(parse_text(formatted)) == formatted


@pytest.mark.parametrize("weight", ["0", "-1", "-0.5", "1e999"])
def test_check_rejects_weights_that_are_not_positive_and_finite(tmp_path, weight):
    path = tmp_path / "w.kt"
    path.write_text(f"schema(job, [(a, true), (b, true, {weight})], false).\nopen a -> a.ok.\nopen b -> b.ok.\n")
    errors = [d for d in check_file(path) if d.severity is Severity.ERROR]
    assert len(errors) == 1
    assert "an importance weight is a finite number > 0" in errors[0].message
    assert (errors[0].location.line, errors[0].location.column) == (1, 25)


def test_check_accepts_positive_weights(tmp_path):
    path = tmp_path / "w.kt"
    path.write_text("schema(job, [(a, true, 3), (b, true, 0.25)], false).\nopen a -> a.ok.\nopen b -> b.ok.\n")
    assert check_file(path) == []
