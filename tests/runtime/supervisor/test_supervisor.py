"""The supervisor on replayed streams: teaching (Algorithm 1), execution (Eq. 2), waiting, stop/repeat, speech."""

from pathlib import Path

import pytest

from ktdsl.errors import KtError
from ktdsl.grammar.parser import parse_text
from ktdsl.grammar.program import load_program
from ktdsl.grammar.writeback import render_learned, write_learned
from ktdsl.runtime.dump import dump_json_text, dump_text
from ktdsl.runtime.fake import FakeRobot, run
from ktdsl.runtime.interface import ControlMode, GripperEvent, Percept, SegmentKind
from ktdsl.runtime.ltm import LTM
from ktdsl.runtime.supervisor import Mode, Supervisor
from ktdsl.runtime.terms import term_text
from ktdsl.runtime.wm import Status
from tests.runtime.build import COFFEE, POURING, grip, human_task, ltm, rule, say, schema, seg
from tests.runtime.scenarios import (
    COFFEE_TABLE,
    POURING_DISTANCES,
    add_demo,
    learned_coffee,
    near,
    teach_coffee,
    teach_pouring,
)

TASKS = Path(__file__).resolve().parents[3] / "tasks"


def dump(sup: Supervisor) -> str:
    return dump_text(sup.wm, sup.running_ids(), sup.waiting_ids())


def children(sup: Supervisor, parent: str) -> list[tuple[str, str]]:
    return [(c.text, c.releaser.text) for c in sup.wm.find(parent).children]


def pouring_frames() -> tuple[str, Supervisor]:
    sup, robot = teach_pouring(until=0.0)
    frames = []
    for label, t in (("t1 start", 0.0), ("t2 take(water) demonstrated", 4.0), ("t3 pour(water) opened", 5.2),
                     ("Fig. 7 after the demonstration", 9.0)):
        run(sup, robot, t)
        frames.append(f"# {label} (t = {robot.time - robot.dt:.2f} s)\n{dump(sup)}")
    return "\n".join(frames), sup


def test_pouring_teaching_builds_fig5_and_fig7(golden):
    text, sup = pouring_frames()
    assert children(sup, "take(water)") == [("foa1(water)", "true"), ("noa2(water)", "foa1.done"),
                                            ("grip3(close)", "noa2.done")]
    assert children(sup, "pour(water)") == [("foa4(cup)", "true"), ("noa5(cup)", "foa4.done"),
                                            ("foa6(world)", "noa5.done"), ("grip7(open)", "foa6.done")]
    assert sup.wm.status(sup.wm.find("add(water)")) is Status.ACCOMPLISHED
    assert sup.diagnostics == []
    golden("pouring_teach.txt", text)
    golden("pouring_teach.json", dump_json_text(sup.wm))


def test_pouring_learned_ltm_as_statements(golden):
    sup, _ = teach_pouring()
    text = render_learned(sup.ltm.learned_statements())
    assert parse_text(text).statements == tuple(sup.ltm.learned_statements())
    golden("pouring_learned.kt", text)


def test_teaching_ends_on_done_and_root_accomplished():
    sup, robot = teach_pouring(until=10.0)
    assert sup.mode is Mode.DONE
    assert [m for _, m in robot.modes] == [ControlMode.TEACH, ControlMode.EXECUTE, ControlMode.HOLD]
    assert sup.wm.find("add(water)").children == []  # pruned once teaching ended


def test_same_stream_gives_byte_identical_dumps():
    first, second = pouring_frames(), pouring_frames()
    assert first[0] == second[0]
    assert dump_json_text(first[1].wm) == dump_json_text(second[1].wm)
    assert first[1].trace == second[1].trace


def test_coffee_both_takes_compete_and_the_closer_wins_first_segment(golden):
    sup, _ = teach_coffee(until=1.9)
    enabled = [n.text for n in sup.wm.open_candidates()]
    assert enabled == ["take(water)", "take(coffee)"]
    golden("coffee_before_teaching.txt", dump(sup))
    for first, other in (("coffee", "water"), ("water", "coffee")):
        sup, _ = teach_coffee(until=2.1, first=first)
        assert children(sup, f"take({first})") == [(f"foa1({first})", "true")]
        assert children(sup, f"take({other})") == []


def test_coffee_teaching_attaches_every_segment(golden):
    sup, _ = teach_coffee(until=29.9)
    assert sup.diagnostics == []
    assert [len(sup.wm.find(t).children) for t in ("take(water)", "pour(water)", "take(coffee)", "pour(coffee)",
                                                   "take(spoon)", "mix(spoon)")] == [3, 4, 3, 4, 3, 4]
    # take(water) is new when its NOA-free demonstration starts, so its FOA is decoupled (releaser true).
    assert children(sup, "take(water)")[0] == ("foa8(water)", "true")
    golden("coffee_after_teaching.txt", dump(sup))


def execute(mem, distances, events=(), until=60.0):
    robot = FakeRobot(list(events), [(0.0, distances)], dt=0.05)
    sup = Supervisor(mem, robot)
    run(sup, robot, until)
    return sup, robot


def test_execution_runs_add_coffee_first_when_the_bottle_is_far():
    sup, robot = execute(learned_coffee(), {"water": 1.9, "coffee": 0.3, "spoon": 1.0, "cup": 0.6})
    assert sup.mode is Mode.DONE
    order = [name for name in robot.dispatched if name.startswith("foa") and not name.endswith(("(cup)", "(world)"))]
    assert order == ["foa1(coffee)", "foa8(water)", "foa15(spoon)"]
    assert len(robot.dispatched) == 21


def test_execution_follows_the_closer_object():
    sup, robot = execute(learned_coffee(), {"water": 0.2, "coffee": 0.9, "spoon": 1.0, "cup": 0.6})
    assert sup.mode is Mode.DONE and robot.dispatched[0] == "foa8(water)"
    # Once a subtask has started its μ grows, so the robot finishes it before switching (no task switching).
    assert robot.dispatched[:7] == ["foa8(water)", "noa9(water)", "grip10(close)", "foa11(cup)", "noa12(cup)",
                                    "foa13(world)", "grip14(open)"]


def test_person_takes_the_bottle_and_the_robot_switches_to_coffee():
    mem = learned_coffee()
    mem.rules.append(rule("percept(poured, Obj)", [], ["Obj.used"]))
    table = {"water": 0.2, "coffee": 0.9, "spoon": 1.0, "cup": 0.6}
    robot = FakeRobot([say(1.0, "i add water"), (20.0, Percept("poured", "water"))],
                      [(0.0, table), (0.8, {k: v for k, v in table.items() if k != "water"})], dt=0.05)
    sup = Supervisor(mem, robot)
    run(sup, robot, 0.5)
    assert robot.dispatched == ["foa8(water)"]
    run(sup, robot, 1.2)
    assert robot.dispatched == ["foa8(water)", "foa1(coffee)"]
    assert any("pre-empts foa8(water)" in line for line in sup.trace)
    assert sup.wm.status(sup.wm.find("add(water)")) is Status.ASSIGNED_TO_HUMAN
    run(sup, robot, 60.0)
    assert sup.mode is Mode.DONE
    assert not any("water)" in name for name in robot.dispatched[1:])


def test_open_task_asks_for_teaching_then_teach_and_done():
    events = [say(1.0, "teach"), *add_demo(2.0, "water"), say(11.0, "done")]
    robot = FakeRobot(events, [(0.0, {"water": 0.5, "cup": 0.9})], dt=0.05)
    sup = Supervisor(ltm(POURING, "add(water)"), robot)
    run(sup, robot, 0.5)
    assert sup.mode is Mode.WAITING_FOR_TEACHING
    assert robot.announcements[-1][1] == "I need help: teach me take(water)"
    assert "[?] take(water) <open>" in dump(sup)
    run(sup, robot, 1.5)
    assert sup.mode is Mode.TEACH and robot.modes[-1][1] is ControlMode.TEACH
    run(sup, robot, 12.0)
    assert sup.mode is Mode.DONE and len(sup.ltm.learned_statements()) == 2 + 7


def test_stop_then_repeat_restarts_the_interrupted_subtask():
    mem = teach_pouring()[0].ltm
    sup, robot = execute(mem, {"water": 0.3, "cup": 0.6}, [say(4.2, "stop"), say(6.0, "repeat")], until=4.0)
    assert robot.dispatched[-1] == "foa4(cup)"
    run(sup, robot, 5.9)
    assert sup.mode is Mode.STOPPED and robot.modes[-1][1] is ControlMode.HOLD
    stopped = len(robot.dispatched)
    run(sup, robot, 6.1)
    assert sup.mode is Mode.EXECUTE and robot.dispatched[stopped:] == ["foa4(cup)"]
    run(sup, robot, 30.0)
    assert sup.mode is Mode.DONE


def test_repeat_after_the_grasp_closed_during_the_stop_goes_on_from_the_grasp():
    # `stop` comes just after grip3(close) is dispatched; the fingers close anyway (the Robot Manager
    # reports it), so water.taken holds. Going back to foa1(water) would reach for the bottle in the hand.
    mem = teach_pouring()[0].ltm
    closed = (3.2, GripperEvent("close", near="water", holding=None))
    sup, robot = execute(mem, {"water": 0.3, "cup": 0.6}, [say(3.05, "stop"), closed, say(5.0, "repeat")], until=4.9)
    assert robot.dispatched[-1] == "grip3(close)" and sup.mode is Mode.STOPPED
    assert sup.state.get("water.taken")
    stopped = len(robot.dispatched)
    run(sup, robot, 5.1)
    assert robot.dispatched[stopped:] == ["grip3(close)"]
    assert robot.announcements[-1] == (5.0, "repeating: take(water) from grip3")
    run(sup, robot, 30.0)
    assert sup.mode is Mode.DONE and robot.dispatched[stopped + 1] == "foa4(cup)"


def test_unknown_speech_is_reported_never_raised_and_cues_are_understood():
    robot = FakeRobot([say(0.1, "make me a sandwich"), say(0.2, "coffee"), say(0.3, "close"), say(0.4, "teach")],
                      [(0.0, {"water": 0.5, "coffee": 0.5})], dt=0.05)
    sup = Supervisor(ltm(COFFEE, "preparecoffee"), robot, mode=Mode.WAITING_FOR_TEACHING)
    run(sup, robot, 0.5)
    assert [d.message for d in sup.diagnostics] == ["I did not understand 'make me a sandwich'"]
    assert robot.announcements[0] == (0.1, "I did not understand 'make me a sandwich'")
    assert sup.mode is Mode.TEACH
    # add(coffee) and take(coffee) both target coffee: +1 inherited, +1 own.
    assert sup.wm.magnitude(sup.wm.find("take(coffee)")) == 3.0
    assert sup.wm.magnitude(sup.wm.find("take(water)")) == 1.0


def test_done_outside_teaching_is_a_diagnostic():
    robot = FakeRobot([say(0.1, "done")], [(0.0, {})], dt=0.05)
    sup = Supervisor(ltm(POURING, "add(water)"), robot, mode=Mode.STOPPED)
    run(sup, robot, 0.2)
    assert [d.message for d in sup.diagnostics] == ["'done' ignored: not teaching"]


def test_segment_before_any_subtask_is_enabled_is_a_diagnostic():
    robot = FakeRobot([seg(0.0, 2.0, SegmentKind.FOA, "water")], [(0.0, {"water": 0.5})], dt=0.05)
    held = [rule("start", [], ["~hand.free"])]
    sup = Supervisor(ltm([*POURING, *held], "add(water)"), robot, mode=Mode.TEACH)
    run(sup, robot, 3.0)
    assert [d.message for d in sup.diagnostics] == ["no enabled open subtask can take the foa segment"]


def test_withdrawing_after_the_release_stays_with_the_subtask_and_is_awaited():
    withdraw = [seg(8.0, 9.0, SegmentKind.NOA, "water"), seg(9.0, 10.0, SegmentKind.FOA, "world")]
    events = [*add_demo(0.0, "water"), *withdraw]
    robot = FakeRobot(events, POURING_DISTANCES, dt=0.05)
    sup = Supervisor(ltm(POURING, "add(water)"), robot, mode=Mode.TEACH)
    run(sup, robot, 11.0)
    assert sup.diagnostics == []
    assert children(sup, "pour(water)")[-3:] == [("grip7(open)", "foa6.done"), ("noa8(water)", "grip7.done"),
                                                 ("foa9(world)", "noa8.done")]
    learned = {term_text(s.head): s for s in sup.ltm.learned_statements() if s.kind == "schema"}
    assert learned["pour(water)"].post == parse_text("task x. open x -> water.used & foa9.done.").statements[1].post


@pytest.mark.parametrize("pieces", [1, 2])
def test_withdrawing_from_the_bottle_is_not_taken_by_the_next_enabled_subtask(pieces):
    """However many pieces the spheres cut the withdrawal into, they stay with pour(water)."""
    withdraw = [seg(8.0 + i * 0.5, 8.5 + i * 0.5, SegmentKind.NOA, "water") for i in range(pieces)]
    events = [*add_demo(0.0, "water"), *withdraw, *add_demo(10.0, "coffee")]
    table = {"water": 0.1, "coffee": 0.4, "cup": 0.5, "spoon": 0.6}
    robot = FakeRobot(events, [(0.0, table)], dt=0.05)
    sup = Supervisor(ltm(COFFEE, "preparecoffee"), robot, mode=Mode.TEACH)
    run(sup, robot, 9.5)
    last = 7 + pieces
    assert children(sup, "pour(water)")[-1] == (f"noa{last}(water)", f"{'grip7' if pieces == 1 else 'noa8'}.done")
    run(sup, robot, 19.0)
    # take(coffee) starts with a FOA of its own, so it stays free to run before add(water).
    assert children(sup, "take(coffee)")[0] == (f"foa{last + 1}(coffee)", "true")


def test_human_task_is_announced_waited_for_and_never_dispatched():
    statements = [schema("serve", [("uncap(water)", "true"), ("add(water)", "water.open")], "water.used"),
                  human_task("uncap(Obj)", "Obj.open"), *POURING]
    mem = teach_pouring()[0].ltm
    mem = ltm([*statements, *mem.learned_statements()], "serve")
    robot = FakeRobot([(2.0, Percept("opened", "water"))], [(0.0, {"water": 0.3, "cup": 0.6})], dt=0.05)
    mem.rules.append(rule("percept(opened, Obj)", [], ["Obj.open"]))
    sup = Supervisor(mem, robot)
    run(sup, robot, 1.0)
    assert robot.dispatched == [] and robot.announcements[0][1] == "Your turn: uncap(water)"
    assert "[H] uncap(water) <human>" in sup.dump_text()
    run(sup, robot, 30.0)
    assert sup.mode is Mode.DONE and robot.dispatched[0] == "foa1(water)"


def test_noa_opening_a_new_subtask_chains_to_the_globally_previous_segment():
    events = [*add_demo(0.0, "water")[:4], seg(3.5, 4.0, SegmentKind.NOA, "water")]
    robot = FakeRobot(events, [(0.0, {"water": 0.1, "cup": 0.9})], dt=0.05)
    sup = Supervisor(ltm(POURING, "add(water)"), robot, mode=Mode.TEACH)
    run(sup, robot, 4.5)
    assert children(sup, "pour(water)") == [("noa4(water)", "grip3.done")]


def test_task_file_taught_written_back_reloaded_and_executed(tmp_path):
    path = tmp_path / "pour.kt"
    original = (TASKS / "pour.kt").read_text()
    path.write_text(original)
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "drinks.kt").write_text((TASKS / "lib" / "drinks.kt").read_text())
    robot = FakeRobot([*add_demo(0.0, "water"), say(9.5, "done")], POURING_DISTANCES, dt=0.05)
    sup = Supervisor(LTM.from_program(load_program(path)), robot, mode=Mode.TEACH)
    run(sup, robot, 10.0)
    write_learned(path, sup.ltm.learned_statements())
    assert path.read_text().startswith(original)
    program = load_program(path)
    assert len(program.primitives) == 7
    robot = FakeRobot([], [(0.0, {"water": 0.5, "cup": 0.7})], dt=0.05)
    sup = Supervisor(LTM.from_program(program), robot)
    run(sup, robot, 30.0)
    assert sup.mode is Mode.DONE and len(robot.dispatched) == 7
    # Re-teaching nothing new keeps the learned part: write-back of the same LTM is byte-identical.
    before = path.read_text()
    write_learned(path, LTM.from_program(program).learned_statements())
    assert path.read_text() == before


def test_library_without_task_is_a_clear_error(tmp_path):
    path = tmp_path / "lib.kt"
    path.write_text("open take(Obj) -> Obj.taken.\n")
    with pytest.raises(KtError, match="no 'task' statement"):
        LTM.from_program(load_program(path))


def test_chained_segment_starts_in_the_tick_its_predecessor_ends():
    sup, robot = execute(learned_coffee(), {"water": 0.2, "coffee": 0.9, "spoon": 1.0, "cup": 0.6}, until=3.5)
    times = {d.name: d.time for d in robot.dispatches}
    assert times["noa9(water)"] == 2.0  # foa8 lasts 2.0 s
    assert times["grip10(close)"] == 3.0


@pytest.mark.parametrize("path", sorted(TASKS.glob("*.kt")), ids=lambda p: p.name)
def test_every_task_file_allocates_and_asks_to_be_taught(path):
    robot = FakeRobot([], [(0.0, {})], dt=0.05)
    sup = Supervisor(LTM.from_program(load_program(path)), robot)
    run(sup, robot, 0.2)
    assert sup.mode in (Mode.WAITING_FOR_TEACHING, Mode.EXECUTE)
    assert sup.diagnostics == []


def test_tea_reuses_the_learned_add_water_and_asks_only_for_add_tea(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "tea.kt").write_text((TASKS / "tea.kt").read_text())
    (tmp_path / "lib" / "drinks.kt").write_text((TASKS / "lib" / "drinks.kt").read_text())
    write_learned(tmp_path / "lib" / "drinks.kt", teach_pouring()[0].ltm.learned_statements())
    table = {"water": 0.5, "tea": 0.6, "cup": 0.7}
    events = [say(10.5, "teach"), *add_demo(11.0, "tea"), say(20.0, "done")]
    robot = FakeRobot(events, [(0.0, table)], dt=0.05)
    sup = Supervisor(LTM.from_program(load_program(tmp_path / "tea.kt")), robot)
    run(sup, robot, 10.0)
    assert robot.dispatched[:1] == ["foa1(water)"] and len(robot.dispatched) == 7
    assert sup.mode is Mode.WAITING_FOR_TEACHING
    assert robot.announcements[-1][1] == "I need help: teach me take(tea)"
    run(sup, robot, 21.0)
    assert sup.mode is Mode.DONE
    heads = [term_text(s.head) for s in sup.ltm.learned_statements()]
    assert heads[:2] == ["take(tea)", "pour(tea)"] and heads[2] == "foa8(tea)"


def test_a_finishing_subtask_withdraws_after_the_release_before_the_task_is_done():
    events = [*add_demo(0.0, "water"), seg(8.0, 9.0, SegmentKind.NOA, "water"), say(9.5, "done")]
    teacher = FakeRobot(events, POURING_DISTANCES, dt=0.05)
    taught = Supervisor(ltm(POURING, "add(water)"), teacher, mode=Mode.TEACH)
    run(taught, teacher, 10.0)
    robot = FakeRobot([], [(0.0, {"water": 0.3, "cup": 0.6})], dt=0.05)
    sup = Supervisor(ltm([*POURING, *taught.ltm.learned_statements()], "add(water)"), robot)
    run(sup, robot, 40.0)
    # The release clears water.taken, pour(water)'s releaser, yet the withdrawal still runs, and only then
    # are pour(water) and the task accomplished.
    assert robot.dispatched[-2:] == ["grip7(open)", "noa8(water)"]
    assert sup.mode is Mode.DONE
    done_at = {line.split()[-1]: float(line.split()[0]) for line in sup.trace if " done " in f" {line} "}
    accomplished = next(float(line.split()[0]) for line in sup.trace if "accomplished" in line)
    assert accomplished >= done_at["noa8(water)"]


def test_a_motion_cut_after_the_grasp_is_finished_before_the_next_subtask_that_chains_to_it():
    # The lift after a grasp closes before the gripper reports holding the bottle, so Algorithm 1 gives it
    # to take(water); pour(water) then opens with a NOA, chained to that lift (the globally previous segment).
    gripper_segment, grasped = grip(3.5, "close", near="water")
    events = [*add_demo(0.0, "water")[:2], gripper_segment, seg(3.5, 3.6, SegmentKind.NOA, "water"),
              (3.7, grasped[1]), seg(3.7, 5.0, SegmentKind.NOA, "cup"), *grip(6.0, "open", holding="water"),
              say(7.0, "done")]
    teacher = FakeRobot(events, POURING_DISTANCES, dt=0.05)
    taught = Supervisor(ltm(POURING, "add(water)"), teacher, mode=Mode.TEACH)
    run(taught, teacher, 6.5)
    assert children(taught, "take(water)")[-1] == ("noa4(water)", "grip3.done")
    assert children(taught, "pour(water)")[0] == ("noa5(cup)", "noa4.done")
    run(taught, teacher, 8.0)
    robot = FakeRobot([], [(0.0, {"water": 0.3, "cup": 0.6})], dt=0.05)
    sup = Supervisor(ltm([*POURING, *taught.ltm.learned_statements()], "add(water)"), robot)
    run(sup, robot, 40.0)
    assert robot.dispatched == ["foa1(water)", "noa2(water)", "grip3(close)", "noa4(water)", "noa5(cup)",
                                "grip6(open)"]
    assert sup.mode is Mode.DONE


def test_a_subtask_chained_to_one_the_person_did_still_runs():
    """take(coffee) was taught starting near the cup, so it is chained to pour(water)'s last segment.

    When the person takes add(water) over, that segment never runs; the handed-over subtask's segments
    count as done, so the robot switches to the coffee at once (otherwise it waits forever).
    """
    events = [*add_demo(0.0, "water"), seg(8.0, 9.0, SegmentKind.NOA, "cup"), *add_demo(9.0, "coffee"),
              *add_demo(19.0, "spoon"), say(29.0, "done")]
    distances = [(0.0, COFFEE_TABLE), (2.0, near("water", COFFEE_TABLE)), (9.0, COFFEE_TABLE),
                 (11.0, near("coffee", COFFEE_TABLE)), (19.0, COFFEE_TABLE), (21.0, near("spoon", COFFEE_TABLE))]
    teacher = FakeRobot(events, distances, dt=0.05)
    taught = Supervisor(ltm(COFFEE, "preparecoffee"), teacher, mode=Mode.TEACH)
    run(taught, teacher, 31.0)
    assert "schema(take(coffee), [(noa8(cup), grip7.done)," in render_learned(taught.ltm.learned_statements())
    mem = taught.ltm
    mem.rules.append(rule("percept(poured, Obj)", [], ["Obj.used"]))
    robot = FakeRobot([say(0.5, "i add water"), (5.0, Percept("poured", "water"))],
                      [(0.0, {"water": 0.9, "coffee": 0.5, "spoon": 1.0, "cup": 0.6})], dt=0.05)
    sup = Supervisor(mem, robot)
    run(sup, robot, 1.0)
    assert robot.dispatched == ["foa1(water)", "noa8(cup)"]
    run(sup, robot, 60.0)
    assert sup.mode is Mode.DONE
    assert not any("water)" in name for name in robot.dispatched[1:])


def test_a_dropped_object_makes_its_take_allocated_again_and_the_pour_start_over():
    mem = teach_pouring()[0].ltm
    mem.rules.append(rule("percept(dropped, Obj)", [], ["~Obj.taken", "hand.free"]))
    sup, robot = execute(mem, {"water": 0.3, "cup": 0.6}, [(4.3, Percept("dropped", "water"))], until=4.2)
    assert robot.dispatched[-1] == "foa4(cup)"
    run(sup, robot, 4.5)
    assert (4.3, "I lost water: take(water) again") in [(round(t, 2), text) for t, text in robot.announcements]
    assert robot.dispatched[-1] == "foa1(water)"  # the take from its first segment, not the carry
    assert sup.wm.status(sup.wm.find("take(water)")) is not Status.ACCOMPLISHED
    run(sup, robot, 40.0)
    assert sup.mode is Mode.DONE
    assert robot.dispatched.count("foa4(cup)") == 2


def test_a_motion_aimed_at_an_unseen_object_waits_and_says_so():
    mem = teach_pouring()[0].ltm
    events = [(0.0, Percept("occluded", "water")), (2.0, Percept("visible", "water"))]
    sup, robot = execute(mem, {"water": 0.3, "cup": 0.6}, events, until=1.9)
    assert robot.dispatched == [] and robot.modes[-1][1] is ControlMode.HOLD
    assert [text for _, text in robot.announcements] == ["waiting for water: I cannot see it"]
    run(sup, robot, 2.2)
    assert robot.dispatched == ["foa1(water)"] and robot.announcements[-1][1] == "I see water again"


def test_a_dropped_object_lying_fallen_over_is_waited_for_until_it_stands_again():
    mem = teach_pouring()[0].ltm
    mem.rules.append(rule("percept(dropped, Obj)", [], ["~Obj.taken", "hand.free"]))
    events = [(4.3, Percept("dropped", "water")), (4.6, Percept("fallen", "water")), (8.0, Percept("upright", "water"))]
    sup, robot = execute(mem, {"water": 0.3, "cup": 0.6}, events, until=4.5)
    assert robot.dispatched[-1] == "foa1(water)"
    run(sup, robot, 7.9)
    # The taught grasp is not tried on a bottle lying on its side: the reach is given up and the arm holds.
    assert robot.dispatched[-1] == "foa1(water)" and robot.dispatched.count("foa1(water)") == 2
    assert robot.announcements[-1] == (4.6, "waiting for water: it has fallen over; please stand it up")
    assert robot.modes[-1][1] is ControlMode.HOLD
    run(sup, robot, 8.2)
    assert robot.announcements[-1][1] == "water stands again" and robot.dispatched.count("foa1(water)") == 3
    run(sup, robot, 40.0)
    assert sup.mode is Mode.DONE
