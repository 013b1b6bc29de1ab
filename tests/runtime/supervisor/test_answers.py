"""The robot answers every speech line the supervisor acts on, through ``RobotPort.announce``, in the same tick."""

from ktdsl.runtime.fake import FakeRobot, run
from ktdsl.runtime.supervisor import Mode, Supervisor
from tests.runtime.build import COFFEE, POURING, ltm, say
from tests.runtime.scenarios import teach_pouring

DT = 0.05
"""s between the fake robot's ticks: an answer comes in the tick the line is heard, no later."""


def answers(robot: FakeRobot, after: float) -> list[tuple[float, str]]:
    return [(round(t, 3), text) for t, text in robot.announcements if t >= after]


def test_stop_and_repeat_are_answered_with_what_the_robot_does():
    mem = teach_pouring()[0].ltm
    robot = FakeRobot([say(4.2, "stop"), say(6.0, "repeat")], [(0.0, {"water": 0.3, "cup": 0.6})], dt=DT)
    sup = Supervisor(mem, robot)
    run(sup, robot, 6.2)
    assert answers(robot, 4.0) == [(4.2, "stopping: holding the arm"), (6.0, "repeating: pour(water) from foa4")]


def test_teach_gripper_words_cues_and_rules_are_answered():
    robot = FakeRobot([say(0.1, "coffee"), say(0.2, "teach"), say(0.3, "close"), say(0.4, "open"), say(0.5, "done")],
                      [(0.0, {"water": 0.5, "coffee": 0.5})], dt=DT)
    sup = Supervisor(ltm(COFFEE, "preparecoffee"), robot, mode=Mode.WAITING_FOR_TEACHING)
    run(sup, robot, 0.6)
    assert answers(robot, 0.0) == [
        (0.1, "attending to coffee"),
        (0.2, "teaching: guide my arm"),
        (0.3, "closing the gripper"),
        (0.4, "opening the gripper"),
        (0.5, "teaching done"),
        # Nothing was taught, so the robot asks again at once.
        (0.5, "I need help: teach me take(coffee)"),
    ]


def test_a_hand_over_is_answered_with_what_the_person_now_does():
    robot = FakeRobot([say(0.1, "i add water")], [(0.0, {"water": 0.5, "cup": 0.5})], dt=DT)
    sup = Supervisor(ltm(POURING, "add(water)"), robot)
    run(sup, robot, 0.2)
    assert answers(robot, 0.1)[0] == (0.1, "understood: you do add(water)")


def test_lines_the_robot_cannot_act_on_get_a_diagnostic_not_an_answer():
    robot = FakeRobot([say(0.1, "repeat"), say(0.2, "fly away")], [(0.0, {"water": 0.5})], dt=DT)
    sup = Supervisor(ltm(POURING, "add(water)"), robot, mode=Mode.STOPPED)
    run(sup, robot, 0.3)
    assert answers(robot, 0.0) == [(0.1, "nothing to repeat"), (0.2, "I did not understand 'fly away'")]
