"""The WM and alive: expansion, μ propagation, Eq. 2 arbitration, deallocation, cueing, monitoring."""

import pytest

from ktdsl.grammar.model import Primitive
from ktdsl.runtime.interface import SegmentKind
from ktdsl.runtime.state import StateVariables
from ktdsl.runtime.wm import Resource, Status, WorkingMemory
from tests.runtime.build import COFFEE, ltm, motion, open_task, schema, term


def wm_of(statements, task, **params):
    state = StateVariables()
    return WorkingMemory(ltm(statements, task, **params), state), state


def prim(head: str, kind: SegmentKind = SegmentKind.FOA) -> Primitive:
    target = term(head).args[0].name
    return motion(kind, target).model_copy(update={"head": term(head)})


def test_alive_expands_coffee_like_fig8():
    wm, state = wm_of(COFFEE, "preparecoffee")
    state.set("hand.free")
    wm.update(0.0, {"water": 0.6, "coffee": 0.4, "spoon": 0.8})
    assert [n.text for n in wm] == ["alive", "preparecoffee", "add(water)", "take(water)", "pour(water)",
                                    "add(coffee)", "take(coffee)", "pour(coffee)", "use(spoon)", "take(spoon)",
                                    "mix(spoon)"]
    status = {n.text: wm.status(n) for n in wm}
    assert status["take(water)"] is status["take(coffee)"] is Status.ENABLED
    assert status["pour(water)"] is Status.DISABLED
    assert status["use(spoon)"] is status["take(spoon)"] is Status.DISABLED  # needs water.used & coffee.used


def test_mu_propagates_with_k_1_to_all_descendants():
    statements = [
        schema("job", [("a(x)", "true"), ("b(x)", "true"), ("sub(x)", "true")], "never.x"),
        schema("sub(X)", [("c(X)", "true"), ("d(X)", "true")], "never.y"),
        open_task("a(X)", "a.ok"), open_task("b(X)", "b.ok"), open_task("c(X)", "c.ok"), open_task("d(X)", "d.ok"),
    ]
    wm, state = wm_of(statements, "job", magnitude_increment=1.0)
    mu = lambda text: wm.magnitude(wm.find(text))  # noqa: E731
    wm.update(0.0, {})
    assert [mu(t) for t in ("job", "a(x)", "sub(x)", "c(x)")] == [1.0, 1.0, 1.0, 1.0]
    state.set("a.ok")
    wm.update(1.0, {}, force=True)
    assert [mu(t) for t in ("job", "b(x)", "sub(x)", "c(x)", "d(x)")] == [1.0, 2.0, 2.0, 2.0, 2.0]
    state.set("b.ok")
    state.set("c.ok")
    wm.update(2.0, {}, force=True)
    # job has 2 accomplished children (+2 for all below it), sub has 1 (+1 more for d).
    assert [mu(t) for t in ("sub(x)", "d(x)")] == [3.0, 4.0]


def wta(distances, cue=None):
    statements = [schema("job", [("foa1(a)", "true"), ("foa2(b)", "true"), ("foa3(c)", "true")], "never.x"),
                  prim("foa1(a)"), prim("foa2(b)"), prim("foa3(c)")]
    wm, _ = wm_of(statements, "job")
    if cue:
        wm.cue(cue)
    wm.update(0.0, distances)
    return wm.winners[Resource.ARM].text, [round(wm.emphasis(wm.find(t)), 6) for t in ("foa1(a)", "foa2(b)", "foa3(c)")]


def test_wta_over_three_competitors_closest_wins():
    winner, e = wta({"a": 1.0, "b": 0.5, "c": 1.5})
    assert winner == "foa2(b)"
    assert e == pytest.approx([1 / 0.55, 1 / 0.325, 1 / 0.775])


def test_wta_tie_goes_to_earliest_allocated():
    assert wta({"a": 0.5, "b": 0.5, "c": 0.5})[0] == "foa1(a)"
    assert wta({"a": 0.7, "b": 0.5, "c": 0.5})[0] == "foa2(b)"


def test_cue_raises_magnitude_and_wins():
    assert wta({"a": 1.0, "b": 0.5, "c": 0.9})[0] == "foa2(b)"
    winner, e = wta({"a": 1.0, "b": 0.5, "c": 0.9}, cue="c")
    assert winner == "foa3(c)" and e[2] == pytest.approx(2 / 0.505)


def test_missing_object_counts_as_r_max_and_world_as_zero():
    statements = [schema("job", [("foa1(a)", "true"), ("foa2(world)", "true")], "never.x"),
                  prim("foa1(a)"), prim("foa2(world)")]
    wm, _ = wm_of(statements, "job")
    wm.update(0.0, {})
    assert wm.emphasis(wm.find("foa1(a)")) == pytest.approx(1.0)
    assert wm.emphasis(wm.find("foa2(world)")) == pytest.approx(10.0)


def test_gripper_segment_takes_gripper_and_keeps_arm_still():
    statements = [schema("job", [("foa1(a)", "true"), ("grip2(close)", "true")], "never.x"),
                  prim("foa1(a)"), prim("grip2(close)", SegmentKind.GRIPPER)]
    wm, _ = wm_of(statements, "job")
    wm.update(0.0, {"a": 0.1})
    assert wm.winners[Resource.GRIPPER].text == "grip2(close)" and wm.winners[Resource.ARM] is None


def test_accomplished_node_is_deallocated_and_stays_accomplished():
    wm, state = wm_of(COFFEE, "preparecoffee")
    state.set("hand.free")
    wm.update(0.0, {})
    add_water = wm.find("add(water)")
    state.set("water.used")
    done = wm.update(0.1, {}, force=True)
    assert add_water in done and add_water.children == []
    assert "take(water)" not in [n.text for n in wm]
    state.clear("water.used")
    wm.update(0.2, {}, force=True)
    assert wm.status(add_water) is Status.ACCOMPLISHED
    # add(water) counts for preparecoffee's other children: μ = 1 + 1.
    assert wm.magnitude(wm.find("take(coffee)")) == 2.0


def test_concrete_behaviours_are_monitored_at_their_emphasis_frequency():
    statements = [schema("job", [("foa1(a)", "go.now")], "never.x"), prim("foa1(a)")]
    wm, state = wm_of(statements, "job")
    wm.update(0.0, {"a": 2.0})  # λ = 1 s, μ = 1: next check at t = 1
    state.set("go.now")
    wm.update(0.5, {"a": 2.0})
    assert wm.winners[Resource.ARM] is None
    wm.update(1.0, {"a": 2.0})
    assert wm.winners[Resource.ARM].text == "foa1(a)"


def test_assign_hands_subtree_to_human():
    wm, state = wm_of(COFFEE, "preparecoffee")
    state.set("hand.free")
    wm.assign(term("add(water)"))
    wm.update(0.0, {})
    assert {n.text for n in wm if wm.status(n) is Status.ASSIGNED_TO_HUMAN} == {
        "add(water)", "take(water)", "pour(water)"}
    assert [n.text for n in wm.open_candidates()] == ["take(coffee)"]
