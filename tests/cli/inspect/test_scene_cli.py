"""``kt scene`` through the Typer app: objects listed, a picture written, bad input exits 1 or 2."""

from __future__ import annotations

import json
import os
import subprocess
import sys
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


def test_a_gl_backend_that_cannot_render_here_is_an_error_with_the_way_out(tmp_path):
    # GLFW needs a display; mujoco picks the backend at import, hence a process of its own.
    environment = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    environment["MUJOCO_GL"] = "glfw"
    result = subprocess.run(
        [sys.executable, "-m", "cli", "scene", "tasks/pour.kt", "--png", str(tmp_path / "x.png")],
        cwd=ROOT, env=environment, capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 1, result.stderr
    assert "cannot render offscreen with MUJOCO_GL='glfw'" in result.stderr and "MUJOCO_GL=egl" in result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "x.png").exists()


def test_an_unknown_gl_backend_is_a_usage_error(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "bogus")
    result = runner.invoke(app, ["scene", str(ROOT / "tasks" / "pour.kt")])
    assert result.exit_code == 2
    assert "MUJOCO_GL='bogus' is not a GL backend" in result.output
