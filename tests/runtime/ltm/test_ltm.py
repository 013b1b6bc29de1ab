"""LTM queries: most specific declaration, instantiation, Algorithm 1's updates, learned statements."""

import pytest

from ktdsl.errors import KtError
from ktdsl.grammar.formatter import format_statement
from ktdsl.runtime.interface import SegmentKind
from ktdsl.runtime.ltm import NodeKind, segment_head
from ktdsl.runtime.terms import condition_text, term_text
from tests.runtime.build import COFFEE, cond, ltm, motion, open_task, schema, term


def test_abstract_schema_instantiates_children_releasers_and_post():
    exp = ltm(COFFEE, "preparecoffee").resolve(term("add(water)"))
    assert exp.kind is NodeKind.ABSTRACT
    assert [(term_text(c.behaviour), condition_text(c.releaser)) for c in exp.children] == [
        ("take(water)", "hand.free"), ("pour(water)", "water.taken")]
    assert condition_text(exp.post) == "water.used"


def test_open_task_is_concrete():
    exp = ltm(COFFEE, "preparecoffee").resolve(term("take(coffee)"))
    assert exp.kind is NodeKind.OPEN and condition_text(exp.post) == "coffee.taken"


def test_ground_beats_variable_and_schema_beats_open():
    statements = [
        open_task("take(Obj)", "Obj.taken"),
        schema("take(Obj)", [("grab(Obj)", "true")], "Obj.taken"),
        schema("take(water)", [("grab2(water)", "true")], "water.taken"),
        open_task("take(cup)", "cup.taken"),
        open_task("grab(Obj)", "Obj.held"),
    ]
    mem = ltm(statements, "take(water)")
    assert term_text(mem.resolve(term("take(water)")).children[0][0]) == "grab2(water)"
    assert term_text(mem.resolve(term("take(jar)")).children[0][0]) == "grab(jar)"
    assert mem.resolve(term("take(cup)")).kind is NodeKind.OPEN


def test_unknown_behaviour_lists_known_heads():
    with pytest.raises(KtError, match=r"stir\(cup\).*known heads: add\(Obj\)"):
        ltm(COFFEE, "preparecoffee").resolve(term("stir(cup)"))


def test_learned_schema_replaces_open_task_and_statements_are_ordered():
    mem = ltm(COFFEE, "preparecoffee")
    post = mem.resolve(term("take(water)")).post
    first = segment_head(mem.next_segment_name("foa"), "water")
    second = segment_head(mem.next_segment_name("grip"), "close")
    mem.learn_segment(term("take(water)"), post, first, cond("true"), motion(SegmentKind.FOA, "water"))
    mem.learn_segment(term("take(water)"), post, second, cond("foa1.done"),
                      motion(SegmentKind.GRIPPER, "close"))
    exp = mem.resolve(term("take(water)"))
    assert exp.kind is NodeKind.ABSTRACT
    assert mem.resolve(term("take(coffee)")).kind is NodeKind.OPEN
    assert mem.resolve(term("foa1(water)")).kind is NodeKind.SEGMENT
    learned = mem.learned_statements()
    assert [term_text(s.head) for s in learned] == ["take(water)", "foa1(water)", "grip2(close)"]
    assert [(term_text(c.behavior), condition_text(c.releaser)) for c in learned[0].children] == [
        ("foa1(water)", "true"), ("grip2(close)", "foa1.done")]
    assert format_statement(learned[2]) == "primitive grip2(close) = gripper(command: close)."


def test_segment_counter_continues_after_the_largest_in_ltm():
    statements = [*COFFEE, schema("take(water)", [("foa3(water)", "true"), ("noa7(water)", "foa3.done")],
                                  "water.taken")]
    assert ltm(statements, "preparecoffee").next_segment_name("foa") == "foa8"

