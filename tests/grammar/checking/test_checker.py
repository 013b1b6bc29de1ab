"""The program loader and the checker: load order, includes, params, and each check on small programs."""

from __future__ import annotations

from pathlib import Path

import pytest

from ktdsl.errors import KtSemanticError
from ktdsl.grammar.checker import Severity, check_file, check_program, load_valid_program
from ktdsl.grammar.model import Atom, Compound
from ktdsl.grammar.program import PRELUDE, load_program
from tests.grammar.support import ROOT

TASKS = sorted((ROOT / "tasks").glob("*.kt"))


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def messages(path: Path) -> list[tuple[str, str]]:
    return [(d.severity.value, d.message) for d in check_file(path)]


@pytest.mark.parametrize("path", TASKS, ids=lambda p: p.name)
def test_bundled_tasks_are_clean(path):
    assert check_file(path) == []


def test_tea_program_loads_prelude_library_and_root_in_order():
    program = load_program(ROOT / "tasks" / "tea.kt")
    assert [Path(f.path).name for f in program.files] == ["prelude.kt", "drinks.kt", "tea.kt"]
    assert program.task == Atom(name="preparetea")
    assert program.scene == Path(str(ROOT / "scenes" / "kitchen.xml"))
    heads = [s.head for s in program.schemas]
    assert heads[0] == Compound(functor="add", args=(heads[0].args[0],))
    assert program.origin(program.schemas[0]).name == "drinks.kt"
    assert program.origin(program.rules[0]) == PRELUDE
    assert len(program.rules) == 6 and len(program.open_tasks) == 2
    assert program.statements() == tuple(s for f in program.files for s in f.statements)


def test_params_override_defaults_in_load_order(tmp_path):
    write(tmp_path, "lib.kt", "param proximity_radius = 0.2.\nparam cue_gain = 3.\n")
    root = write(tmp_path, "root.kt", 'include "lib.kt".\nparam proximity_radius = 0.1.\n')
    params = load_program(root).params
    assert params.proximity_radius == 0.1
    assert params.cue_gain == 3.0
    assert params.lambda_max == 1.0


def test_a_file_included_twice_is_loaded_once(tmp_path):
    write(tmp_path, "base.kt", "open take(Obj) -> Obj.taken.\n")
    write(tmp_path, "a.kt", 'include "base.kt".\n')
    write(tmp_path, "b.kt", 'include "base.kt".\n')
    root = write(tmp_path, "root.kt", 'include "a.kt".\ninclude "b.kt".\n')
    program = load_program(root)
    assert [Path(f.path).name for f in program.files] == ["prelude.kt", "base.kt", "a.kt", "b.kt", "root.kt"]
    assert check_program(program) == []


@pytest.mark.parametrize(
    "text",
    [
        pytest.param(
            "open take(Obj) -> Obj.taken.\n"
            "schema(take(water), [(foa1(water), true), (grip2(close), foa1.done)], water.taken).\n"
            "primitive foa1(water) = linear(frame: water, duration: 1.0, goal: [0, 0, 0.1, 1, 0, 0, 0]).\n"
            "primitive grip2(close) = gripper(command: close).\n",
            id="a learned schema and an open task of the same behaviour coexist",
        ),
        pytest.param(
            "schema(stack(Obj), [(place(Obj), hand.free), (stack(Obj), Obj.taken)], Obj.used).\n"
            "schema(stack(top), [(place(top), hand.free)], top.used).\n"
            "open place(Obj) -> Obj.taken.\n",
            id="recursion with a base case",
        ),
    ],
)
def test_programs_that_check_clean(tmp_path, text):
    assert messages(write(tmp_path, "t.kt", text)) == []


def test_segment_done_counts_as_settable_only_for_primitives(tmp_path):
    root = write(tmp_path, "t.kt", "schema(a, [(b, true), (c, b.done)], true).\nopen b -> x.y.\nopen c -> x.z.\n")
    assert messages(root) == [
        ("warning", "releaser b.done of c is never set by a world rule, a post-condition or a segment,"
         " so it stays false")
    ]


def test_variable_behaviour_child_is_reported(tmp_path):
    root = write(tmp_path, "t.kt", "schema(a(X), [(X, true)], true).\n")
    ((severity, message),) = messages(root)
    assert severity == "error" and "variable 'X'" in message


def test_diagnostics_carry_the_source_line(tmp_path):
    root = write(tmp_path, "t.kt", "schema(a, [(b, true)], true).\n")
    (diagnostic,) = check_file(root)
    assert diagnostic.severity is Severity.ERROR
    assert diagnostic.render().splitlines() == [
        f"{root}:1:13: error: undefined behaviour b: no schema, open, human or primitive declares b/0",
        "    schema(a, [(b, true)], true).",
        "                ^",
    ]


def test_load_valid_program_raises_the_first_error(tmp_path):
    root = write(tmp_path, "t.kt", "param lambda_max = 0.\n")
    with pytest.raises(KtSemanticError, match="lambda_max"):
        load_valid_program(root)
    assert load_valid_program(ROOT / "tasks" / "coffee.kt").task == Atom(name="preparecoffee")
