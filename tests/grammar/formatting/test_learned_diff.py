"""kt diff's summary of a learned part (ktdsl/grammar/learned_diff.py)."""

import math

from ktdsl.grammar.learned_diff import diff_learned, render_diff
from ktdsl.grammar.parser import parse_text

HALF = math.radians(5.0)  # a quaternion turned by 10 degrees about x
TURNED = f"{math.cos(HALF):.4f}, {math.sin(HALF):.4f}, 0.0000, 0.0000"
UPRIGHT = "1.0000, 0.0000, 0.0000, 0.0000"
WEIGHTS_A = "[" + ", ".join("[" + ", ".join(f"{0.1 * i:.4f}" for i in range(4)) + "]" for _ in range(6)) + "]"
WEIGHTS_B = "[" + ", ".join("[" + ", ".join(f"{0.1 * i + 0.5:.4f}" for i in range(4)) + "]" for _ in range(6)) + "]"

TAKE = "schema(take(water), [(foa1(water), true), (noa2(water), foa1.done), (grip3(close), noa2.done)], water.taken)."


def noa2(weights: str) -> str:
    return f"""primitive noa2(water) = dmp(frame: water, duration: 2.0000, start: [0.0000, 0.0000, 0.1000, {UPRIGHT}],
    goal: [0.0000, 0.0000, 0.0000, {UPRIGHT}],
    weights: {weights})."""


OLD = f"""task add(water).
{TAKE}
schema(pour(water), [(foa4(cup), true)], water.used).
primitive foa1(water) = linear(frame: water, duration: 3.1000, goal: [0.0000, 0.0000, 0.1000, {UPRIGHT}]).
{noa2(WEIGHTS_A)}
primitive grip3(close) = gripper(command: close).
primitive foa4(cup) = linear(frame: cup, duration: 4.0000, goal: [0.0000, 0.0000, 0.2000, {UPRIGHT}]).
"""

NEW = f"""task add(water).
expect poured(water, cup) >= 0.8.
{TAKE}
schema(pour(water), [(foa4(cup), true), (noa5(cup), foa4.done)], water.used).
primitive foa1(water) = linear(frame: water, duration: 3.3500, goal: [0.0030, 0.0040, 0.1000, {TURNED}]).
{noa2(WEIGHTS_B)}
primitive grip3(close) = gripper(command: close).
primitive foa4(cup) = linear(frame: world, duration: 4.0000, goal: [0.5000, 0.0000, 0.2000, {UPRIGHT}]).
primitive noa5(cup) = linear(frame: cup, duration: 1.5000, goal: [0.0000, 0.0000, 0.0000, {UPRIGHT}]).
"""


def test_a_file_against_itself_is_unchanged():
    diff = diff_learned(parse_text(OLD), parse_text(OLD))
    assert diff.unchanged
    assert render_diff(diff, "a", "b").splitlines()[-1].startswith("no change")


def test_summary_in_robot_terms():
    text = render_diff(diff_learned(parse_text(OLD), parse_text(NEW)), "old.kt", "new.kt")
    assert text == (
        "--- old.kt\n"
        "+++ new.kt\n"
        "take(water): 3 segments\n"
        "  ~ foa1(water): duration 3.10 s -> 3.35 s (+0.25 s); goal moved 5.0 mm, 10.0 deg\n"
        "  ~ noa2(water): weights 6x4: 24 of 24 changed, RMS 0.50, max 0.50\n"
        "  = grip3(close)\n"
        "pour(water): 1 -> 2 segments (+1)\n"
        "  ~ foa4(cup): frame cup -> world\n"
        "  + noa5(cup) linear, 1.50 s, frame cup\n"
        "outside the learned part:\n"
        "  + expect poured(water, cup) >= 0.8.\n"
    )


def test_renumbered_segments_pair_by_kind_and_lost_subtasks_are_named():
    renumbered = OLD.replace("foa1", "foa7").replace("noa2", "noa8")
    without_pour = "\n".join(line for line in renumbered.splitlines() if "pour" not in line and "foa4" not in line)
    text = render_diff(diff_learned(parse_text(OLD), parse_text(without_pour)), "a", "b")
    assert "  = foa1(water) -> foa7(water)\n" in text
    assert "  = noa2(water) -> noa8(water)\n" in text
    assert "pour(water): forgotten (1 segment)\n" in text


def test_changed_kind_is_reported():
    kinds = OLD.replace("primitive foa1(water) = linear(", "primitive foa1(water) = dmp(")
    diff = diff_learned(parse_text(OLD), parse_text(kinds))
    notes = [seg.notes for sub in diff.subtasks for seg in sub.segments if seg.notes]
    assert notes == [("kind linear -> dmp",)]


def test_importance_weights_and_posts_of_a_learned_subtask():
    changed = OLD.replace("(grip3(close), noa2.done)], water.taken)", "(grip3(close), noa2.done, 2)], water.used)")
    text = render_diff(diff_learned(parse_text(OLD), parse_text(changed)), "a", "b")
    assert "take(water): 3 segments\n  post water.taken -> water.used\n  importance of grip3(close) 1 -> 2\n" in text
