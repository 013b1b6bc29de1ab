"""``kt check``, ``kt fmt``, ``kt parse`` and ``kt bench parse`` through the Typer app."""

from __future__ import annotations

import json
import shutil

import pytest
from typer.testing import CliRunner

from cli.main import app
from tests.grammar.support import ROOT

runner = CliRunner()


def test_check_bundled_tasks(monkeypatch):
    monkeypatch.chdir(ROOT)
    result = runner.invoke(app, ["check", "tasks/pour.kt", "tasks/coffee.kt", "tasks/tea.kt"])
    assert result.exit_code == 0, result.stderr
    assert result.stdout == "tasks/pour.kt: ok\ntasks/coffee.kt: ok\ntasks/tea.kt: ok\n"


@pytest.mark.parametrize(
    ("text", "exit_code", "stderr_has", "stderr_ends", "stdout"),
    [
        pytest.param(
            "schema(a, [(b, true)], true).\n", 1, "undefined behaviour b", "1 error, 0 warnings\n", "", id="error"
        ),
        pytest.param(
            "schema(a, [(b, cup.full)], true).\nopen b -> x.y.\n",
            0,
            "warning: releaser cup.full",
            "",
            "{path}: ok (1 warning)\n",
            id="warning",
        ),
    ],
)
def test_check_exits_1_on_errors_and_0_on_warnings(tmp_path, text, exit_code, stderr_has, stderr_ends, stdout):
    path = tmp_path / "t.kt"
    path.write_text(text)
    result = runner.invoke(app, ["check", str(path)])
    assert result.exit_code == exit_code
    assert stderr_has in result.stderr and result.stderr.endswith(stderr_ends)
    assert result.stdout == stdout.format(path=path)


def test_check_missing_file_is_an_error_not_a_traceback(tmp_path):
    result = runner.invoke(app, ["check", str(tmp_path / "nope.kt")])
    assert result.exit_code == 1
    assert "no such task file" in result.stderr and "Traceback" not in result.stderr


def test_a_quoted_source_line_is_printed_as_written(tmp_path):
    # ":x:" is an emoji code and "[red]" markup to rich; a diagnostic must show the user's text unchanged.
    bad = tmp_path / "bad.kt"
    bad.write_text("root:x:0 [red]hi\n")
    result = runner.invoke(app, ["check", str(bad)])
    assert result.exit_code == 1
    assert "    root:x:0 [red]hi\n    ^\n" in result.stderr


@pytest.mark.parametrize("flag", ["--check", "--write", None])
def test_fmt_of_a_file_that_is_not_utf8_is_a_located_error(tmp_path, flag):
    binary = tmp_path / "binary.kt"
    binary.write_bytes(b"\x80\x00task")
    result = runner.invoke(app, ["fmt", str(binary), *([flag] if flag else [])])
    assert result.exit_code == 1
    assert result.stderr.startswith(f"{binary}:1:1: a task file is UTF-8 text")
    assert binary.read_bytes() == b"\x80\x00task"


def test_fmt_prints_check_lists_write_rewrites(tmp_path):
    path = tmp_path / "t.kt"
    path.write_text("task   a .   % root\nopen a->x.y.\n")
    canonical = "task a.  % root\nopen a -> x.y.\n"

    printed = runner.invoke(app, ["fmt", str(path)])
    assert printed.exit_code == 0 and printed.stdout == canonical

    checked = runner.invoke(app, ["fmt", "--check", str(path)])
    assert checked.exit_code == 1 and checked.stderr == f"would reformat {path}\n"

    written = runner.invoke(app, ["fmt", "--write", str(path)])
    assert written.exit_code == 0 and path.read_text() == canonical

    assert runner.invoke(app, ["fmt", "--check", str(path)]).exit_code == 0
    again = runner.invoke(app, ["fmt", str(path)])
    assert again.stdout == canonical


def test_fmt_check_on_bundled_tasks(monkeypatch):
    monkeypatch.chdir(ROOT)
    files = [str(p.relative_to(ROOT)) for p in sorted((ROOT / "tasks").rglob("*.kt"))]
    result = runner.invoke(app, ["fmt", "--check", *files])
    assert result.exit_code == 0, result.stderr


def test_fmt_syntax_error_exits_1(tmp_path):
    path = tmp_path / "t.kt"
    path.write_text("task a\n")
    result = runner.invoke(app, ["fmt", "--write", str(path)])
    assert result.exit_code == 1
    assert "missing '.'" in result.stderr
    assert path.read_text() == "task a\n"


def test_fmt_check_and_write_together_is_bad_usage(tmp_path):
    path = tmp_path / "t.kt"
    path.write_text("task a.\n")
    assert runner.invoke(app, ["fmt", "--check", "--write", str(path)]).exit_code == 2


def test_parse_json_is_the_model(tmp_path):
    shutil.copy(ROOT / "tasks" / "pour.kt", tmp_path / "pour.kt")
    result = runner.invoke(app, ["parse", str(tmp_path / "pour.kt"), "--format", "json"])
    assert result.exit_code == 0
    document = json.loads(result.stdout)
    kinds = [s["kind"] for s in document["statements"]]
    assert kinds == ["scene", "include", "task", "expect"]
    assert document["statements"][3]["at_least"] == 0.8
    assert document["statements"][2]["root"] == {
        "kind": "compound",
        "functor": "add",
        "args": [{"kind": "atom", "name": "water"}],
    }


def test_parse_program_json_and_text(monkeypatch):
    monkeypatch.chdir(ROOT)
    result = runner.invoke(app, ["parse", "tasks/tea.kt", "--program", "--format", "json"])
    document = json.loads(result.stdout)
    assert document["task"] == {"kind": "atom", "name": "preparetea"}
    assert [f["path"].rsplit("/", 1)[-1] for f in document["files"]] == ["prelude.kt", "drinks.kt", "tea.kt"]
    assert document["params"]["proximity_radius"] == 0.12
    text = runner.invoke(app, ["parse", "tasks/tea.kt"])
    assert text.stdout.splitlines()[-1] == (
        "tasks/tea.kt:13:1: schema: schema(preparetea, [(add(water), true), (add(tea), water.used)], tea.used)."
    )


def test_bench_parse_prints_throughput():
    result = runner.invoke(app, ["bench", "parse", "--schemas", "200", "--repeat", "1"])
    assert result.exit_code == 0
    assert result.stdout.startswith("schemas: 200")
    assert "schemas/s" in result.stdout
    assert "ratio ktdsl / Lark alone (cpu min):" in result.stdout


def test_bench_parse_json_has_both_parsers_and_their_ratio():
    result = runner.invoke(app, ["bench", "parse", "--schemas", "50", "--repeat", "2", "--format", "json"])
    assert result.exit_code == 0
    figures = json.loads(result.stdout)
    assert figures["repeats"] == 2
    assert figures["ktdsl"]["cpu_min_s"] <= figures["ktdsl"]["cpu_median_s"]
    assert figures["ratio_cpu_min"] == figures["ktdsl"]["cpu_min_s"] / figures["lark"]["cpu_min_s"]
