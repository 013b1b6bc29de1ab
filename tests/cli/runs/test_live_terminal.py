"""``kt teach`` and ``kt run`` in a real terminal (tmux): the live view updates, typed speech is answered at once.

Each test drives its own tmux server (``-L``) on a copy of tasks/ and scenes/, typing with ``send-keys``
and reading the screen with ``capture-pane``. Waits are on what the screen shows (the sim time in the
view's header), so a slow machine only makes the run longer; the 0.2 s checks are on sim times.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.scratch import copy_bundled

ROOT = Path(__file__).resolve().parents[3]
HEADER = re.compile(r"^mode (\w+)\s+sim\s+([\d.]+) s\s+real time x ([\d.-]+)", re.MULTILINE)
ANSWER_WITHIN = 0.2
"""Sim s between a typed line being heard and the robot's answer."""

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(shutil.which("tmux") is None, reason="needs tmux (.ci/run installs it)"),
]


class Terminal:
    """One command in a detached tmux session of a fixed size, on a private tmux server."""

    def __init__(self, name: str, command: str, cwd: Path):
        self.socket = f"kt-test-{os.getpid()}-{name}"
        env = f"PYTHONPATH={shlex.quote(str(ROOT))} MUJOCO_GL=egl"
        # The pane stays after the command ends, so its last screen can still be read.
        self._tmux("new-session", "-d", "-s", name, "-x", "110", "-y", "45",
                   f"cd {shlex.quote(str(cwd))} && env {env} {shlex.quote(sys.executable)} -m cli.main {command}"
                   "; echo '[exit '$?']'; sleep 600")
        self.target = name

    def _tmux(self, *args: str) -> str:
        return subprocess.run(["tmux", "-L", self.socket, *args], check=True, capture_output=True, text=True).stdout

    def screen(self) -> str:
        return self._tmux("capture-pane", "-p", "-t", self.target)

    def type(self, *keys: str) -> None:
        self._tmux("send-keys", "-t", self.target, *keys)

    def wait_for(self, test, timeout: float = 240.0, what: str = "") -> str:
        """Poll the screen until ``test(screen)`` holds; fails with the screen after ``timeout`` wall s."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            screen = self.screen()
            if test(screen):
                return screen
            time.sleep(0.05)
        raise AssertionError(f"timed out waiting for {what}; the screen was:\n{self.screen()}")

    def sim_time(self, screen: str) -> float | None:
        match = HEADER.search(screen)
        return float(match[2]) if match else None

    def close(self) -> None:
        subprocess.run(["tmux", "-L", self.socket, "kill-server"], capture_output=True)


def said_at(screen: str, who: str, text: str) -> float:
    """The sim time printed in front of ``who: text`` (``you`` or ``robot``)."""
    match = re.search(rf"^\s*([\d.]+) s  {who}: {re.escape(text)}$", screen, re.MULTILINE)
    assert match, f"no '{who}: {text}' line on the screen:\n{screen}"
    return float(match[1])


@pytest.fixture(scope="module")
def taught(tmp_path_factory) -> Path:
    """A copy of the bundled project with pour taught in a terminal, watching the teaching view."""
    root = tmp_path_factory.mktemp("live")
    copy_bundled(root)
    terminal = Terminal("teach", "teach tasks/pour.kt --seed 0", root)
    try:
        seen = terminal.wait_for(lambda s: "hand in the sphere of water" in s, what="the hand in the bottle's sphere")
        assert "recording noa since" in seen and "Algorithm 1 picks take(water)" in seen, seen
        seen = terminal.wait_for(lambda s: "Algorithm 1 picks pour(water)" in s, what="pour(water) picked")
        end = terminal.wait_for(lambda s: "[exit " in s, what="kt teach to end")
        assert "[exit 0]" in end, end
        assert "schema(pour(water), [" in (root / "tasks" / "pour.kt").read_text()
    finally:
        terminal.close()
    return root


def test_typed_stop_and_repeat_are_answered_and_the_view_follows_the_run(taught):
    terminal = Terminal("run", "run tasks/pour.kt --seed 4", taught)
    try:
        first = terminal.wait_for(lambda s: (terminal.sim_time(s) or 0) > 1.0, what="the view")
        later = terminal.wait_for(lambda s: (terminal.sim_time(s) or 0) > 3.0, what="the view to update")
        assert "subtask take(water)" in later and "arm      " in later and "gripper  " in later, later
        assert terminal.sim_time(later) > terminal.sim_time(first)
        terminal.wait_for(lambda s: (terminal.sim_time(s) or 0) > 12.5, what="the pour to begin")
        terminal.type("stop")
        assert "say> stop" in terminal.wait_for(lambda s: "say> stop" in s, what="the typed line in the view")
        terminal.type("Enter")
        stopped = terminal.wait_for(lambda s: "robot: stopping: holding the arm" in s, what="the answer to stop")
        heard = said_at(stopped, "you", "stop")
        assert 0.0 <= said_at(stopped, "robot", "stopping: holding the arm") - heard <= ANSWER_WITHIN
        shown = terminal.wait_for(lambda s: "mode stopped" in s, what="the stopped mode")
        terminal.wait_for(lambda s: (terminal.sim_time(s) or 0) > terminal.sim_time(shown) + 2.0, what="time to pass")
        terminal.type("repeat", "Enter")
        repeated = terminal.wait_for(lambda s: "robot: repeating: pour(water) from foa4" in s, what="the answer")
        assert 0.0 <= said_at(repeated, "robot", "repeating: pour(water) from foa4") - said_at(
            repeated, "you", "repeat") <= ANSWER_WITHIN
        # The view repeats the robot's latest lines under its status rows, from its next frame on.
        terminal.wait_for(lambda s: "robot: repeating: pour(water) from foa4" in s[s.rindex("mode ") :],
                          what="the answer in the view")
        end = terminal.wait_for(lambda s: "[exit " in s, what="the run to end")
        # The stop lands where the typing does (in wall time): the spill bound is test_levelling.py's.
        assert "[exit 0]" in end and "SUCCESS" in end, end
    finally:
        terminal.close()


def test_live_tree_shows_the_whole_wm_redrawn_at_4_hz_or_more(taught):
    # Piped speech: the run goes as fast as it can and the view is still drawn (stdout is the terminal).
    terminal = Terminal("tree", "run tasks/pour.kt --seed 4 --live tree < /dev/null", taught)
    try:
        terminal.wait_for(lambda s: (terminal.sim_time(s) or 0) > 0.5, what="the view")
        frames, start = set(), time.monotonic()
        while time.monotonic() - start < 2.0:
            screen = terminal.screen()
            if "[exit " in screen:
                break
            frames.add(terminal.sim_time(screen))
            time.sleep(0.02)
        elapsed = time.monotonic() - start
        assert "alive" in screen and "add(water)" in screen and "pour(water)" in screen, screen
        assert len(frames) >= 4 * elapsed, f"{len(frames)} frames in {elapsed:.2f} s"
        assert "[exit 0]" in terminal.wait_for(lambda s: "[exit " in s, what="the run to end")
    finally:
        terminal.close()
