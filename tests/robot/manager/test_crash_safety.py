"""kill -9 at random points of a write-back loop: every file is always the old or a complete new version.

A forked process writes the task file's learned part (``write_back``, under the teaching lock, as
``kt teach`` does) and saves a CSV and an NPZ recording, over and over, alternating two versions of
each; it is killed with SIGKILL at a seeded random moment. After each kill the files must be byte for
byte one of the versions; the next writer (a fresh process) must get the lock and remove the temporary
files a kill left behind. tests/cli/runs/test_teach_crash.py kills real ``kt teach`` processes.
"""

from __future__ import annotations

import os
import random
import signal
import time
from pathlib import Path

import numpy as np
import pytest

from ktdsl.file_lock import exclusive_writer
from ktdsl.grammar.checker import load_valid_program
from ktdsl.grammar.parser import parse_text
from ktdsl.robot.learning.recording import Recording, save_recording
from ktdsl.robot.manager.teaching import write_back
from tests.scratch import copy_bundled

ROOT = Path(__file__).resolve().parents[3]
KILLS = 60
LEARNED = parse_text((Path(__file__).parent / "fixtures/pour_learned.kt").read_text(), "learned").statements


def recording(seed: int) -> Recording:
    rng = np.random.default_rng(seed)
    n = 400
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    return Recording(
        t=np.arange(n) * 0.01,
        tcp=np.hstack([rng.normal(size=(n, 3)), quat]),
        objects=("water", "cup"),
        object_poses=np.concatenate([rng.normal(size=(n, 2, 3)), np.tile(quat[:, None, :], (1, 2, 1))], axis=2),
        speech=((0.0, "teach"), (3.99, "done")),
    )


def versions(task: Path, records: tuple[Path, Path]) -> dict[Path, set[bytes]]:
    """Every complete version each file may hold: the task as it was, taught, or with an empty learned part."""
    allowed = {task: {task.read_bytes()}, records[0]: set(), records[1]: set()}
    for learned in (LEARNED, ()):
        write_back(task, task, learned)
        allowed[task].add(task.read_bytes())
        load_valid_program(task)  # each version passes `kt check`
    for seed in (1, 2):
        for record in records:
            save_recording(record, recording(seed))
            allowed[record].add(record.read_bytes())
    return allowed


def write_forever(task: Path, records: tuple[Path, Path]) -> None:
    """The child: rewrite every file in turn, as a teaching does, until killed."""
    with exclusive_writer(task):
        for round_ in range(10**9):
            write_back(task, task, LEARNED if round_ % 2 == 0 else ())
            for record in records:
                save_recording(record, recording(1 + round_ % 2))


def fork(work, *args) -> int:
    pid = os.fork()
    if pid == 0:
        code = 0
        try:
            code = work(*args) or 0
        except BaseException:
            code = 70
        finally:
            os._exit(code)
    return pid


def next_writer(task: Path) -> int:
    """A fresh process takes the lock (a killed holder's is gone) and cleans up; exits with the count removed."""
    removed: list[str] = []
    with exclusive_writer(task, on_note=removed.append):
        pass
    return len(removed)


@pytest.mark.slow
def test_sigkill_at_random_points_leaves_whole_files(tmp_path):
    copy_bundled(tmp_path)
    task = tmp_path / "tasks" / "pour.kt"
    records = (tmp_path / "demo.csv", tmp_path / "demo.npz")
    allowed = versions(task, records)
    rng = random.Random(15)
    left_temporaries = 0
    for _ in range(KILLS):
        pid = fork(write_forever, task, records)
        time.sleep(rng.uniform(0.0, 0.4))
        os.kill(pid, signal.SIGKILL)
        _, status = os.waitpid(pid, 0)
        assert os.WIFSIGNALED(status), "the writer stopped before it was killed"
        for path, whole in allowed.items():
            assert path.read_bytes() in whole, f"{path.name} is neither the old nor a complete new version"
        temporaries = sorted(p.name for p in tmp_path.rglob(".*.tmp"))
        left_temporaries += bool(temporaries)
        if temporaries:
            removed = 0
            for path in (task, *records):
                cleaner = fork(next_writer, path)
                removed += os.WEXITSTATUS(os.waitpid(cleaner, 0)[1])
            assert removed == len(temporaries)
            assert sorted(p.name for p in tmp_path.rglob(".*.tmp")) == []
    print(f"{KILLS} kills, {left_temporaries} left a temporary file behind (each removed by the next writer)")
    assert left_temporaries > 0, "no kill landed inside a write: the kill points do not exercise the writes"
