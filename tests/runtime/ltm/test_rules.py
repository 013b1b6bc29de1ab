"""World rules: events unified with the prelude's rules become effects on state variables."""

from ktdsl.runtime.interface import GripperEvent, Percept, Speech
from ktdsl.runtime.rules import START, WorldRules, occurrence
from ktdsl.runtime.state import StateVariables
from tests.runtime.build import PRELUDE, rule, term


def fixture():
    state, assigned = StateVariables(), []
    return WorldRules(PRELUDE, state, assigned.append), state, assigned


def test_start_and_gripper_close_near_object():
    rules, state, _ = fixture()
    assert rules.fire(START) == ["set hand.free"]
    assert rules.fire(occurrence(GripperEvent("close", near="water"))) == ["set water.taken", "clear hand.free"]
    assert state.true_names() == ["water.taken"]


def test_guard_without_matching_fact_does_not_fire():
    rules, state, _ = fixture()
    assert rules.fire(occurrence(GripperEvent("open", near="cup"))) == []
    assert rules.fire(occurrence(GripperEvent("open", holding="water"))) == [
        "set water.used", "clear water.taken", "set hand.free"]


def test_speech_assigns_behaviour():
    rules, _, assigned = fixture()
    assert rules.fire(occurrence(Speech("i add water", ("i", "add", "water")))) == ["assign add(water)"]
    assert assigned == [term("add(water)")]
    assert rules.fire(occurrence(Speech("i add", ("i", "add")))) == []


def test_percept_rule_and_change_notification():
    state, seen = StateVariables(), []
    state.subscribe(lambda name, value: seen.append((name, value)))
    rules = WorldRules([rule("percept(lifted, Obj)", [], ["Obj.lifted", "~Obj.free"])], state, lambda b: None)
    rules.fire(occurrence(Percept("lifted", "water")))
    rules.fire(occurrence(Percept("lifted", "water")))
    assert seen == [("water.lifted", True)]  # clearing an unset variable and re-setting are no changes
    assert state["water.lifted"] and not state["water.free"] and not state["never.set"]
