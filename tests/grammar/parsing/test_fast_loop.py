"""The parser's own LALR loop against Lark's: the same model, spans and comments, or both refuse.

``parse_text`` drives Lark's table with a loop of its own and goes back to Lark's loop only for
input with an error (whose messages need Lark's parser state), so the two must never disagree.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings

from cli.bench.parse import generate_ltm
from ktdsl.errors import KtError
from ktdsl.grammar import parser
from ktdsl.grammar.model import Node
from tests.fuzzing import FUZZ, mutants

ROOT = Path(__file__).resolve().parents[3]
SOURCES = {
    str(path.relative_to(ROOT)): path.read_text(encoding="utf-8")
    for folder in ("tasks", "tests")
    for path in sorted((ROOT / folder).rglob("*.kt"))
}


def _with_positions(value: object) -> object:
    """The node tree with every span and comment (model equality ignores spans)."""
    if isinstance(value, Node):
        fields = {name: _with_positions(getattr(value, name)) for name in type(value).model_fields}
        return type(value).__name__, tuple(value.span), fields
    if isinstance(value, tuple):
        return tuple(_with_positions(item) for item in value)
    return type(value).__name__, value


def _outcome(lalr_loop, text: str) -> object:
    try:
        return _with_positions(parser._model(lalr_loop, text, "<t>"))
    except KtError as error:
        return "refused", str(error)
    except (parser._NotParsed, parser.UnexpectedInput):
        return "refused", "syntax"


def _assert_same(text: str) -> None:
    with parser._LOCK:
        assert _outcome(parser._FAST.parse, text) == _outcome(parser._PARSER.parse, text)


@pytest.mark.parametrize("name", sorted(SOURCES))
def test_every_bundled_and_corpus_file_parses_the_same_in_both_loops(name):
    _assert_same(SOURCES[name])


def test_the_bench_text_parses_the_same_in_both_loops():
    _assert_same(generate_ltm(50))


@settings(FUZZ, max_examples=150)
@given(text=mutants(sorted(SOURCES.values())))
def test_mutated_files_parse_the_same_or_are_refused_by_both(text):
    _assert_same(text)


@pytest.mark.parametrize(
    "text",
    [
        "on schema(task), near(on): true.false, ~open.done.\n",  # keywords as atoms, joined with ( and .
        "task t.schema(a, [], true).\n",  # `t.schema` where no state variable fits
        "primitive p(x) = dmp(frame: water, duration: 2, start: [0, 0, 0, 1, 0, 0, 0], weights: [[1.5, -2e-3]]).\n",
        'include "a\\"b.kt". % a comment\n  % another\r\nscene "s.xml".\n',
        "open take (Obj , cup) -> Obj . taken & hand .free | ~(x.y).\nexpect poured(water, cup) >= 0.8.\n",
        "on start: assign(pour(water)). param proximity_radius = 0.12. param name = \"x\". param on = true.\n",
    ],
)
def test_the_fast_loop_parses_what_its_tokenizer_hands_over(text):
    with parser._LOCK:
        fast = _outcome(parser._FAST.parse, text)
        assert fast[0] != "refused"
        assert fast == _outcome(parser._PARSER.parse, text)
