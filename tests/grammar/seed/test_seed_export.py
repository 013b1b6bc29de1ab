"""kt export seed, and round trips import -> check -> export -> import over the SEED corpus."""

import pytest

from ktdsl.errors import KtSemanticError
from ktdsl.grammar.checker import Severity, check_file
from ktdsl.grammar.parser import parse_file
from ktdsl.grammar.seed.exporter import export_seed
from ktdsl.grammar.seed.importer import import_seed
from tests.grammar.support import FIXTURES, ROOT

CORPUS = sorted((FIXTURES / "seed").glob("*.prolog"))


@pytest.mark.parametrize("path", CORPUS, ids=lambda p: p.name)
def test_round_trip_gives_the_same_model(tmp_path, path):
    first = tmp_path / "first.kt"
    first.write_text(import_seed(path).text)
    assert [d.render() for d in check_file(first) if d.severity is Severity.ERROR] == []
    exported = tmp_path / "exported.prolog"
    exported.write_text(export_seed(first).text)
    second = tmp_path / "second.kt"
    second.write_text(import_seed(exported).text)
    assert parse_file(second).statements == parse_file(first).statements
    # And the Prolog side is stable too: exporting the re-import writes the same clauses.
    assert clauses(export_seed(second).text) == clauses(export_seed(first).text)


def clauses(prolog: str) -> list[str]:
    """The clause lines, without the comments that name source lines."""
    return [line.split("  %")[0] for line in prolog.splitlines() if line and not line.startswith("%")]


def test_learned_primitives_become_robot_commands(tmp_path):
    kt = tmp_path / "job.kt"
    kt.write_text(
        "task take(water).\n"
        "schema(take(water), [(foa1(water), true), (grip2(close), foa1.done, 2)], water.taken & grip2.done).\n"
        "primitive foa1(water) = linear(frame: water, duration: 3.1000,"
        " goal: [0.0000, 0.0000, 0.1000, 1.0000, 0.0000, 0.0000, 0.0000]).\n"
        "primitive grip2(close) = gripper(command: close).\n"
        "on start: hand.free.\n")
    result = export_seed(kt)
    assert ("schema(take(water), [[kukaExecute(foa1, water), 1, [\"TRUE\"]], [kuka(gripper(close)), 2,"
            " [[kukaExecute(foa1, water)|done]]]]).  % job.kt:2") in result.text
    assert "goal(take(water), [water.taken, [kuka(gripper(close))|done]])." in result.text
    assert "% kukaExecute(foa1, water) is foa1(water), learned: linear motion, 3.10 s in frame water" in result.text
    assert result.left_out == ["not exported: 1 task statement", "not exported: 1 rule statement"]


def test_human_tasks_are_exported_as_concrete_behaviours(tmp_path):
    kt = tmp_path / "lib.kt"
    kt.write_text("schema(a, [(uncap(jar), true)], jar.open).\nhuman uncap(Obj) -> Obj.open.\n")
    result = export_seed(kt)
    assert "schema(uncap(Obj), []).  % lib.kt:2\ngoal(uncap(Obj), [Obj.open])." in result.text
    assert result.left_out == ["1 human task exported as concrete behaviours: SEED has no person's tasks"]


def test_a_disjunction_cannot_be_exported(tmp_path):
    kt = tmp_path / "or.kt"
    kt.write_text("schema(a, [(b, x.y | z.w)], false).\nopen b -> b.ok.\n")
    with pytest.raises(KtSemanticError) as caught:
        export_seed(kt)
    assert (caught.value.location.line, caught.value.location.column) == (1, 12)
    assert "a SEED condition is a list" in caught.value.message


def test_bundled_tasks_export_with_their_includes():
    result = export_seed(ROOT / "tasks" / "pour.kt")
    assert "schema(add(Obj), [[take(Obj), 1, [hand.free]], [pour(Obj), 1, [Obj.taken]]]).  % drinks.kt:" in result.text
