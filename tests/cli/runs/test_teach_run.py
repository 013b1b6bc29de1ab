"""``kt teach`` and ``kt run`` end to end through the Typer app, on a temporary copy of tasks/ and scenes/.

Teaching rewrites the task file, so every test works on a copy; the bundled files are never touched.
The pouring lesson is taught once per module (seed 0, recorded) and shared by the tests that need it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner, Result

from cli.main import app
from ktdsl.grammar.writeback import BEGIN_MARKER, END_MARKER
from ktdsl.robot.learning.recording import Recording, save_recording
from tests.scratch import copy_bundled

ROOT = Path(__file__).resolve().parents[3]
runner = CliRunner()


def kt(*args: object, stdin: str = "") -> Result:
    """Invoke ``kt`` in-process; an uncaught exception (a traceback for the user) fails the test at once."""
    result = runner.invoke(app, [str(a) for a in args], input=stdin)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise AssertionError(f"kt {' '.join(map(str, args))} crashed") from result.exception
    assert "Traceback" not in result.stdout + result.stderr
    return result


def copy_project(where: Path) -> Path:
    copy_bundled(where)
    return where


@dataclass(frozen=True)
class Lesson:
    """The pouring task taught once through the CLI."""

    root: Path
    task: Path
    original: str
    taught: str
    result: Result
    recording: Path


@pytest.fixture(scope="module")
def lesson(tmp_path_factory) -> Lesson:
    root = copy_project(tmp_path_factory.mktemp("pour"))
    task = root / "tasks" / "pour.kt"
    original = task.read_text()
    recording = root / "pour_demo.csv"
    result = kt("teach", task, "--seed", 0, "--record", recording)
    assert result.exit_code == 0, result.stderr
    return Lesson(root, task, original, task.read_text(), result, recording)


def run_json(task: Path, *args: object, stdin: str = "") -> tuple[Result, dict]:
    result = kt("run", task, "--format", "json", *args, stdin=stdin)
    return result, json.loads(result.stdout)


@pytest.mark.slow
def test_teaching_writes_only_the_learned_part(lesson):
    begin = lesson.taught.index(BEGIN_MARKER)
    # Everything the person wrote stays byte for byte; the learned block is appended after it.
    assert lesson.taught.startswith(lesson.original)
    assert lesson.taught[len(lesson.original) : begin].strip() == ""
    assert lesson.taught.rstrip().endswith(END_MARKER)
    assert kt("check", lesson.task).exit_code == 0
    assert kt("fmt", "--check", lesson.task).exit_code == 0
    learned = lesson.taught[begin:]
    assert "schema(take(water), [" in learned
    assert "schema(pour(water), [" in learned
    segments = [line.split()[1] for line in learned.splitlines() if line.startswith("primitive ")]
    assert len(segments) >= 8, segments
    # Chained releasers: each segment after the first of its subtask waits for the previous one.
    assert "(noa2(water), foa1.done)" in learned
    assert "(grip3(close), noa2.done)" in learned
    # Progress, the per-segment summary and the diff are printed.
    out = lesson.result.stdout
    assert "segment foa1(water) -> take(water) (e=" in out
    assert f"{len(segments)} segments" in out
    assert "+% --- learned by kt teach" in out


@pytest.mark.slow
def test_teaching_again_with_the_same_seed_is_byte_identical(lesson, tmp_path):
    # Teaching a taught file strips its learned part and learns it anew from the same demonstration.
    again = copy_project(tmp_path) / "tasks" / "pour.kt"
    again.write_text(lesson.taught)
    result = kt("teach", again, "--seed", 0, "--quiet")
    assert result.exit_code == 0, result.stderr
    assert again.read_bytes() == lesson.taught.encode()
    assert "unchanged" in result.stdout


@pytest.mark.slow
def test_run_succeeds_faster_than_teaching_and_ignores_malformed_speech(lesson):
    taught_seconds = float(lesson.result.stdout.split("Taught ")[1].split(" in ")[1].split(" s ")[0])
    result, report = run_json(lesson.task, "--seed", 3, stdin="@soon stop\nxyzzy\n")
    assert result.exit_code == 0, result.stderr
    assert report["success"] is True
    poured = next(v for v in report["verdicts"] if v["name"] == "poured(water, cup)")
    assert poured["value"] >= 0.8
    assert report["sim_time_s"] < taught_seconds
    assert report["order"] == ["take(water)", "pour(water)"]
    subtasks = {s["name"]: s for s in report["subtasks"]}
    assert set(subtasks) == {"take(water)", "pour(water)"}
    for subtask in subtasks.values():
        assert subtask["success"] is True
        assert subtask["start"] is not None and subtask["end"] > subtask["start"]
    assert subtasks["take(water)"]["end"] <= subtasks["pour(water)"]["start"]
    # Both bad lines are reported, on stderr and in the JSON, and ignored.
    assert "soon" in result.stderr and "xyzzy" in result.stderr
    problems = " ".join(report["speech_problems"] + [d["message"] for d in report["diagnostics"]])
    assert "soon" in problems and "xyzzy" in problems


@pytest.mark.slow
def test_runs_with_the_same_seed_print_identical_json(lesson):
    first, _ = run_json(lesson.task, "--seed", 2)
    second, _ = run_json(lesson.task, "--seed", 2)
    assert first.exit_code == second.exit_code == 0
    assert first.stdout == second.stdout


@pytest.mark.slow
def test_a_recorded_demonstration_replays_to_the_same_lesson(lesson, tmp_path):
    header = lesson.recording.read_text().splitlines()[0].split(",")
    assert header[:8] == ["t", "tcp_x", "tcp_y", "tcp_z", "tcp_qw", "tcp_qx", "tcp_qy", "tcp_qz"]
    assert {"water_x", "cup_qz"} <= set(header) and header[-1] == "say"
    replayed = copy_project(tmp_path) / "tasks" / "pour.kt"
    result = kt("teach", replayed, "--replay", lesson.recording, "--quiet")
    assert result.exit_code == 0, result.stderr
    # A recording has no particles: what its poses can show is judged, pouring is said to be unjudged.
    assert "[x] nothing knocked over: all upright" in result.stdout
    assert "[?] poured(water, cup): not judged, a recording has no particles" in result.stdout

    def structure(text: str) -> list[str]:
        """Schemas verbatim; primitives as name and kind (durations may differ by a sample)."""
        learned = text[text.index(BEGIN_MARKER) :]
        lines = [line for line in learned.splitlines() if line.startswith(("schema", "primitive"))]
        return [line.split(",")[0] if line.startswith("primitive") else line for line in lines]

    live, replay = structure(lesson.taught), structure(replayed.read_text())
    assert replay == live
    assert any(line.startswith("primitive noa2(water) = dmp(") for line in replay)
    result, report = run_json(replayed, "--seed", 1)
    assert result.exit_code == 0, result.stderr
    assert report["success"] is True


def test_a_missing_task_file_is_named(tmp_path):
    for command in (["teach"], ["run"]):
        result = kt(*command, tmp_path / "nope.kt")
        assert result.exit_code == 1
        assert "nope.kt" in result.stderr and "no such task file" in result.stderr


def test_a_syntax_error_is_located(tmp_path):
    copy_project(tmp_path)
    bad = tmp_path / "tasks" / "bad.kt"
    bad.write_text('scene "../scenes/kitchen.xml".\ntask add(water\n')
    for command in (["teach", bad, "--demo", tmp_path / "tasks" / "pour.demo"], ["run", bad]):
        result = kt(*command)
        assert result.exit_code == 1
        assert f"{bad}:2:15: unbalanced '('" in result.stderr
        assert "    task add(water\n                  ^" in result.stderr
    assert bad.read_text() == 'scene "../scenes/kitchen.xml".\ntask add(water\n'


def test_a_missing_demonstration_is_named(tmp_path):
    task = copy_project(tmp_path) / "tasks" / "pour.kt"
    result = kt("teach", task, "--demo", tmp_path / "nope.demo")
    assert result.exit_code == 1
    assert "nope.demo" in result.stderr
    renamed = task.with_name("mine.kt")
    task.rename(renamed)
    result = kt("teach", renamed)
    assert result.exit_code == 1
    assert "mine.demo does not exist; use --demo or --replay" in result.stderr


def test_a_bad_demonstration_line_is_located(tmp_path):
    task = copy_project(tmp_path) / "tasks" / "pour.kt"
    demo = tmp_path / "bad.demo"
    demo.write_text("say teach\nmove 2 to water offset 0 0 0.1\njump 3\nsay done\n")
    result = kt("teach", task, "--demo", demo)
    assert result.exit_code == 1
    assert f"{demo}:3:1: expected 'move'" in result.stderr
    assert "    jump 3\n    ^" in result.stderr
    assert task.read_text() == (ROOT / "tasks" / "pour.kt").read_text()


def test_a_bad_recording_is_located(tmp_path):
    task = copy_project(tmp_path) / "tasks" / "pour.kt"
    n = 4
    poses = np.tile([0.5, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0], (n, 1))
    recording = Recording(np.arange(n) * 0.1, poses, ("water",), poses.reshape(n, 1, 7), ((0.0, "teach"),))
    path = tmp_path / "demo.csv"
    save_recording(path, recording)
    lines = path.read_text().splitlines()
    lines[2] = lines[2].replace("0.500000", "half", 1)
    path.write_text("\n".join(lines) + "\n")
    result = kt("teach", task, "--replay", path)
    assert result.exit_code == 1
    assert f"{path}:3:1: column 'tcp_x' has 'half', which is not a number" in result.stderr
    assert task.read_text() == (ROOT / "tasks" / "pour.kt").read_text()


@pytest.mark.parametrize(
    "args",
    [
        ["teach", "tasks/pour.kt", "--seed", "abc"],
        ["teach", "tasks/pour.kt", "--bogus"],
        ["run", "tasks/pour.kt", "--format", "xml"],
        ["run", "tasks/pour.kt", "--speed", "-1"],
        ["run"],
    ],
)
def test_bad_flags_exit_2(args):
    result = kt(*args)
    assert result.exit_code == 2
    assert "Usage:" in result.stderr


@pytest.mark.parametrize(
    "args, message",
    [
        (["--record", "demo.txt"], "must end in .csv or .npz"),
        (["--record", "missing/demo.csv"], "does not exist"),
        (["--record", "demo.csv", "--replay", "demo.csv"], "it needs --demo"),
    ],
)
def test_bad_record_targets_exit_1(tmp_path, args, message):
    task = copy_project(tmp_path) / "tasks" / "pour.kt"
    args = [str(tmp_path / a) if a.endswith((".txt", ".csv")) else a for a in args]
    result = kt("teach", task, *args)
    assert result.exit_code == 1
    assert message in result.stderr
    assert not (tmp_path / "demo.csv").exists()


def test_running_an_untaught_task_asks_for_help_and_ends_cleanly(tmp_path):
    task = copy_project(tmp_path) / "tasks" / "pour.kt"
    result, report = run_json(task, "--max-time", 3)
    assert result.exit_code == 3
    assert report["success"] is False and report["accomplished"] is False
    assert report["sim_time_s"] <= 3 + 1.0  # the start (the world settles) plus the limit
    assert any("teach me take(water)" in a["text"] for a in report["announcements"])
    assert task.read_text() == (ROOT / "tasks" / "pour.kt").read_text()


def test_a_demonstration_that_never_grasps_leaves_the_file_untouched(tmp_path):
    task = copy_project(tmp_path) / "tasks" / "pour.kt"
    demo = tmp_path / "nograsp.demo"
    demo.write_text("say teach\npause 0.5\nmove 2.0 by 0 0 0.05\npause 0.5\nsay done\n")
    before = task.read_bytes()
    result = kt("teach", task, "--demo", demo)
    assert result.exit_code == 1
    assert "never accomplished take(water)" in result.stderr
    assert task.read_bytes() == before
    assert sorted(p.name for p in task.parent.iterdir()) == sorted(p.name for p in (ROOT / "tasks").iterdir())


def pour_without_tilting(tmp_path: Path) -> tuple[Path, Path, bytes]:
    """A scratch project with tasks/pour.demo stripped of its tilts (the bottle is carried to the cup and
    back, nothing is poured): the task file, that demonstration, and the task file's bytes before."""
    root = copy_project(tmp_path)
    task, demo = root / "tasks" / "pour.kt", root / "tasks" / "nopour.demo"
    lines = (ROOT / "tasks" / "pour.demo").read_text().splitlines(keepends=True)
    demo.write_text("".join(line for line in lines if not line.startswith("tilt")))
    return task, demo, task.read_bytes()


@pytest.mark.slow
def test_a_demonstration_that_misses_its_expect_is_refused_unless_forced(tmp_path):
    task, demo, before = pour_without_tilting(tmp_path)
    result = kt("teach", task, "--demo", demo, "--quiet")
    assert result.exit_code == 3
    assert "the demonstration itself failed, so nothing was written" in result.stderr
    assert "poured(water, cup): 0% of the particles in, 80% needed" in result.stderr
    assert task.read_bytes() == before
    forced = kt("teach", task, "--demo", demo, "--quiet", "--force")
    assert forced.exit_code == 0, forced.stderr
    assert "stored anyway (--force)" in forced.stderr
    assert BEGIN_MARKER in task.read_text()
    # The forced lesson runs and fails the same way, and says why: nothing was pushed, nothing slipped,
    # every segment reached its goal, so no recorded event explains the missing water.
    result, report = run_json(task, "--seed", 1)
    assert result.exit_code == 3
    poured = report["verdicts"][0]
    assert poured["name"] == "poured(water, cup)" and not poured["passed"]
    keys = {"time", "kind", "segment", "object", "message"}
    assert all(set(d) == keys for d in report["diagnostics"])


@pytest.mark.slow
def test_a_failed_run_names_its_likely_cause(lesson, tmp_path):
    scenario = tmp_path / "take_cup.scn"
    # The person grabs the cup from under the pouring bottle. (Taken before the pour, at 14 s, the robot
    # follows the moved cup and pours into it in the person's hand: a moved target is followed.)
    scenario.write_text("at 19 hand take cup in 1.0\n")
    result, report = run_json(lesson.task, "--seed", 3, "--scenario", scenario)
    assert result.exit_code == 3
    failed = [v for v in report["verdicts"] if not v["passed"]]
    assert failed and all(v["cause"] is not None for v in failed)
    pushed = [d for d in report["diagnostics"] if d["kind"] == "pushed" and d["object"] == "cup"]
    assert pushed and "carried by" in pushed[0]["message"] and pushed[0]["segment"] == "noa5(cup)"
    assert 19.0 <= pushed[0]["time"] <= 21.0


@pytest.mark.slow
def test_a_teaching_round_during_a_run_is_judged_on_its_objects(tmp_path):
    task, demo, before = pour_without_tilting(tmp_path)
    result = kt("run", task, "--demo", demo, "--seed", 1)
    assert result.exit_code == 3
    assert "the demonstration of water" in result.stderr and "failed, so nothing was written" in result.stderr
    assert "poured(water, cup): 0% of the particles in, 80% needed" in result.stderr
    assert task.read_bytes() == before
