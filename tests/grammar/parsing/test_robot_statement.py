"""``robot "panda".``: parsed, printed back by ``kt fmt``, one per program and only in the root file."""

from __future__ import annotations

from ktdsl.grammar.checker import check_file
from ktdsl.grammar.formatter import format_file
from ktdsl.grammar.model import Robot
from ktdsl.grammar.parser import parse_text
from ktdsl.grammar.program import load_program

TASK = 'robot  "panda" .\ntask t.\nopen t -> t.done.\n'


def format_text(text: str) -> str:
    return format_file(parse_text(text))


def test_robot_parses_and_formats_canonically():
    (robot, *_) = parse_text(TASK).statements
    assert robot == Robot(name="panda") and robot.span.line == 1
    formatted = format_text(TASK)
    assert formatted.startswith('robot "panda".\n')
    assert format_text(formatted) == formatted
    # `robot` stays an ordinary atom where a statement cannot start.
    assert parse_text("task robot.\nopen robot -> robot.done.\n").statements[0].root.name == "robot"


def test_the_program_names_its_robot_and_the_checker_allows_one(tmp_path):
    path = tmp_path / "t.kt"
    path.write_text(TASK, encoding="utf-8")
    assert load_program(path).robot == "panda"
    assert [d.message for d in check_file(path)] == []
    path.write_text(TASK + 'robot "fr3".\n', encoding="utf-8")
    (twice,) = check_file(path)
    assert twice.message == f"a program runs on one robot; the first is declared at {path}:1:1"
    library = tmp_path / "lib.kt"
    library.write_text('robot "fr3".\n', encoding="utf-8")
    path.write_text('include "lib.kt".\ntask t.\nopen t -> t.done.\n', encoding="utf-8")
    assert [d.message for d in check_file(path)] == [
        "only the root file declares the robot; this file is included by another"
    ]
    assert load_program(path).robot is None
