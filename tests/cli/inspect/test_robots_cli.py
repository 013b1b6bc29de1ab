"""``kt robots`` and ``--robot``: the profiles listed, a bad name a usage error, a task file's `robot` line obeyed."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from cli.main import app

ROOT = Path(__file__).resolve().parents[3]
runner = CliRunner()


def test_robots_lists_every_profile_with_its_limits():
    listed = json.loads(runner.invoke(app, ["robots", "--format", "json"]).stdout)
    assert [row["name"] for row in listed] == ["lwr", "panda", "fr3"]
    panda = listed[1]
    assert panda["dof"] == 7 and panda["payload_kg"] == 3.0 and panda["reach_m"] == 0.855
    assert panda["torque_limits_nm"] == [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]
    assert panda["joint_limits_deg"][3] == [-176.0, -4.0]
    text = runner.invoke(app, ["robots"]).stdout
    assert "lwr (default): KUKA LWR IV+-like arm" in text and "panda_joint4" in text and "fr3_joint6" in text


@pytest.mark.parametrize("command", ["teach", "run", "scene", "studio"])
def test_an_unknown_robot_is_a_usage_error_naming_the_profiles(command):
    result = runner.invoke(app, [command, str(ROOT / "tasks" / "pour.kt"), "--robot", "ur5"])
    assert result.exit_code == 2
    # Click draws the message in a box; its borders and line breaks are not part of it.
    assert "unknown robot 'ur5'; the profiles are: lwr, panda, fr3" in " ".join(result.stderr.replace("│", " ").split())


def task_with_robot(folder: Path, robot: str) -> Path:
    for name in ("tasks", "scenes"):
        shutil.copytree(ROOT / name, folder / name)
    path = folder / "tasks" / "pour.kt"
    text = path.read_text(encoding="utf-8")
    path.write_text(text.replace('scene "../scenes/kitchen.xml".', f'scene "../scenes/kitchen.xml".\nrobot "{robot}".'))
    return path


def test_the_task_files_robot_is_used_and_the_command_line_overrides_it(tmp_path):
    path = task_with_robot(tmp_path, "panda")
    scene = ["scene", str(path), "--no-particles", "--format", "json"]
    assert json.loads(runner.invoke(app, scene).stdout)["robot"] == "panda"
    assert json.loads(runner.invoke(app, [*scene, "--robot", "lwr"]).stdout)["robot"] == "lwr"
    assert runner.invoke(app, ["fmt", str(path), "--check"]).exit_code == 0


def test_an_unknown_robot_in_the_task_file_is_an_input_error_at_its_line(tmp_path):
    path = task_with_robot(tmp_path, "ur5")
    result = runner.invoke(app, ["run", str(path)])
    assert result.exit_code == 1
    line = path.read_text().splitlines().index('robot "ur5".') + 1
    assert result.stderr.startswith(f"{path}:{line}:1: unknown robot 'ur5'; the profiles are: lwr, panda, fr3")
