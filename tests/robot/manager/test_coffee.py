"""Prepare coffee end to end (the paper's Sect. 5.2): one demonstration, then a run on another placement."""

from __future__ import annotations

from pathlib import Path

import pytest

from ktdsl.grammar.checker import check_file
from ktdsl.robot.manager.execution import run_task
from ktdsl.robot.manager.teaching import teach_task
from tests.scratch import copy_bundled

ROOT = Path(__file__).resolve().parents[3]


@pytest.mark.slow
def test_coffee_taught_once_runs_to_success_on_another_placement(tmp_path):
    copy_bundled(tmp_path)
    task = tmp_path / "tasks" / "coffee.kt"
    taught = teach_task(task, demo=tmp_path / "tasks" / "coffee.demo", seed=0)
    assert check_file(task) == []
    subtasks = {segment.subtask for segment in taught.segments}
    assert {"take(water)", "pour(water)", "take(coffee)", "pour(coffee)", "take(spoon)", "mix(spoon)"} <= subtasks
    report = run_task(task, seed=1, max_time=300.0)
    verdicts = {v.name: v for v in report.verdicts}
    assert report.success, [(v.name, v.detail) for v in report.verdicts]
    assert verdicts["poured(water, cup)"].value >= 0.8 and verdicts["poured(coffee, cup)"].value >= 0.8
    assert report.sim_time_s < taught.teaching_time
    # The jar's grasp and the spoon's quarter turn keep the LWR's wrist off its singularity, so no joint reaches
    # the end of its range and no motor saturates (the old grasp and half turn drove a7 past its 170-degree stop).
    assert report.limits is not None and not report.limits.exceeded, report.limits.render()
    assert report.limits.peak_torque_ratio < 1.0, report.limits.render()
    # use(spoon) waits for both ingredients; the two add(...) ran in whichever order attention chose.
    ended = {s.name: s.end for s in report.subtasks}
    started = {s.name: s.start for s in report.subtasks}
    assert started["take(spoon)"] >= max(ended["add(water)"], ended["add(coffee)"]) - 0.05


@pytest.mark.slow
def test_incremental_teaching_one_subtask_at_a_time_in_one_session(tmp_path):
    """Three rounds of teach ... done in one `kt run`: the robot asks for each open subtask in turn."""
    copy_bundled(tmp_path)
    task = tmp_path / "tasks" / "coffee.kt"
    report = run_task(task, seed=0, max_time=300.0, demo=tmp_path / "tasks" / "coffee_incremental.demo")
    assert report.success, [(v.name, v.detail) for v in report.verdicts]
    assert report.limits is not None and not report.limits.exceeded, report.limits.render()
    rounds = report.teaching_rounds
    assert len(rounds) == 3
    assert all(a < b for a, b in rounds) and all(b1 <= a2 for (_, b1), (a2, _) in zip(rounds, rounds[1:], strict=False))
    assert report.teaching_time == pytest.approx(sum(b - a for a, b in rounds))
    # Each round starts when the robot, left alone, reaches an open subtask and asks for help.
    asked = [a.time for a in report.announcements if a.text.startswith("I need help")]
    assert len(asked) == 3
    for (start, _), ask in zip(rounds, asked, strict=True):
        assert 0.0 <= start - ask < 0.1
    # Every round's schemas were written back into the task file, which is valid source.
    assert check_file(task) == []
    text = task.read_text(encoding="utf-8")
    for subtask in ("take(water)", "pour(water)", "take(coffee)", "pour(coffee)", "take(spoon)", "mix(spoon)"):
        assert f"schema({subtask}, [" in text
