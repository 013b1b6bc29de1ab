"""The parser's nodes, built without validating, against pydantic's validated build of the same fields.

The callbacks hand every node's fields to a builder of ``parser`` that stores them as pydantic
would (``parser._builder``). Here each builder is swapped for ``model.model_validate``, and every
bundled task, every task file of the tests (the golden corpus among them) and the bench text must
give the same nodes: class, fields in order, each value with its type, the fields set, spans and
comments.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import BaseModel

from cli.bench.parse import generate_ltm
from ktdsl.errors import KtError
from ktdsl.grammar import parser
from ktdsl.grammar.model import Span

ROOT = Path(__file__).resolve().parents[3]
SOURCES = {
    str(path.relative_to(ROOT)): path.read_text(encoding="utf-8")
    for folder in ("tasks", "tests")
    for path in sorted((ROOT / folder).rglob("*.kt"))
}
SOURCES["bench"] = generate_ltm(30)
BUILDERS = {name: value for name, value in vars(parser).items() if callable(value) and hasattr(value, "model")}


def _exact(value: object) -> object:
    """Everything pydantic stores of a node, recursively (model equality ignores spans and types)."""
    if isinstance(value, BaseModel):
        return (
            type(value).__name__,
            tuple((name, _exact(field)) for name, field in value.__dict__.items()),
            sorted(value.__pydantic_fields_set__),
            value.__pydantic_extra__,
            value.__pydantic_private__,
        )
    if isinstance(value, Span):
        return "Span", tuple(value)
    if isinstance(value, tuple | list):
        return type(value).__name__, tuple(_exact(item) for item in value)
    return type(value).__name__, value


def _parsed(text: str) -> object:
    try:
        model = parser.parse_text(text, "<t>")
    except KtError as error:
        return "refused", str(error)
    return _exact(model), _exact(model.comments)


def test_every_node_class_has_a_builder():
    from ktdsl.grammar import model

    nodes = {cls for cls in vars(model).values() if isinstance(cls, type) and issubclass(cls, model.Node)}
    assert {builder.model for builder in BUILDERS.values()} == nodes - {model.Node}


@pytest.mark.parametrize("name", sorted(SOURCES))
def test_built_nodes_are_the_nodes_pydantic_validates(name, monkeypatch):
    built = _parsed(SOURCES[name])
    for builder_name, builder in BUILDERS.items():
        monkeypatch.setattr(parser, builder_name, builder.model.model_validate)
    assert _parsed(SOURCES[name]) == built


def test_fields_left_out_by_the_source_are_not_set():
    task_file = parser.parse_text(
        "on start: hand.free, ~cup.full, assign(pour(water)).\n"
        "primitive grip(open) = gripper(command: open).\n"
    )
    rule, primitive = task_file.statements
    assert [effect.model_fields_set for effect in rule.effects] == [
        {"span", "action", "var"}, {"span", "action", "var"}, {"span", "action", "behavior"}
    ]
    assert primitive.model_fields_set == {"span", "kind", "head", "motion", "command"}
    assert (primitive.frame, primitive.duration, primitive.start) == ("world", 0.0, None)
    assert rule.model_fields_set == set(type(rule).model_fields)
