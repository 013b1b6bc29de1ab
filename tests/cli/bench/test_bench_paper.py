"""``kt bench paper``: its JSON document, and worker processes or Ray tasks giving the serial run's results."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


def bench_output(*args: str, out: Path, trials: int = 1) -> str:
    env = {**os.environ, "MUJOCO_GL": "egl"}
    result = subprocess.run(
        [sys.executable, "-m", "cli", "bench", "paper", "--trials", str(trials), "--only", "pouring", "--format",
         "json", "--out", str(out), *args],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=900, check=False,
    )
    assert result.returncode == 0, result.stderr
    return result.stdout


def bench(*args: str, out: Path) -> dict:
    return json.loads(bench_output(*args, out=out))


@pytest.mark.slow
def test_pouring_json_has_the_tables_and_a_parallel_run_gives_the_same(tmp_path):
    serial = bench(out=tmp_path / "serial")
    assert serial["trials"] == 1 and serial["experiments"] == ["pouring"]
    assert set(serial["tables"]) == {"pouring", "summary"}
    rows = {row["subtask"]: row for row in serial["tables"]["pouring"]["rows"]}
    assert {"take(water)", "pour(water)", "add(water)"} <= set(rows)
    task = rows["add(water)"]
    for key in ("teaching_s", "execution_s", "segments"):
        assert set(task[key]) == {"mean", "std", "n"} and task[key]["n"] == 1
    assert task["paper_teaching_s"] == {"mean": 50.4, "std": 2.0}
    assert task["success"] in (0.0, 1.0)
    assert task["segments"]["mean"] == sum(rows[s]["segments"]["mean"] for s in ("take(water)", "pour(water)"))
    trial = serial["measurements"]["pouring"][0]
    assert set(trial) == {"teach", "run"} and isinstance(trial["run"]["success"], bool)
    assert {c["what"] for c in serial["tables"]["summary"]["checks"]} == {"success, pouring", "exec / teach, pouring"}
    for name in ("pouring", "summary"):
        assert json.loads((tmp_path / "serial" / f"{name}.json").read_text()) == serial["tables"][name]
        assert (tmp_path / "serial" / f"{name}.md").read_text().startswith("### ")

    parallel = bench("--jobs", "2", out=tmp_path / "parallel")
    assert parallel == serial
    for name in ("pouring.md", "pouring.json", "measurements.json"):
        assert (tmp_path / "parallel" / name).read_bytes() == (tmp_path / "serial" / name).read_bytes()


@pytest.mark.slow
def test_ray_tasks_print_byte_for_byte_what_one_process_prints(tmp_path):
    serial = bench_output("--jobs", "1", out=tmp_path / "serial", trials=2)
    on_ray = bench_output("--backend", "ray", "--jobs", "2", out=tmp_path / "ray", trials=2)
    assert on_ray == serial
    assert len(json.loads(serial)["measurements"]["pouring"]) == 2
    for name in ("pouring.md", "pouring.json", "summary.json", "measurements.json"):
        assert (tmp_path / "ray" / name).read_bytes() == (tmp_path / "serial" / name).read_bytes()


def test_a_ray_address_without_the_ray_backend_is_a_usage_error():
    result = subprocess.run(
        [sys.executable, "-m", "cli", "bench", "paper", "--only", "pouring", "--address", "10.0.0.1:6379"],
        cwd=ROOT, capture_output=True, text=True, timeout=120, check=False,
    )
    assert result.returncode == 2
    assert "--address and --ship-code need --backend ray" in result.stderr and "Traceback" not in result.stderr


def test_an_unreachable_ray_cluster_is_a_clear_error_at_once():
    result = subprocess.run(
        [sys.executable, "-m", "cli", "bench", "paper", "--only", "pouring", "--backend", "ray", "--address",
         "127.0.0.1:1"],
        cwd=ROOT, capture_output=True, text=True, timeout=120, check=False,
    )
    assert result.returncode == 1
    assert "cannot reach the Ray cluster at 127.0.0.1:1" in result.stderr and "Traceback" not in result.stderr


def test_an_unknown_experiment_is_a_clear_error_listing_the_valid_ones():
    result = subprocess.run(
        [sys.executable, "-m", "cli", "bench", "paper", "--trials", "1", "--only", "pooring"],
        cwd=ROOT, capture_output=True, text=True, timeout=120, check=False,
    )
    assert result.returncode == 1
    assert "unknown experiment(s) pooring" in result.stderr and "closed_bottle" in result.stderr
    assert "Traceback" not in result.stderr
