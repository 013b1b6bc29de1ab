"""``kt studio``'s input errors, before any page is served: a clear message and exit 1 or 2, never a traceback."""

from __future__ import annotations

from pathlib import Path

from typer.testing import CliRunner

from cli.main import app

ROOT = Path(__file__).resolve().parents[3]
runner = CliRunner()


def test_a_missing_task_file_exits_1_with_its_name(tmp_path):
    result = runner.invoke(app, ["studio", str(tmp_path / "nope.kt")])
    assert result.exit_code == 1
    assert "nope.kt: no such task file" in result.output


def test_a_library_without_a_task_or_scene_is_refused(tmp_path):
    result = runner.invoke(app, ["studio", str(ROOT / "tasks" / "lib" / "drinks.kt")])
    assert result.exit_code == 1
    assert "needs a `task` and a `scene`" in result.output


def test_a_bad_port_is_a_usage_error():
    result = runner.invoke(app, ["studio", str(ROOT / "tasks" / "tea.kt"), "--port", "70000"])
    assert result.exit_code == 2
    assert "not a TCP port" in result.output



def test_an_address_that_is_not_this_machines_fails_at_once_with_the_reason():
    # viser alone would wait for ever: it retries the next port on any bind error. (192.0.2.1 is TEST-NET-1:
    # a literal address, so no name lookup, and never one of this machine's.)
    result = runner.invoke(app, ["studio", str(ROOT / "tasks" / "tea.kt"), "--host", "192.0.2.1", "--port", "8123"])
    assert result.exit_code == 1, result.output
    assert "cannot serve on 192.0.2.1:8123: Cannot assign requested address" in result.output
