"""Golden corpus of mistakes: each file has one distinct error; `kt check` prints the exact message."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from cli.main import app
from tests.grammar.support import GOLDEN, ROOT, check_golden

INVALID = sorted((GOLDEN / "invalid").glob("*.kt"))
WARNINGS = sorted((GOLDEN / "warnings").glob("*.kt"))


def _check(path, monkeypatch):
    # Run from the repository root with a relative path, so messages are the same on every machine.
    monkeypatch.chdir(ROOT)
    return CliRunner().invoke(app, ["check", str(path.relative_to(ROOT))])


def test_corpus_is_large_enough():
    assert len(INVALID) >= 30


@pytest.mark.parametrize("path", INVALID, ids=lambda p: p.stem)
def test_invalid_file(path, monkeypatch, update_golden):
    result = _check(path, monkeypatch)
    assert result.exit_code == 1
    assert "Traceback" not in result.stderr + result.stdout
    assert result.stdout == ""
    check_golden(path.with_suffix(".expected"), result.stderr, update_golden)
    # Exactly one mistake per file: one located error, then the summary.
    assert result.stderr.count(": error: ") == 1
    assert result.stderr.endswith("1 error, 0 warnings\n")


@pytest.mark.parametrize("path", WARNINGS, ids=lambda p: p.stem)
def test_warning_file(path, monkeypatch, update_golden):
    result = _check(path, monkeypatch)
    assert result.exit_code == 0
    assert result.stdout.endswith("ok (1 warning)\n")
    check_golden(path.with_suffix(".expected"), result.stderr, update_golden)
    assert ": warning: " in result.stderr

