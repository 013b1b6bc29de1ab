"""Injected faults have their effect in a short seeded run, and the robot recovers as the framework allows.

The pour is the one a real ``kt teach tasks/pour.kt --seed 0`` learned (fixtures/pour_learned.kt),
written back into a scratch copy, so no test pays for a teaching. At seed 0 (the run starts at
0.6 s, after the world settles) it reaches for the bottle with foa1 until 2.7 s, closes in with
noa2 until 7.1 s, grasps, and carries the bottle with foa4 and noa5 from 7.15 s.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ktdsl.errors import KtSemanticError
from ktdsl.grammar.parser import parse_text
from ktdsl.robot.manager.execution import run_task
from ktdsl.robot.manager.teaching import write_back
from ktdsl.robot.people.fault_injector import MISHEARD_WORDS, FaultInjector
from ktdsl.robot.people.fault_script import parse_faults
from ktdsl.robot.people.speech_input import SpeechSchedule, parse_lines
from ktdsl.robot.sim.perception import Perception
from ktdsl.robot.sim.world import build_world
from ktdsl.runtime.interface import Speech
from tests.scratch import copy_bundled

LEARNED = Path(__file__).parent / "fixtures/pour_learned.kt"
SCENE = Path(__file__).resolve().parents[3] / "scenes/kitchen.xml"


@pytest.fixture(scope="module")
def pour(tmp_path_factory) -> Path:
    root = copy_bundled(tmp_path_factory.mktemp("faults"))
    task = root / "tasks/pour.kt"
    write_back(task, task, parse_text(LEARNED.read_text(), "learned").statements)
    return task


def faults(text: str):
    return parse_faults(text.replace(";", "\n"), "test.flt")


@pytest.mark.slow
def test_a_push_moves_the_object_and_perception_sees_it(pour: Path) -> None:
    seen: list[np.ndarray] = []
    report = run_task(pour, seed=0, max_time=1.5, faults=faults("push cup by 0.05 0.02 0 at 1.0"),
                      on_step=lambda s: seen.append(s.robot.perception.pose("cup").pos.copy()))
    shift = seen[-1] - seen[0]
    assert np.allclose(shift[:2], [0.05, 0.02], atol=0.005)
    assert [f.text for f in report.faults] == ["push cup by 0.05 0.02 0 m"]


@pytest.mark.slow
def test_a_moved_target_is_followed_by_the_playing_motion(pour: Path) -> None:
    goals: list[tuple[float, str, np.ndarray]] = []

    def goal(session) -> None:
        playing = session.robot.motion_goal()
        if playing is not None:
            goals.append((session.now, playing[0], playing[1][:3].copy()))

    world = build_world(SCENE, seed=0, arm=False, particles=False)
    water, cup = world.body_pose("water")[0][:2], world.body_pose("cup")[0][:2]
    x, y = water + 0.08 * (cup - water) / np.linalg.norm(water - cup)  # 8 cm nearer the cup, away from the hand
    run_task(pour, seed=0, max_time=5.0, faults=faults(f"move water to {x:.4f} {y:.4f} at 5.0"), on_step=goal)
    before = next(g for t, name, g in reversed(goals) if t < 5.0)
    after = goals[-1]
    assert after[1].startswith("noa")  # the near-object DMP, whose goal was latched when it began
    assert np.linalg.norm(after[2][:2] - before[:2]) > 0.05


@pytest.mark.slow
def test_a_slip_drops_the_bottle_and_take_is_allocated_again(pour: Path) -> None:
    traces: list[list[str]] = []
    report = run_task(pour, seed=0, max_time=10.0, faults=faults("slip at 9.0"),
                      on_step=lambda s: traces.append(s.supervisor.trace) if not traces else None)
    assert any(f.text == "slip: water falls from the gripper" for f in report.faults)
    assert "I lost water: take(water) again" in [a.text for a in report.announcements]
    trace = traces[0]
    dropped = next(i for i, line in enumerate(trace) if "dropped water; reallocate take(water)" in line)
    assert any(line.split()[1:3] == ["dispatch", "foa1(water)"] for line in trace[dropped:])


@pytest.mark.slow
def test_a_bottle_dropped_mid_pour_lies_fallen_over_and_the_robot_waits_instead_of_grasping_it(pour: Path) -> None:
    # Dropped while tipped over the cup, the bottle ends on its side: the grasp taught on it upright would
    # close on nothing and the pour after it pour nothing, so the reach is given up and the robot says why.
    report = run_task(pour, seed=0, max_time=15.0, faults=faults("slip at 12.0"))
    said = [a.text for a in report.announcements]
    assert said[:2] == ["I lost water: take(water) again", "waiting for water: it has fallen over; please stand it up"]
    assert next(a.time for a in report.announcements if a.text.startswith("waiting")) < 13.0


@pytest.mark.slow
def test_an_occluded_target_makes_the_robot_say_it_waits_then_the_run_stops_without_progress(pour: Path) -> None:
    report = run_task(pour, seed=0, max_time=40.0, faults=faults("occlude water from 1.0 for 60"))
    said = [(round(a.time, 1), a.text) for a in report.announcements]
    assert said[0][1] == "waiting for water: I cannot see it" and said[0][0] < 1.5
    assert report.stalled is not None and report.stalled.startswith("no progress for 20 s: waiting for water")
    assert not report.success and 20.0 < report.sim_time_s < 22.0
    assert report.limits is not None and report.limits.peak_torque_ratio < 1.0


@pytest.mark.slow
def test_a_stop_that_no_repeat_follows_stops_the_run_after_20_s_and_says_why(pour: Path) -> None:
    report = run_task(pour, seed=0, max_time=40.0, speech=SpeechSchedule(parse_lines(["@1.5 stop"])[0]))
    assert report.stalled == "no progress for 20 s: stopped: `stop` was heard, and no `repeat` or `teach` came after it"
    assert not report.success and 21.0 < report.sim_time_s < 22.0


@pytest.mark.slow
def test_a_shove_pushes_the_hand_aside_while_it_lasts(pour: Path) -> None:
    def tcp_y(fault_lines: str) -> tuple[np.ndarray, np.ndarray]:
        times, ys = [], []

        def probe(session) -> None:
            times.append(session.now)
            ys.append(session.robot.tcp_pose()[1])

        run_task(pour, seed=0, max_time=2.0, faults=faults(fault_lines), on_step=probe)
        return np.asarray(times), np.asarray(ys)

    times, calm = tcp_y("")
    _, shoved = tcp_y("shove 40 N along 0 1 0 at 1.0 for 0.8")
    deflection = shoved - calm
    assert np.all(deflection[times < 1.0] == 0.0)
    assert deflection[(times > 1.2) & (times < 1.8)].min() > 0.003  # pushed along +y against the impedance


def test_noise_and_occlusion_change_only_what_perception_reports() -> None:
    world = build_world(SCENE, seed=0, arm=False)
    perception = Perception(world, rate=1000.0)
    truth = world.body_pose("cup")[0]
    perception.jitter("cup", 0.02, np.random.default_rng(0))
    world.data.time += 0.001
    perception.update()
    assert 0.005 < np.linalg.norm(perception.pose("cup").pos - truth) < 0.1
    assert np.allclose(perception.pose("water").pos, world.body_pose("water")[0])
    perception.jitter("cup", 0.0, np.random.default_rng(0))
    perception.hide("water", True)
    world.data.time += 0.001
    perception.update()
    assert perception.pose("water").stale and not perception.pose("cup").stale


@pytest.fixture(scope="module")
def kitchen():
    return build_world(SCENE, seed=0)


def test_a_fault_on_an_unknown_object_is_located(kitchen) -> None:
    with pytest.raises(KtSemanticError) as raised:
        FaultInjector(kitchen, Perception(kitchen), faults("slip at 2\npush mug by 0 0 0.1 at 1"))
    assert str(raised.value).startswith("test.flt:2:6: unknown object 'mug'; the scene has: ")


def test_mishearing_is_seeded_and_never_another_command(kitchen) -> None:
    world = kitchen
    perception = Perception(world)
    said = Speech("stop", ("stop",))
    always = FaultInjector(world, perception, faults("mishear 1"), seed=3)
    never = FaultInjector(world, perception, faults("mishear 0"), seed=3)
    heard = [always.hear(said).text for _ in range(8)]
    assert all(word in MISHEARD_WORDS for word in heard)
    again = FaultInjector(world, perception, faults("mishear 1"), seed=3)
    assert [again.hear(said).text for _ in range(8)] == heard
    assert never.hear(said) is said


def test_a_misheard_line_is_not_said_again_once_the_person_said_a_newer_one() -> None:
    # The person says `stop`, misheard; before saying it again they say `repeat`, heard: a `stop` said
    # again after it would stop the robot with nobody left to let it go on (seed 2 draws just that).
    from ktdsl.robot.manager.robot_manager import Announcement

    world = build_world(SCENE, seed=0, particles=False)
    replies: list[Announcement] = []
    person = FaultInjector(world, Perception(world), faults("mishear 0.5"), seed=2, replies=replies)
    said_again: list[str] = []
    for step in range(300):  # 3 s at 10 ms
        world.data.time = 0.01 * step
        if step == 10:
            heard = person.hear(Speech("stop", ("stop",)))
            assert heard.text in MISHEARD_WORDS
            replies.append(Announcement(world.data.time, f"I did not understand {heard.text!r}"))
        if step == 80:  # 0.7 s later, before the 1 s after which `stop` would be said again
            assert person.will_say_again
            assert person.hear(Speech("repeat", ("repeat",))).text == "repeat"
        said_again += [line.text for line in person.before_step()]
    assert said_again == [] and not person.will_say_again


def test_an_object_that_looks_lifted_at_the_first_sample_is_aimed_at_where_it_stood() -> None:
    # A burst of perception noise (or a person's hand) can make the bottle look lifted before the run
    # has seen it at rest once: motions framed on it then aim at where it stood at the first look.
    from ktdsl.grammar.model import Atom, Primitive
    from ktdsl.grammar.params import Params
    from ktdsl.robot.manager.robot_manager import SimRobotManager
    from ktdsl.runtime.interface import ControlMode

    world = build_world(SCENE, seed=0, particles=False)
    robot = SimRobotManager(world, Params())
    stood = robot.perception.pose("water").pos.copy()
    world.set_body_pose("water", stood + [0.0, 0.0, 0.10])
    robot.set_mode(ControlMode.EXECUTE)
    robot.dispatch("reach", Primitive(head=Atom(name="reach"), motion="linear", frame="water",
                                      goal=(0.0, 0.0, 0.2, 1.0, 0.0, 0.0, 0.0)))
    for _ in range(40):  # past the first perception sample (30 Hz)
        robot.step()
    assert "water" not in robot.distances()
    np.testing.assert_allclose(robot.motion_goal()[1][:3], stood + [0.0, 0.0, 0.2], atol=1e-9)


def test_a_pushed_cup_carries_what_was_poured_into_it() -> None:
    world = build_world(SCENE, seed=0)
    cup = world.body_pose("cup")[0]
    grains = world.particle_ids("coffee")
    # Three grains poured in (resting on the cup's floor), the rest still in the jar.
    poured = cup + np.array([[-0.01, 0.0, 0.02], [0.0, 0.0, 0.02], [0.01, 0.0, 0.02]])
    for body, where in zip(grains[:3], poured, strict=True):
        world.set_body_pose(world.model.body(body).name, where)
    jar = world.data.xpos[grains[3:]].copy()
    FaultInjector(world, Perception(world), faults("push cup by 0.04 -0.03 0 at 0")).before_step()
    shift = np.array([0.04, -0.03, 0.0])
    np.testing.assert_allclose(world.body_pose("cup")[0], cup + shift, atol=1e-9)
    np.testing.assert_allclose(world.data.xpos[grains[:3]], poured + shift, atol=1e-9)
    np.testing.assert_array_equal(world.data.xpos[grains[3:]], jar)


def test_after_a_hold_the_execution_gets_back_the_posture_it_had_before() -> None:
    # A stop and repeat: without it the arm would prefer the joints where it stopped for the rest of the run.
    from ktdsl.grammar.model import Atom, Primitive
    from ktdsl.grammar.params import Params
    from ktdsl.robot.manager.robot_manager import SimRobotManager
    from ktdsl.runtime.interface import ControlMode

    world = build_world(SCENE, seed=0, particles=False)
    robot = SimRobotManager(world, Params())
    robot.set_mode(ControlMode.HOLD)
    robot.set_mode(ControlMode.EXECUTE)
    started = robot.control.impedance.posture.copy()
    robot.dispatch("reach", Primitive(head=Atom(name="reach"), motion="linear", frame="water",
                                      goal=(0.0, 0.0, 0.2, 1.0, 0.0, 0.0, 0.0)))
    for _ in range(500):
        robot.step()
    robot.set_mode(ControlMode.HOLD)  # stop
    stopped = robot.arm.q.copy()
    assert np.abs(stopped - started).max() > 0.05  # the reach moved the joints
    np.testing.assert_array_equal(robot.control.impedance.posture, stopped)  # holding still where it stopped
    for _ in range(100):
        robot.step()
    robot.set_mode(ControlMode.EXECUTE)  # repeat
    np.testing.assert_array_equal(robot.control.impedance.posture, started)
