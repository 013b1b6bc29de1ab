"""``kt scene`` through the Typer app: objects listed, a picture written, bad input exits 1 or 2."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from cli.main import app

ROOT = Path(__file__).resolve().parents[3]
runner = CliRunner()


def test_scene_of_a_task_file_lists_objects_and_writes_a_png(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    out = tmp_path / "coffee.png"
    result = runner.invoke(
        app, ["scene", "tasks/coffee.kt", "--png", str(out), "--seed", "2", "--width", "160", "--height", "120"]
    )
    assert result.exit_code == 0, result.stderr
    names = [line.split()[0] for line in result.stdout.splitlines()[1:-1]]
    assert names == ["cup", "water", "cap", "coffee", "spoon", "tea"]
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert result.stdout.endswith(f"wrote {out} (160x120)\n")


def test_scene_json_is_seeded(monkeypatch):
    monkeypatch.chdir(ROOT)
    runs = [
        runner.invoke(app, ["scene", "scenes/kitchen.xml", "--no-particles", "--format", "json", "--seed", s])
        for s in ("1", "1", "2")
    ]
    assert all(r.exit_code == 0 for r in runs)
    docs = [json.loads(r.stdout) for r in runs]
    assert docs[0] == docs[1] and docs[0]["objects"] != docs[2]["objects"]
    assert [o["name"] for o in docs[0]["objects"]] == ["cup", "water", "cap", "coffee", "spoon", "tea"]


def test_scene_errors_exit_1_without_traceback(tmp_path, monkeypatch):
    monkeypatch.chdir(ROOT)
    missing = runner.invoke(app, ["scene", str(tmp_path / "none.xml")])
    assert missing.exit_code == 1 and "does not exist" in missing.stderr
    camera = runner.invoke(app, ["scene", "scenes/kitchen.xml", "--png", str(tmp_path / "x.png"), "--camera", "nope"])
    assert camera.exit_code == 1 and "cameras: overview, top" in camera.stderr
    no_scene = tmp_path / "t.kt"
    no_scene.write_text("task a.\nopen a -> a.done.\n")
    result = runner.invoke(app, ["scene", str(no_scene)])
    assert result.exit_code == 1 and "no scene line" in result.stderr
    for r in (missing, camera, result):
        assert "Traceback" not in r.stderr


def test_scene_bad_usage_exits_2():
    assert runner.invoke(app, ["scene", "scenes/kitchen.xml", "--width", "0"]).exit_code == 2
