"""The Franka driver against franky-sim: a taught pour reaches its goals, ``stop`` halts and holds, a lost arm.

franky-sim speaks libfranka's protocol on a loopback address, with physics (MuJoCo, an FR3 and its hand)
in its own process; ``sim_server.py`` starts it and adds the hand that guides the arm for teaching. The
objects are virtual (franky-sim has none): they are where the kitchen's seeded placement puts them.
"""

from __future__ import annotations

import os
import selectors
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from cli.main import app
from ktdsl.errors import RobotError
from ktdsl.grammar.parser import parse_text
from ktdsl.robot.franka.address import AddressError, parse_address
from ktdsl.robot.franka.poses import load_pose_file
from ktdsl.robot.manager.connected import Connection, run_connected
from ktdsl.robot.manager.teaching import write_back
from ktdsl.robot.people.speech_input import SpeechSchedule, parse_lines
from tests.scratch import copy_bundled

pytest.importorskip("franky")
pytest.importorskip("franky_sim")

ROOT = Path(__file__).resolve().parents[3]
LEARNED_POUR = ROOT / "tests/robot/manager/fixtures/pour_learned.kt"
SERVER_START = 60.0
"""Wall s allowed for franky-sim to come up (0.7 s on an idle machine)."""


class SimServer:
    """A running ``sim_server.py``: its address, and the guiding hand on its stdin."""

    def __init__(self) -> None:
        env = {**os.environ, "PYTHONPATH": str(ROOT)}
        self.process = subprocess.Popen([sys.executable, "-m", "tests.robot.franka.sim_server"], cwd=ROOT, env=env,
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        selector = selectors.DefaultSelector()
        selector.register(self.process.stdout, selectors.EVENT_READ)
        deadline = time.monotonic() + SERVER_START
        line = ""
        while time.monotonic() < deadline and not line.startswith("ready"):
            if selector.select(timeout=deadline - time.monotonic()):
                line = self.process.stdout.readline()
                if not line:
                    break
        if not line.startswith("ready"):
            self.stop()
            pytest.fail("franky-sim did not start")
        self.host = line.split()[1]
        self.url = f"franka://{self.host}"

    def hand(self, *words: object) -> None:
        self.process.stdin.write(" ".join(map(str, words)) + "\n")
        self.process.stdin.flush()

    def kill(self) -> None:
        self.process.send_signal(signal.SIGKILL)
        self.process.wait()

    def stop(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.kill()


@pytest.fixture
def franky_sim():
    server = SimServer()
    yield server
    server.stop()


@pytest.fixture
def taught_pour(tmp_path: Path) -> Path:
    """tasks/pour.kt on a scratch copy, with what `kt teach tasks/pour.kt --seed 0` learned."""
    task = copy_bundled(tmp_path) / "tasks/pour.kt"
    write_back(task, task, parse_text(LEARNED_POUR.read_text(), "learned").statements)
    return task


# Addresses and pose files ----------------------------------------------------------------------------


def test_addresses():
    assert parse_address("franka://172.16.0.2").host == "172.16.0.2"
    assert parse_address("franka://127.0.0.1:1337").host == "127.0.0.1"
    for bad in ("172.16.0.2", "http://x", "franka://", "franka://h:99999", "franka://h/x", "franka://h:1338"):
        with pytest.raises(AddressError):
            parse_address(bad)


def test_pose_files(tmp_path: Path):
    good = tmp_path / "poses.yaml"
    good.write_text("base: [0, 0, 0.75, 1, 0, 0, 0]\nphysical: false\nobjects:\n  cup: [0.6, 0, 0.75, 1, 0, 0, 0]\n")
    snapshot = load_pose_file(good)()
    assert snapshot.physical is False and snapshot.objects["cup"][0] == 0.6 and snapshot.base[2] == 0.75
    cases = {
        "a.json": ('{"objects": {"cup": [1, 2, 3]}}', "a.json: cup: expected 7 finite numbers"),
        "b.json": ('{"objects": {"cup": [0,0,0, 2,0,0,0]}}', "not unit length"),
        "c.json": ('{"objects": {"cup": [0,0,0,1,0,0,0]}, "extra": 1}', "unknown key(s) extra"),
        "d.json": ("{oops", "d.json:1:2: not JSON"),
        "e.yaml": ("objects: [", "e.yaml:1:"),
    }
    for name, (text, message) in cases.items():
        (tmp_path / name).write_text(text)
        with pytest.raises(RobotError) as caught:
            load_pose_file(tmp_path / name)()
        assert message in str(caught.value), (name, str(caught.value))


def unboxed(output: str) -> str:
    """Typer's usage error without its box: one line, single spaces."""
    return " ".join(output.replace("│", " ").split())


def test_cli_refuses_bad_addresses_and_unreachable_arms(taught_pour: Path):
    runner = CliRunner()
    bad = runner.invoke(app, ["run", str(taught_pour), "--connect", "tcp://127.0.0.1"])
    assert bad.exit_code == 2 and "franka://HOST" in unboxed(bad.output)
    # Nothing listens on this loopback address (franky-sim servers start at 127.0.0.1).
    unreachable = runner.invoke(app, ["run", str(taught_pour), "--connect", "franka://127.0.9.9"], input="")
    assert unreachable.exit_code == 1, unreachable.output
    assert "cannot reach the Franka at franka://127.0.9.9" in unreachable.output
    assert unreachable.exception is None or isinstance(unreachable.exception, SystemExit)
    mixed = runner.invoke(app, ["run", str(taught_pour), "--connect", "franka://127.0.0.1", "--demo", "x.demo"])
    assert mixed.exit_code == 2 and "--demo" in unboxed(mixed.output)
    alone = runner.invoke(app, ["run", str(taught_pour), "--poses", "p.json"])
    assert alone.exit_code == 2 and "give it with --connect" in unboxed(alone.output)
    teach = runner.invoke(app, ["teach", str(taught_pour), "--connect", "franka://h:80"])
    assert teach.exit_code == 2 and "port 1337" in unboxed(teach.output)
    # The pose source is read before connecting, so a bad one is named even with no arm about.
    poses = taught_pour.parent / "poses.json"
    poses.write_text('{"objects": {"cup": [0.6, 0, 0.75, 1, 0, 0, 0]}}')
    missing = runner.invoke(app, ["run", str(taught_pour), "--connect", "franka://127.0.9.9", "--poses", str(poses)])
    assert missing.exit_code == 1 and "no pose for cap, coffee, spoon, tea, water" in missing.output


# On franky-sim ---------------------------------------------------------------------------------------


@pytest.mark.slow
def test_a_taught_pour_reaches_every_goal_on_the_arm(franky_sim: SimServer, taught_pour: Path):
    """The six motions of the taught pour end with the FR3's TCP within 1 cm of their goals; nothing is written.

    All but the pour itself: noa5's DMP stops ~1 cm short of its stored goal and is ended by the contact rule
    (PrimitivePlayer.done), on the simulated kitchen arm too (its TCP 10.5 mm from the goal, the DMP's
    set-point 10.0 mm, seed 0). There the driver's part is to track the set-point, checked for every segment.
    Twice the default speeds (DMPs at τ = 3, far-object motions at 0.5 m/s) keep the test short.
    """
    before = taught_pour.read_text()
    report = run_connected(taught_pour, Connection(parse_address(franky_sim.url)), speed=3.0,
                           params={"exec_speed": 0.5}, max_time=60.0)
    assert report.accomplished and report.order == ("take(water)", "pour(water)")
    names = [name for _, name, _, _ in report.reached]
    assert names == ["foa1(water)", "noa2(water)", "foa4(cup)", "noa5(cup)", "foa6(world)", "noa8(water)"]
    errors = {name: error for _, name, error, _ in report.reached}
    lags = {name: lag for _, name, _, lag in report.reached}
    assert max(lags.values()) < 0.01, lags
    assert max(e for name, e in errors.items() if name != "noa5(cup)") < 0.01, errors
    assert errors["noa5(cup)"] < 0.015, errors
    assert taught_pour.read_text() == before
    print("goal errors, mm:", {name: round(e * 1000, 1) for name, e in errors.items()})
    print("set-point errors, mm:", {name: round(e * 1000, 1) for name, e in lags.items()})


def test_stop_halts_the_moving_arm_within_a_tenth_and_holds(franky_sim: SimServer, taught_pour: Path):
    """``stop`` 1.5 s into the first reach (the TCP at 0.25 m/s): still within 0.1 s, and it stays put.

    Still is ``STILL_SPEED`` (2 cm/s), what a segment's completion calls still. The arm settles onto the
    braked set-point afterwards by a few millimetres (5.5 mm measured) and holds there.
    """
    lines, problems = parse_lines(["@1.5 stop"])
    report = run_connected(taught_pour, Connection(parse_address(franky_sim.url), speech=SpeechSchedule(lines)),
                           max_time=4.0)
    assert not problems and not report.accomplished
    (stop,) = report.stops
    print(f"stop: heard at {stop.speed:.3f} m/s, still after {stop.robot_s * 1000:.0f} ms robot time "
          f"({stop.wall_s * 1000:.0f} ms wall), settled {stop.drift_m * 1000:.1f} mm")
    assert stop.speed > 0.1, "the arm was not moving when it heard stop"
    assert stop.robot_s < 0.1, stop
    assert stop.drift_m < 0.01, stop
    assert "stopping: holding the arm" in [text for _, text in report.announcements]


def test_a_lost_arm_stops_the_run_with_an_error(franky_sim: SimServer, taught_pour: Path):
    """Killing franky-sim mid-run: a clear error, exit 3, no traceback, the task file untouched."""
    before = taught_pour.read_text()
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl"}
    run = subprocess.Popen([sys.executable, "-m", "cli.main", "run", str(taught_pour), "--connect", franky_sim.url],
                           cwd=ROOT, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    # Let it connect and start the first motion before the arm disappears.
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and "robot: connected" not in (run.stdout.readline() or "robot: connected"):
        pass
    time.sleep(3.0)
    franky_sim.kill()
    out, err = run.communicate(timeout=60)
    assert run.returncode == 3, (out, err)
    assert f"error: lost the Franka at {franky_sim.url}" in err and "nothing was written" in err
    assert "Traceback" not in err
    assert taught_pour.read_text() == before


@pytest.mark.slow
def test_teaching_by_guiding_the_arm(franky_sim: SimServer, tmp_path: Path):
    """A hand in franky-sim guides the FR3 to the bottle and the cup while ``kt teach --connect`` records.

    What this tests: guiding mode (the arm follows a 40 N pull, it has no stiffness of its own), recording
    at a fixed rate, the gripper commands heard, and teaching from the recording through --replay's path:
    take(water) and pour(water) get segments and the file gets a learned part. It is not a good pour (the
    hand moves in straight pulls), so --force stores it whatever its judges say.
    """
    task = copy_bundled(tmp_path) / "tasks/pour.kt"
    recording = tmp_path / "guided.npz"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl"}
    teach = subprocess.Popen(
        [sys.executable, "-m", "cli.main", "teach", str(task), "--connect", franky_sim.url, "--record",
         str(recording), "--force"], cwd=ROOT, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True)

    def say(text: str) -> None:
        teach.stdin.write(text + "\n")
        teach.stdin.flush()

    # Seed 0 puts the bottle at (0.535, 0.33) and the cup at (0.596, -0.037) on the table, whose top is the
    # arm's base height; the hand body is 0.1 m above the TCP. Points are in the arm's base frame.
    time.sleep(2.0)
    for target, after in [((0.50, 0.30, 0.40), None), ((0.53, 0.32, 0.25), "close"), ((0.55, 0.05, 0.45), None),
                          ((0.60, -0.03, 0.35), "open"), ((0.45, 0.0, 0.55), None)]:
        franky_sim.hand("hand", *target)
        time.sleep(2.5)  # the pull settles in ~0.5 s of robot time; franky-sim runs 3x slower on a loaded machine
        if after:
            say(after)
            time.sleep(2.0)
    franky_sim.hand("release")
    say("stop")
    out, err = teach.communicate(timeout=240)
    assert teach.returncode == 0, (out, err)
    assert "Traceback" not in err
    from ktdsl.robot.learning.recording import load_recording

    guided = load_recording(recording)
    travelled = np.linalg.norm(np.diff(guided.tcp[:, :3], axis=0), axis=1).sum()
    assert travelled > 0.5, travelled
    assert [text for _, text in guided.speech] == ["teach", "close", "open", "done"]
    taught = task.read_text()
    assert "schema(take(water)" in taught and "schema(pour(water)" in taught
