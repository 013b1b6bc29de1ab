"""Write-back: learned statements replace only the marked block; the user's bytes never change."""

from __future__ import annotations

import os

import pytest

from ktdsl.errors import KtSemanticError
from ktdsl.grammar.formatter import format_file
from ktdsl.grammar.model import Atom, Child, Compound, Const, Primitive, Schema, StateVar
from ktdsl.grammar.parser import parse_file, parse_text
from ktdsl.grammar.writeback import BEGIN_MARKER, END_MARKER, read_learned, render_learned, write_learned

USER_TEXT = """%  My pouring task   (odd spacing is mine to keep)
scene   "../scenes/kitchen.xml" .
task add(water).     % the root

schema(add(Obj),[(take(Obj),hand.free),(pour(Obj),Obj.taken)],Obj.used).
open take(Obj)->Obj.taken.
open pour(Obj) -> Obj.used.   % pour into the cup
"""


def water(name: str, *args: str) -> Compound:
    return Compound(functor=name, args=tuple(Atom(name=a) for a in args))


def learned(goal_z: float) -> list:
    """A learned take(water): three segments, with floats that need rounding."""
    return [
        Schema(
            head=water("take", "water"),
            children=(
                Child(behavior=water("foa1", "water"), releaser=Const(value=True)),
                Child(behavior=water("noa2", "water"), releaser=StateVar(subject=Atom(name="foa1"), attribute="done")),
                Child(behavior=water("grip3", "close"), releaser=StateVar(subject=Atom(name="noa2"), attribute="done")),
            ),
            post=StateVar(subject=Atom(name="water"), attribute="taken"),
        ),
        Primitive(head=water("foa1", "water"), motion="linear", frame="water", duration=3.123456,
                  goal=(0.02, -0.0000001, goal_z, 1.0, 0.0, 0.0, 0.0)),
        Primitive(head=water("noa2", "water"), motion="dmp", frame="water", duration=2.4,
                  start=(0.02, 0.0, goal_z, 1.0, 0.0, 0.0, 0.0), goal=(0.0, 0.0, 0.02, 1.0, 0.0, 0.0, 0.0),
                  weights=tuple(tuple(float(i * j) / 7 for j in range(12)) for i in range(6))),
        Primitive(head=water("grip3", "close"), motion="gripper", command="close"),
    ]


def test_learned_part_is_added_twice_without_touching_the_user_text(tmp_path):
    path = tmp_path / "pour.kt"
    path.write_bytes(USER_TEXT.encode())
    first = write_learned(path, learned(0.15))
    assert first.old_text == USER_TEXT
    assert first.new_text.startswith(USER_TEXT)
    assert first.new_text == USER_TEXT + "\n" + render_learned(learned(0.15))
    assert path.read_text() == first.new_text

    # A second teaching with different data replaces only the block.
    second = write_learned(path, learned(0.25))
    assert second.new_text.startswith(USER_TEXT)
    assert "0.2500" in second.new_text and "0.1500" not in second.new_text

    # The same data again gives byte-identical text, and the file is not rewritten.
    before = os.stat(path).st_mtime_ns
    third = write_learned(path, learned(0.25))
    assert third.new_text == third.old_text == second.new_text
    assert os.stat(path).st_mtime_ns == before

    parsed = parse_file(path)
    assert len(parsed.statements) == 5 + 4
    assert parsed.statements[5] == learned(0.25)[0]


def test_block_in_the_middle_keeps_the_text_after_it(tmp_path):
    path = tmp_path / "t.kt"
    text = f"task a.\n{BEGIN_MARKER}\nopen old -> x.y.\n{END_MARKER}\n% after\nopen a -> x.y.\n"
    path.write_text(text)
    result = write_learned(path, learned(0.1))
    head, rest = result.new_text.split(BEGIN_MARKER, 1)
    assert head == "task a.\n"
    assert rest.endswith(f"{END_MARKER}\n% after\nopen a -> x.y.\n")
    assert "open old" not in result.new_text


def test_rendered_block_is_canonical(tmp_path):
    path = tmp_path / "t.kt"
    path.write_text(format_file(parse_text(USER_TEXT)))
    result = write_learned(path, learned(0.15))
    assert format_file(parse_text(result.new_text)) == result.new_text


def test_unbalanced_markers_are_refused_and_the_file_is_kept(tmp_path):
    path = tmp_path / "t.kt"
    text = f"task a.\n{BEGIN_MARKER}\nopen b -> x.y.\n"
    path.write_text(text)
    with pytest.raises(KtSemanticError, match="exactly one begin marker") as raised:
        write_learned(path, learned(0.1))
    assert raised.value.location.line == 2
    assert path.read_text() == text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.kt"]


def test_floats_use_fixed_precision():
    text = render_learned(learned(0.15)[1:2])
    assert "duration: 3.1235" in text
    assert "[0.0200, 0.0000, 0.1500, 1.0000, 0.0000, 0.0000, 0.0000]" in text


def test_read_learned_gives_back_what_was_written(tmp_path):
    path = tmp_path / "t.kt"
    path.write_text(USER_TEXT)
    assert read_learned(path) == ()
    write_learned(path, learned(0.15))
    assert read_learned(path) == parse_text(render_learned(learned(0.15))).statements
    assert read_learned(path)[0] == learned(0.15)[0]
