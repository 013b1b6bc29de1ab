"""The example tasks a new user wrote from the docs (tasks/examples/): taught on one placement, run on three others."""

from __future__ import annotations

import pytest

from ktdsl.robot.manager.execution import run_task
from ktdsl.robot.manager.teaching import teach_task
from tests.scratch import copy_bundled

EXAMPLES = {
    "tea_bag": None,
    "coffee_only": None,
    "stir_for_person": "scenarios/person_pours.scn",
}
"""Each example task and the scenario of what the person does while it runs (None: nobody)."""


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_an_example_taught_once_succeeds_on_three_other_placements(tmp_path, name):
    copy_bundled(tmp_path)
    task = tmp_path / "tasks" / "examples" / f"{name}.kt"
    teach_task(task, demo=task.with_suffix(".demo"), seed=0)
    scenario = EXAMPLES[name]
    for seed in (1, 2, 3):
        report = run_task(task, seed=seed, max_time=200.0, scenario=tmp_path / scenario if scenario else None)
        assert report.success, (seed, [(v.name, v.detail) for v in report.verdicts], report.diagnostics)
