"""The README's Python entry points import from where it says they live."""

from __future__ import annotations

import re
from pathlib import Path

README = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")


def test_python_entry_points_import_from_where_the_readme_says():
    (block,) = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    imports = [line for line in block.splitlines() if line.startswith("from ")]
    assert len(imports) >= 4
    namespace: dict[str, object] = {}
    exec("\n".join(imports), namespace)
    assert {"teach_task", "run_task", "build_world", "RobotPort"} <= set(namespace)


def test_ci_runs_the_readme_test_command():
    # The quick start promises that the README's test command is what CI runs.
    (command,) = re.findall(r"&& (pytest [^\n`]*)\n", README)
    ci_script = (Path(__file__).resolve().parents[1] / ".ci" / "run").read_text(encoding="utf-8")
    assert command.strip() in ci_script.splitlines()
