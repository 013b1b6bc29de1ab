"""``kt diff``: two files, stdin, JSON, and as git's external diff driver (README)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from cli.main import app
from tests.grammar.formatting.test_learned_diff import NEW, OLD
from tests.grammar.support import ROOT

runner = CliRunner()


@pytest.fixture
def versions(tmp_path):
    old, new = tmp_path / "old.kt", tmp_path / "new.kt"
    old.write_text(OLD)
    new.write_text(NEW)
    return old, new


def test_two_files(versions):
    old, new = versions
    result = runner.invoke(app, ["diff", str(old), str(new)])
    assert result.exit_code == 0
    assert "pour(water): 1 -> 2 segments (+1)" in result.stdout
    assert "0.1000" not in result.stdout  # no number rows


def test_one_side_from_stdin(versions):
    old, new = versions
    result = runner.invoke(app, ["diff", "-", str(new)], input=OLD)
    assert result.exit_code == 0
    assert result.stdout.startswith(f"--- <stdin>\n+++ {new}\ntake(water): 3 segments\n")


def test_json(versions):
    old, new = versions
    result = runner.invoke(app, ["diff", str(old), str(new), "--format", "json"])
    document = json.loads(result.stdout)
    assert [s["head"] for s in document["subtasks"]] == ["take(water)", "pour(water)"]
    assert document["subtasks"][1]["new_count"] == 2


def test_usage_and_input_errors(versions, tmp_path):
    old, _ = versions
    assert runner.invoke(app, ["diff", str(old)]).exit_code == 2
    assert runner.invoke(app, ["diff", "-", "-"], input="").exit_code == 2
    bad = tmp_path / "bad.kt"
    bad.write_text("task a\n")
    result = runner.invoke(app, ["diff", str(old), str(bad)])
    assert result.exit_code == 1 and f"{bad}:" in result.stderr


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_git_external_diff_driver(tmp_path):
    """The README's setup: `*.kt diff=kt` and diff.kt.command = kt diff."""
    repo = tmp_path / "repo"
    repo.mkdir()
    env = {**os.environ, "PYTHONPATH": str(ROOT), "GIT_CONFIG_NOSYSTEM": "1", "HOME": str(tmp_path)}

    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=repo, env=env, check=True, capture_output=True, text=True).stdout

    git("init", "-q")
    git("config", "user.email", "t@example.com")
    git("config", "user.name", "t")
    git("config", "diff.kt.command", f"{sys.executable} -m cli.main diff")
    (repo / ".gitattributes").write_text("*.kt diff=kt\n")
    (repo / "pour.kt").write_text(OLD)
    git("add", "-A")
    git("commit", "-qm", "first teaching")
    (repo / "pour.kt").write_text(NEW)
    out = git("diff")
    assert out.startswith("--- a/pour.kt\n+++ b/pour.kt\ntake(water): 3 segments\n")
    assert "  + noa5(cup) linear, 1.50 s, frame cup\n" in out
