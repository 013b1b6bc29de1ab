"""``kt run``/``kt teach`` picture options through the Typer app: bad outputs are refused up front, a short
run writes and lists what was asked for."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner, Result

from cli.main import app
from tests.scratch import copy_bundled

ROOT = Path(__file__).resolve().parents[3]
runner = CliRunner()


def kt(*args: object) -> Result:
    result = runner.invoke(app, [str(a) for a in args], input="")
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise AssertionError(f"kt {' '.join(map(str, args))} crashed") from result.exception
    assert "Traceback" not in result.stdout + result.stderr
    return result


def test_outputs_that_cannot_be_written_are_refused_before_the_run(tmp_path):
    result = kt("run", ROOT / "tasks" / "pour.kt", "--video", tmp_path / "run.avi")
    assert result.exit_code == 1 and "the video" in result.stderr and "must end in .mp4" in result.stderr
    result = kt("run", ROOT / "tasks" / "pour.kt", "--wm-svg", tmp_path / "missing" / "wm.svg")
    assert result.exit_code == 1 and "does not exist" in result.stderr
    (tmp_path / "plots").write_text("")
    result = kt("run", ROOT / "tasks" / "pour.kt", "--plot", tmp_path / "plots")
    # Typer's usage box wraps the message: compare its words.
    assert result.exit_code == 2 and "is a file" in " ".join(result.stderr.replace("│", " ").split())
    result = kt("teach", ROOT / "tasks" / "pour.kt", "--replay", tmp_path / "r.csv", "--video", tmp_path / "v.mp4")
    assert result.exit_code == 2 and "--replay" in result.stderr
    assert list(tmp_path.iterdir()) == [tmp_path / "plots"]


def test_a_short_run_lists_its_pictures_in_json(tmp_path):
    copy_bundled(tmp_path)
    video, svg = tmp_path / "run.mp4", tmp_path / "wm.svg"
    result = kt("run", tmp_path / "tasks" / "pour.kt", "--max-time", 0.5, "--format", "json",
                "--video", video, "--wm-svg", svg)
    # Untaught, the robot only asks for help: the run fails, the pictures are still written.
    assert result.exit_code == 3
    document = json.loads(result.stdout)
    assert document["media"] == [str(video), str(svg)]
    assert video.stat().st_size > 1000 and svg.read_text().startswith("<?xml")


def test_a_refused_demonstration_still_leaves_its_video(tmp_path):
    copy_bundled(tmp_path)
    task = tmp_path / "tasks" / "pour.kt"
    original = task.read_text()
    demo = tmp_path / "idle.demo"
    demo.write_text("say teach\npause 1.5\nsay done\n")
    video = tmp_path / "teach.mp4"
    result = kt("teach", task, "--demo", demo, "--video", video)
    assert result.exit_code != 0 and f"wrote {video}" in result.stderr
    assert task.read_text() == original
    assert video.stat().st_size > 1000
