"""``kt bench sweep``: a real two-point sweep's table, files and plot, and bad ``--param`` as usage errors."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def sweep(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "MUJOCO_GL": "egl"}
    return subprocess.run([sys.executable, "-m", "cli", "bench", "sweep", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=900, check=False)


@pytest.mark.slow
def test_a_speed_sweep_of_pouring_writes_its_table_csv_and_plot(tmp_path):
    result = sweep("--only", "pouring", "--param", "speed=1.0,2.0", "--trials", "1", "--jobs", "2",
                   "--format", "json", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    document = json.loads(result.stdout)
    assert document["axes"] == {"speed": [1.0, 2.0]}
    slow, fast = document["rows"]
    assert (slow["speed"], fast["speed"]) == (1.0, 2.0) and slow["trials"] == fast["trials"] == 1
    # Doubling the near-object DMPs' pace shortens the run (the far-object motions keep their speed).
    assert fast["execution_mean_s"] < slow["execution_mean_s"]
    trial = document["measurements"][0]["results"]["pouring"][0]
    assert slow["execution_mean_s"] == round(trial["run"]["total_s"], 3)
    assert slow["successes"] == int(trial["run"]["success"])
    with (tmp_path / "sweep.csv").open() as stream:
        assert [row["speed"] for row in csv.DictReader(stream)] == ["1.0", "2.0"]
    assert (tmp_path / "sweep.md").read_text().startswith("### Sweep")
    assert (tmp_path / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(("param", "message"), [
    ("proximty_radius=0.1", "valid names: speed, proximity_radius"),
    ("speed=1,x", "'x' in 'speed=1,x' is not a number"),
    ("lambda_max=-1", "param lambda_max = -1.0: input should be greater than 0"),
])
def test_a_bad_param_is_a_usage_error_saying_why(tmp_path, param, message):
    result = sweep("--only", "pouring", "--param", param, "--out", str(tmp_path))
    assert result.returncode == 2
    assert message in " ".join(result.stderr.replace("│", " ").split())
    assert "Traceback" not in result.stderr and not list(tmp_path.iterdir())
