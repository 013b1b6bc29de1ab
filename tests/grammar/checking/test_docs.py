"""The examples of docs/language.md are real: they parse, match the shipped files, and print as shown."""

from __future__ import annotations

import re

from typer.testing import CliRunner

from cli.main import app
from ktdsl.grammar.parser import parse_file, parse_text
from ktdsl.grammar.program import PRELUDE
from tests.grammar.support import ROOT

DOC = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
BLOCKS = re.findall(r"```\n(.*?)```", DOC, flags=re.S)


def test_coffee_example_is_tasks_coffee():
    example = next(b for b in BLOCKS if b.startswith("% tasks/coffee.kt"))
    assert parse_text(example).statements == parse_file(ROOT / "tasks" / "coffee.kt").statements


def test_world_rules_example_is_the_prelude():
    example = next(b for b in BLOCKS if b.startswith("on start"))
    assert parse_text(example).statements == parse_file(PRELUDE).statements


def test_check_example_prints_as_documented(monkeypatch):
    example = next(b for b in BLOCKS if b.startswith("$ kt check"))
    command, expected = example.split("\n", 1)
    monkeypatch.chdir(ROOT)
    result = CliRunner().invoke(app, command.split()[2:])
    assert result.exit_code == 1
    assert result.stderr == expected
