"""Fuzzing task files: mutants of every bundled tasks/*.kt and library are parsed and checked.

Each mutant is written over its original in a scratch copy of tasks/ and scenes/ (so includes and
scenes resolve) and loaded as ``kt check`` does. It either loads or fails with a located KtError.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ktdsl.grammar.checker import check_file
from ktdsl.grammar.parser import parse_text
from tests.fuzzing import FUZZ, assert_clean, mutants
from tests.scratch import copy_bundled

ROOT = Path(__file__).resolve().parents[3]
FILES = sorted((ROOT / "tasks").rglob("*.kt"))
SOURCES = {str(path.relative_to(ROOT)): path.read_text() for path in FILES}
EXAMPLES = 150


@pytest.fixture(scope="module")
def scratch(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("fuzz")
    copy_bundled(root)
    return root


@settings(FUZZ, max_examples=EXAMPLES)
@given(data=st.data())
def test_mutated_task_files_fail_cleanly_with_a_location(scratch, data):
    name = data.draw(st.sampled_from(sorted(SOURCES)))
    text = data.draw(mutants([SOURCES[name]]))
    path = scratch / name
    path.write_text(text, encoding="utf-8")
    try:
        try:
            parse_text(text, str(path))
        except Exception as error:  # noqa: BLE001 - the point is to see any kind
            assert_clean(error, text, str(path))
            return
        # It parses: checking the whole program (includes, scene) reports located diagnostics, never raises.
        for diagnostic in check_file(scratch / "tasks" / "pour.kt" if "lib" in name else path):
            assert diagnostic.location.line >= 1, diagnostic
    finally:
        path.write_text(SOURCES[name], encoding="utf-8")
