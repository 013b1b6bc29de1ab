"""Real ``kt teach`` processes: a second teaching of a file is refused while the first runs, and
``kill -9`` at random moments leaves the task file either as it was or as the complete taught version.

Each process is the real CLI (``python -m cli.main teach``) on a scratch copy of tasks/ and scenes/.
The write-back itself is killed at 60 random points in tests/robot/manager/test_crash_safety.py.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from ktdsl.file_lock import lock_path
from ktdsl.grammar.checker import load_valid_program
from ktdsl.grammar.writeback import BEGIN_MARKER
from tests.scratch import copy_bundled

ROOT = Path(__file__).resolve().parents[3]
KILLS = 5


def kt_process(root: Path, *args: object, **options) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl"}
    return subprocess.Popen(
        [sys.executable, "-m", "cli.main", *map(str, args)],
        cwd=root, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **options,
    )


@dataclass(frozen=True)
class Race:
    root: Path
    task: Path
    original: bytes
    taught: bytes
    duration: float
    """Wall s of the whole first teaching (process start to exit)."""
    first: tuple[int, str]
    second: tuple[int, str]
    """Exit code and stderr of each teaching."""


@pytest.fixture(scope="module")
def race(tmp_path_factory) -> Race:
    root = tmp_path_factory.mktemp("race")
    copy_bundled(root)
    task = root / "tasks" / "pour.kt"
    original = task.read_bytes()
    start = time.monotonic()
    first = kt_process(root, "teach", task, "--seed", 0, "-q")
    while not lock_path(task).exists():
        assert first.poll() is None, first.communicate()
        time.sleep(0.05)
    second = kt_process(root, "teach", task, "--seed", 1, "-q")
    second_out = second.communicate(timeout=300)
    first_out = first.communicate(timeout=600)
    return Race(root, task, original, task.read_bytes(), time.monotonic() - start,
                (first.returncode, first_out[1]), (second.returncode, second_out[1]))


@pytest.mark.slow
def test_a_second_teaching_of_the_file_is_refused_and_the_first_completes(race):
    code, stderr = race.second
    assert code == 1
    assert f"error: another teaching is writing {race.task}" in stderr
    assert "Traceback" not in stderr
    assert race.first[0] == 0, race.first[1]
    assert BEGIN_MARKER.encode() in race.taught
    load_valid_program(race.task)
    assert not lock_path(race.task).exists()


@pytest.mark.slow
def test_kill_9_during_kt_teach_leaves_the_old_or_the_complete_new_file(race):
    rng = random.Random(15)
    task = race.task
    outcomes = {"unchanged": 0, "taught": 0}
    for _ in range(KILLS):
        task.write_bytes(race.original)
        delay = rng.uniform(0.0, 1.1 * race.duration)
        process = kt_process(race.root, "teach", task, "--seed", 0, "-q")
        try:
            process.wait(timeout=delay)
        except subprocess.TimeoutExpired:
            os.kill(process.pid, signal.SIGKILL)
        process.communicate()
        now = task.read_bytes()
        if now == race.original:
            outcomes["unchanged"] += 1
        else:
            # The same seed teaches the same bytes: the file is the whole taught version, which checks.
            assert now == race.taught
            load_valid_program(task)
            outcomes["taught"] += 1
    print(f"{KILLS} kills of kt teach: {outcomes}")
    # The next teaching is not blocked by a killed one's lock file, and clears its temporaries.
    task.write_bytes(race.original)
    final = kt_process(race.root, "teach", task, "--seed", 0, "-q")
    _, stderr = final.communicate(timeout=600)
    assert final.returncode == 0, stderr
    assert task.read_bytes() == race.taught
    assert sorted(p.name for p in task.parent.glob(".*")) == []
