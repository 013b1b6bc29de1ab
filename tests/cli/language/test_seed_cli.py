"""``kt import seed`` and ``kt export seed`` through the Typer app."""

from __future__ import annotations

from typer.testing import CliRunner

from cli.main import app
from tests.grammar.support import FIXTURES, ROOT

runner = CliRunner()
SEED = FIXTURES / "seed"


def test_import_writes_the_file_and_lists_warnings_and_drops(tmp_path):
    out = tmp_path / "coffee.kt"
    result = runner.invoke(app, ["import", "seed", str(SEED / "coffee.prolog"), "-o", str(out),
                                 "--map", "subtask(take, X)=take(X)", "--map", "subtask(poor, X)=pour(X)"])
    assert result.exit_code == 0, result.stderr
    assert "schema(add(OBJ), [(take(OBJ), kukahand.free), (pour(OBJ), OBJ.taken)], OBJ.used)." in out.read_text()
    lines = result.stderr.splitlines()
    assert any(line.endswith("coffee.prolog:6: warning: subtask(_, _) has no goal, so its post-condition is false:"
                             " it is never accomplished by itself") for line in lines)
    assert sum(": dropped: directive" in line for line in lines) == 2
    assert lines[-1] == f"wrote {out}"
    check = runner.invoke(app, ["check", str(out)])
    assert check.exit_code == 0, check.stderr


def test_import_to_stdout():
    result = runner.invoke(app, ["import", "seed", str(SEED / "coffee.prolog")])
    assert result.exit_code == 0
    assert result.stdout.startswith("% Imported from coffee.prolog by kt import seed")


def test_import_errors_exit_1_with_the_location(tmp_path):
    bad = tmp_path / "bad.prolog"
    bad.write_text('schema(a, [[b, 1, ["TRUE"]]).\n')
    result = runner.invoke(app, ["import", "seed", str(bad)])
    assert result.exit_code == 1
    assert result.stderr.startswith(f"{bad}:1:28: Prolog syntax error: unexpected ')'")
    missing = runner.invoke(app, ["import", "seed", str(tmp_path / "none.prolog")])
    assert missing.exit_code == 1 and "no such file" in missing.stderr


def test_a_bad_map_rule_is_a_usage_error():
    result = runner.invoke(app, ["import", "seed", str(SEED / "coffee.prolog"), "--map", "take(X)"])
    assert result.exit_code == 2
    assert "Pattern=Replacement" in result.stderr


def test_export_lists_what_it_leaves_out(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    out = tmp_path / "pour.prolog"
    result = runner.invoke(app, ["export", "seed", "tasks/pour.kt", "-o", str(out)])
    assert result.exit_code == 0, result.stderr
    assert "goal(add(Obj), [Obj.used])." in out.read_text()
    assert result.stderr.splitlines()[:3] == ["not exported: 1 scene statement", "not exported: 1 task statement",
                                              "not exported: 1 expect statement"]


def test_export_of_a_broken_file_exits_1(tmp_path):
    bad = tmp_path / "bad.kt"
    bad.write_text("schema(a, [(b, true)], true)\n")
    result = runner.invoke(app, ["export", "seed", str(bad)])
    assert result.exit_code == 1
    assert f"{bad}:2:1:" in result.stderr or f"{bad}:1:" in result.stderr
