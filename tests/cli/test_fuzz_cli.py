"""Fuzzing the command line: random values for every flag of the quick commands, through Typer's CliRunner.

Whatever the values, ``kt`` ends with 0, 1 (input error), 2 (usage) or 3 (ran, failed physically) and
a message, never an uncaught exception. Commands that would simulate for long get values that end
them early (a tiny --max-time, a demonstration that does not parse).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from cli.main import app
from tests.fuzzing import FUZZ
from tests.scratch import copy_bundled

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
NUMBERS = st.sampled_from(["0", "-1", "1", "2.5", "1e309", "-1e309", "nan", "abc", "", "0x10", "99999999999999999999"])
FORMATS = st.sampled_from(["text", "json", "md", "JSON", "", "x"])


@pytest.fixture(scope="module")
def project(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("cli")
    copy_bundled(root)
    (root / "binary.kt").write_bytes(b"\x80\x00task")
    (root / "binary.demo").write_bytes(b"\xff\xfe")
    (root / "folder.kt").mkdir()
    return root


def paths(project: Path) -> st.SearchStrategy[str]:
    return st.sampled_from([
        str(project / "tasks" / "pour.kt"), str(project / "tasks" / "lib" / "drinks.kt"), str(project / "binary.kt"),
        str(project / "folder.kt"), str(project / "missing.kt"), str(project / "scenes" / "kitchen.xml"), "", "-",
    ])


def bad_demos(project: Path) -> st.SearchStrategy[str]:
    """Demonstrations that fail before any simulation: missing, binary, a folder, not a script."""
    return st.sampled_from([str(project / "binary.demo"), str(project / "missing.demo"), str(project / "folder.kt"),
                            str(project / "tasks" / "pour.kt")])


def invocations(project: Path) -> st.SearchStrategy[list[str]]:
    file = paths(project)
    return st.one_of(
        st.tuples(st.just("check"), file, st.sampled_from(["", "--format"]), FORMATS),
        st.tuples(st.just("fmt"), file, st.sampled_from(["--check", "--diff", "", "--bogus"])),
        st.tuples(st.just("parse"), file, st.sampled_from(["--format", ""]), FORMATS),
        st.tuples(st.just("run"), file, st.just("--seed"), NUMBERS, st.just("--speed"), NUMBERS,
                  st.just("--max-time"), st.sampled_from(["0", "-1", "0.05", "nan", "abc"]), st.just("--format"),
                  FORMATS),
        st.tuples(st.just("run"), file, st.just("--max-time"), st.just("0.05"), st.just("--demo"),
                  bad_demos(project), st.just("--library"), file),
        st.tuples(st.just("teach"), file, st.just("--demo"), bad_demos(project), st.just("--seed"), NUMBERS,
                  st.sampled_from(["--record", "--out", "--library"]), file),
        st.tuples(st.just("teach"), file, st.just("--replay"), file, st.just("--demo"), bad_demos(project)),
        st.tuples(st.just("diff"), file, file),
        st.tuples(st.just("scene"), file, st.just("--seed"), NUMBERS, st.just("--format"), FORMATS),
        st.tuples(st.just("bench"), st.just("soak"), st.just("--runs"), st.sampled_from(["-1", "0", "1", "abc"]),
                  st.just("--task"), st.sampled_from(["nosuch", "", "../x"])),
        st.tuples(st.just("bench"), st.just("soak"), st.just("--runs"), st.just("2"), st.just("--task"),
                  st.sampled_from(["nosuch", "", "../x", "serve"])),
        st.tuples(st.just("run"), file, st.just("--max-time"), st.just("0.05"), st.just("--faults"),
                  st.one_of(st.text(alphabet="pushlipmovecl at01.;-N#", max_size=30),
                            st.sampled_from(["slip at 1", "push cup by 1 at", "mishear 2", "occlude mug from 0 for 1",
                                             "shove 5 N along 0 0 0 at 1 for 1", str(project / "binary.demo")]))),
        st.tuples(st.just("bench"), st.just("runtime"), st.just("--size"), NUMBERS, st.just("--ticks"),
                  st.sampled_from(["1", "0", "-1", "abc", "1e309"]), st.just("--seed"), NUMBERS,
                  st.just("--format"), FORMATS),
        st.tuples(st.just("bench"), st.just("parse"), st.just("--schemas"), NUMBERS, st.just("--repeat"),
                  st.sampled_from(["1", "0", "-1", "abc"]), st.just("--format"), FORMATS),
        st.tuples(st.just("bench"), st.just("faults"), st.just("--trials"), st.sampled_from(["0", "-1", "abc", "1"]),
                  st.just("--only"), st.sampled_from(["nosuch", "tea", "pour,tea"])),
    ).map(lambda parts: [part for part in parts if part != ""])


@settings(FUZZ, max_examples=300)
@given(data=st.data())
def test_random_flag_values_end_with_a_message_and_an_exit_code(project, data):
    args = data.draw(invocations(project))
    result = runner.invoke(app, args, input="")
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise AssertionError(f"kt {' '.join(args)} crashed") from result.exception
    assert result.exit_code in (0, 1, 2, 3), (args, result.exit_code)
    assert "Traceback" not in result.stdout + result.stderr
    if result.exit_code in (1, 2):
        assert result.stderr.strip(), f"kt {' '.join(args)} failed without a message"


@pytest.mark.parametrize(("args", "flag"), [
    (["run", "tasks/pour.kt", "--max-time", "-3"], "--max-time"),
    (["run", "tasks/pour.kt", "--speed", "nan"], "--speed"),
    (["run", "tasks/pour.kt", "--speed", "0"], "--speed"),
    (["teach", "tasks/pour.kt", "--connect", "franka://192.0.2.1", "--duration", "-1"], "--duration"),
    (["bench", "sim", "--seconds", "inf"], "--seconds"),
    (["bench", "perf", "--seconds", "-1"], "--seconds"),
    (["bench", "soak", "--seed", "-1"], "--seed"),
    (["bench", "runtime", "--size", "100", "--size", "0"], "--size"),
])
def test_numbers_out_of_range_are_usage_errors_before_anything_runs(project, monkeypatch, args, flag):
    monkeypatch.chdir(project)
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    assert f"Invalid value for '{flag}'" in result.output
