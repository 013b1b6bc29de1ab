"""Fault lines: each verb parses; bad lines are located errors; scenarios carry faults beside their steps."""

from __future__ import annotations

import pytest

from ktdsl.errors import KtError, KtSyntaxError
from ktdsl.robot.people.demo_script import Hand, Say
from ktdsl.robot.people.fault_script import (
    Mishear,
    MoveObject,
    Noise,
    Occlude,
    Push,
    Shove,
    Slip,
    load_faults,
    parse_faults,
    parse_scenario,
)


def test_every_fault_parses() -> None:
    faults = parse_faults(
        "push cup by 0.05 0 0 at 3\n"
        "move water to 0.6 -0.1 at 4.5   # while the arm reaches for it\n"
        "occlude cup from 2 for 3\n"
        "noise water 0.01 from 1 for 2.5\n"
        "slip at 9\n"
        "shove 30 N at 5 for 1\n"
        "shove 10 N along 0 1 0 from 6 for 0.5\n"
        "mishear 0.25\n",
        "f.flt",
    )
    assert [f.fault for f in faults] == [
        Push("cup", (0.05, 0.0, 0.0), 3.0),
        MoveObject("water", (0.6, -0.1), 4.5),
        Occlude("cup", 2.0, 3.0),
        Noise("water", 0.01, 1.0, 2.5),
        Slip(9.0),
        Shove(30.0, None, 5.0, 1.0),
        Shove(10.0, (0.0, 1.0, 0.0), 6.0, 0.5),
        Mishear(0.25),
    ]
    assert faults[1].location.line == 2 and faults[1].obj == "water"


@pytest.mark.parametrize(("text", "line", "column", "words"), [
    ("push cup by 0.05 0 at 3", 1, 20, "displacement z"),
    ("slip at -1", 1, 9, "zero or positive"),
    ("\noccludes cup from 1 for 2", 2, 1, "expected a fault"),
    ("noise cup -0.1 from 1 for 2", 1, 11, "positive"),
    ("mishear 1.5", 1, 9, "between 0 and 1"),
    ("shove 20 N along 0 0 0 from 1 for 1", 1, 18, "must not be 0 0 0"),
    ("occlude cup from 1 for 0", 1, 24, "positive"),
    ("mishear 0.1\nmishear 0.2", 2, 1, "only one"),
    ("slip at 3 now", 1, 11, "unexpected 'now'"),
])
def test_bad_lines_are_located(text: str, line: int, column: int, words: str) -> None:
    with pytest.raises(KtSyntaxError) as raised:
        parse_faults(text, "bad.flt")
    error = raised.value
    assert (error.location.path, error.location.line, error.location.column) == ("bad.flt", line, column)
    assert words in str(error)


def test_inline_faults_are_split_on_semicolons_and_located_by_part(tmp_path) -> None:
    assert [f.fault for f in load_faults("slip at 2; push cup by 0 0.1 0 at 3")] == [
        Slip(2.0), Push("cup", (0.0, 0.1, 0.0), 3.0)]
    with pytest.raises(KtSyntaxError) as raised:
        load_faults("slip at 2; push cup at 3")
    assert str(raised.value).startswith("--faults:2:11:")
    with pytest.raises(KtError, match="no such file"):
        load_faults("missing.flt")
    spec = tmp_path / "f.flt"
    spec.write_text("# a file of faults\nslip at 4\n")
    assert [f.fault for f in load_faults(str(spec))] == [Slip(4.0)]


def test_a_scenario_keeps_its_steps_and_takes_its_faults() -> None:
    script, faults = parse_scenario("at 1 hand take water\nmove cup to 0.5 0.2 at 2\nsay i add water\n", "s.scn")
    assert [type(s.action) for s in script.steps] == [Hand, Say]
    assert [f.fault for f in faults] == [MoveObject("cup", (0.5, 0.2), 2.0)]
    # A teacher's `move D to OBJ` is a step, not a fault: its second word is a duration.
    script, faults = parse_scenario("move 2.0 to cup offset 0 0 0.1\n")
    assert len(script.steps) == 1 and faults == ()
    with pytest.raises(KtSyntaxError) as raised:
        parse_scenario("say hello\nslip at x\n", "s.scn")
    assert (raised.value.location.line, raised.value.location.column) == (2, 9)


def test_a_demonstration_with_a_fault_line_is_refused_where_the_line_is(tmp_path) -> None:
    from ktdsl.robot.manager.execution import run_task
    from tests.scratch import copy_bundled

    root = copy_bundled(tmp_path)
    demo = root / "tasks/bad.demo"
    demo.write_text("say teach\nslip at 3\nsay done\n")
    with pytest.raises(KtError) as raised:
        run_task(root / "tasks/pour.kt", demo=demo)
    assert str(raised.value).startswith(f"{demo}:2:1: a demonstration cannot carry faults")
