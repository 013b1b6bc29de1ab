"""The run recorder on a real session: a pushed cup, a subtask that never becomes enabled; picking the likely cause."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ktdsl.grammar.checker import load_valid_program
from ktdsl.robot.judging.success import Verdict
from ktdsl.robot.manager.diagnosis import Cause, RunRecorder, most_likely_cause
from ktdsl.robot.manager.session import Session
from ktdsl.robot.sim.world import build_world
from ktdsl.runtime.ltm import LTM
from ktdsl.runtime.supervisor import Mode

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture
def untaught_pour() -> Session:
    """tasks/pour.kt as shipped (nothing learned yet), on seed 0, without particles (they do not matter here)."""
    program = load_valid_program(ROOT / "tasks" / "pour.kt")
    assert program.scene is not None and program.task is not None
    world = build_world(program.scene, seed=0, particles=False)
    ltm = LTM.from_statements(program.statements(), program.params, program.task)
    return Session.create(program, world, ltm, Mode.EXECUTE, speed=1.0)


def test_a_cup_moved_by_no_one_is_recorded_once_with_the_time(untaught_pour):
    session = untaught_pour
    recorder = RunRecorder(session)
    session.run(until=lambda s: False, max_time=0.5, on_step=recorder)
    assert recorder.causes == []
    moved_at = session.now
    pos, quat = session.world.body_pose("cup")
    session.world.set_body_pose("cup", pos + np.array([0.05, 0.0, 0.0]), quat)
    session.run(until=lambda s: False, max_time=0.5, on_step=recorder)
    pushed = [c for c in recorder.causes if c.kind == "pushed"]
    assert len(pushed) == 1
    assert pushed[0].object == "cup" and moved_at <= pushed[0].time <= moved_at + 0.05
    assert "cup left its place" in pushed[0].message


def test_a_subtask_that_never_became_enabled_names_the_releaser_that_stayed_false(untaught_pour):
    session = untaught_pour
    recorder = RunRecorder(session)
    # Untaught, the robot asks for help at take(water) and waits: pour(water) waits for water.taken.
    session.run(until=lambda s: False, max_time=1.0, on_step=recorder)
    assert session.supervisor.mode is Mode.WAITING_FOR_TEACHING
    stopped = session.now
    session.run(until=lambda s: False, max_time=0.2, on_step=recorder)  # the world settles, as after a run
    recorder.finish(session, ended_at=stopped)
    never = [c for c in recorder.causes if c.kind == "never_enabled"]
    assert [c.object for c in never] == ["water"]
    assert never[0].time == stopped
    assert never[0].message == "pour(water) never became enabled: its releaser water.taken (water.taken stayed false)"


def test_the_likely_cause_of_a_missed_expect_is_what_happened_to_its_object_first():
    causes = [
        Cause(3.0, "off_goal", "noa2(water)", "water", "noa2(water) ended 3.0 cm / 0.02 rad off its goal"),
        Cause(5.0, "pushed", "noa5(cup)", "cup", "cup left its place (touched by the arm)"),
        Cause(6.0, "slipped", "noa5(cup)", "water", "water slipped out of the closed gripper"),
    ]
    poured = Verdict("poured(water, cup)", "water", False, 0.1, "10% of the particles in, 80% needed", ("cup",))
    assert most_likely_cause(poured, causes) is causes[2]
    assert most_likely_cause(poured, causes[:2]) is causes[1]  # the cup was pushed away
    assert most_likely_cause(poured, causes[:1]) is causes[0]  # only the missed goal is left
    assert most_likely_cause(poured, []) is None
    passed = Verdict("poured(water, cup)", "water", True, 1.0, "100% of the particles in, 80% needed", ("cup",))
    assert most_likely_cause(passed, causes) is None
    fallen = Verdict("nothing knocked over", None, False, None, "cup (tilted 80°)", ("cup",))
    tipped = Cause(7.0, "knocked_over", "noa5(cup)", "cup", "cup fell over (touched by the arm)")
    assert most_likely_cause(fallen, [tipped]) is tipped
    assert most_likely_cause(fallen, [*causes, tipped]) is causes[1]  # what first happened to the cup


def test_the_likely_cause_follows_a_chain_of_events_back_to_its_start():
    carried = Cause(16.0, "pushed", "noa5(cup)", "cup", "cup left its place (carried by coworker_hand)")
    slipped = Cause(16.3, "slipped", "noa5(cup)", "water", "water slipped out of the closed gripper")
    fell = Cause(27.1, "knocked_over", "grip7(open)", "water", "water fell over (touched by the arm)")
    fallen = Verdict("nothing knocked over", None, False, None, "water (tilted 90°)", ("water",))
    assert most_likely_cause(fallen, [carried, slipped, fell]) is carried
    assert most_likely_cause(fallen, [slipped, fell]) is slipped
